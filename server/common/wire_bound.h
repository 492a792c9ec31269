// The one refusal of a string longer than its bound in idl/parasim.idl (string<N>): the server
// (names in a mission) and the client library (fields of a command) use the same words, so that
// what the wire cannot carry is refused the same way on both sides instead of cut.
#pragma once

#include <cstddef>
#include <string>

#include "common/status.h"

namespace parasim {

inline Status CheckWireBound(const std::string& value, std::size_t bound,
                             const std::string& field) {
  if (value.size() <= bound) return OkStatus();
  return InvalidArgumentError(field + " is " + std::to_string(value.size()) +
                              " characters long; the wire type allows at most " +
                              std::to_string(bound));
}

}  // namespace parasim
