// What the text harnesses check of an InputError: that it names the input first, "file:line:
// field: what" (FormatInputError), with the origin the harness gave or the path of a file the
// input named (a mission's table). A message that names nothing is a finding too: it aborts.
// PARASIM_FUZZ_VERBOSE=1 prints every message.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>

namespace parasim::fuzz {

inline void CheckNamesInput(const std::string& message, std::initializer_list<std::string> names) {
  if (std::getenv("PARASIM_FUZZ_VERBOSE")) std::fprintf(stderr, "%s\n", message.c_str());
  for (const std::string& name : names) {
    if (message.rfind(name, 0) == 0 && message.size() > name.size()) return;
  }
  std::fprintf(stderr, "an InputError that does not name its input first: %s\n", message.c_str());
  std::abort();
}

}  // namespace parasim::fuzz
