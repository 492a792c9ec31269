// Runs an executable as a user does, through the shell, and collects its output and exit code
// (for the command-line tests).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace parasim::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

/// `exe args 2>&1`; exit_code -1 if the process did not exit normally.
inline CommandResult RunCommand(const std::string& exe, const std::string& args) {
  CommandResult r;
  const std::string command = exe + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    r.output.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// A path in the test's temporary folder.
inline std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

}  // namespace parasim::testing
