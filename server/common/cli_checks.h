// Checks for the programs' numeric flags (CLI11 validators) whose refusals say in words what is
// allowed. CLI11's own PositiveNumber and NonNegativeNumber let NaN through (no comparison with
// it is true) and take infinity to be out of a range they print with the largest double spelled
// out in full (some 300 digits).
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace parasim::cli {

namespace detail {

inline CLI::Validator FiniteNumberCheck(bool zero_allowed, const std::string& type_name) {
  const std::string allowed =
      zero_allowed ? "a finite number, 0 or more" : "a finite number greater than 0";
  return CLI::Validator(
      [zero_allowed, allowed](std::string& input) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(input.c_str(), &end);
        const bool parsed = !input.empty() && end == input.c_str() + input.size();
        const bool ok = parsed && std::isfinite(value) && (zero_allowed ? value >= 0 : value > 0);
        return ok ? std::string() : "`" + input + "` is not allowed: " + allowed;
      },
      type_name);
}

}  // namespace detail

/// A finite number greater than 0 (for rates, periods, timeouts, counts).
inline const CLI::Validator kPositive = detail::FiniteNumberCheck(false, "POSITIVE");

/// A finite number, 0 or more.
inline const CLI::Validator kNonNegative = detail::FiniteNumberCheck(true, "NONNEGATIVE");

}  // namespace parasim::cli
