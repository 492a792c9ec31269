// The benchmark programs' command lines (CLI11), as the project's other programs read theirs:
// --help lists the flags and their defaults, and an unknown flag, a missing value or a value
// outside what a flag allows is refused with exit 2 before anything is measured.
#pragma once

#include <optional>

#include <CLI/CLI.hpp>

#include "common/cli_checks.h"

namespace parasim::bench {

/// Parses argv into `app`'s flags. Returns nothing when the program should go on, and otherwise
/// the exit code: 0 after --help, 2 (bad usage, as in every parasim program) after CLI11 has
/// printed what was wrong.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

}  // namespace parasim::bench
