// The load-time error tier: bad user input found while reading a mission or a table.
// The message always names the file, the line, the field path and what is allowed, e.g.
//   "ard.yaml:42: parachutes[1].stages[2].fraction: must be in (0, 1], got 1.3"
#pragma once

#include <stdexcept>
#include <string>

namespace parasim {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Formats "file:line: field: what" (line omitted when 0).
inline std::string FormatInputError(const std::string& file, int line, const std::string& field,
                                    const std::string& what) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!field.empty()) out += field + ": ";
  out += what;
  return out;
}

}  // namespace parasim
