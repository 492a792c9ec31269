// A child process for the tests that drive real processes (client, transport): pipes on its stdin
// (lines to it; closed to ask it to stop) and its stdout (lines from it). The destructor stops it:
// stdin closed, up to 10 s to exit, then SIGKILL. Kill() sends SIGKILL at once (a crashed server).
// In a ThreadSanitizer build the child's race reports go to the shared stderr, and a child that
// reported any exits with the sanitizer's exit code: Stop fails the test that ran it.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace parasim::testing {

class ChildProcess {
 public:
  using Clock = std::chrono::steady_clock;

  explicit ChildProcess(const std::vector<std::string>& argv) {
    int in[2];
    int out[2];
    if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0) {
      throw std::runtime_error("pipe failed");
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(in[0]);
    close(out[1]);
    stdin_fd_ = in[1];
    stdout_fd_ = out[0];
    if (rc != 0) {
      pid_ = -1;
      throw std::runtime_error("posix_spawn(" + argv[0] + ") failed: " + std::to_string(rc));
    }
  }

  ~ChildProcess() { Stop(); }

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// One line from the child's stdout without its '\n', or "" after `timeout` or at its end.
  std::string ReadLine(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (true) {
      const std::size_t nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0 || stdout_fd_ < 0) return "";
      pollfd fd{stdout_fd_, POLLIN, 0};
      if (poll(&fd, 1, static_cast<int>(left.count()) + 1) <= 0) continue;
      char chunk[512];
      const ssize_t n = read(stdout_fd_, chunk, sizeof chunk);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  /// Reads lines until one starts with `prefix`; returns it, or "" after `timeout`.
  std::string ReadLineStartingWith(const std::string& prefix, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      const std::string line =
          ReadLine(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
      if (line.rfind(prefix, 0) == 0) return line;
    }
    return "";
  }

  bool WriteLine(const std::string& line) {
    if (stdin_fd_ < 0) return false;
    const std::string text = line + "\n";
    return write(stdin_fd_, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  }

  /// SIGKILL now, as a crash would; reaps the child.
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
    killed_ = true;
    pid_ = -1;
    CloseFds();
  }

  /// Closes stdin (the child tears down and exits), waits up to 10 s, then SIGKILLs it.
  /// Returns the status as waitpid reports it.
  int Stop() {
    if (pid_ <= 0) return status_;
    if (stdin_fd_ >= 0) close(stdin_fd_);
    stdin_fd_ = -1;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (true) {
      if (waitpid(pid_, &status_, WNOHANG) == pid_) break;
      if (Clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status_, 0);
        killed_ = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid_ = -1;
    CloseFds();
#if defined(__SANITIZE_THREAD__)
    // 66: ThreadSanitizer's exit code (TSAN_OPTIONS exitcode) when it reported at least once.
    if (!killed_ && WIFEXITED(status_) && WEXITSTATUS(status_) == 66) {
      ADD_FAILURE() << "the child exited with ThreadSanitizer's exit code: see its reports above";
    }
#endif
    return status_;
  }

  bool killed() const { return killed_; }
  pid_t pid() const { return pid_; }

 private:
  void CloseFds() {
    if (stdin_fd_ >= 0) close(stdin_fd_);
    if (stdout_fd_ >= 0) close(stdout_fd_);
    stdin_fd_ = -1;
    stdout_fd_ = -1;
  }

  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  int stdout_fd_ = -1;
  int status_ = 0;
  bool killed_ = false;
  std::string buffer_;
};

}  // namespace parasim::testing
