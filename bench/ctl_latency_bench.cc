// How long one `parasim-ctl list` takes against an idle real server on loopback, as a user runs
// it: process start, discovery, LIST and its reply, exit. Starts parasim-server on a domain of its
// own, runs parasim-ctl N times one after the other, prints every time, p50 and max, and says
// whether the p50 meets the 0.5 s target (README, performance).
//
//   parasim_ctl_latency_bench [--runs N] [--domain D]
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;

pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (std::string& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Exit code, or -1 if it did not end within `timeout` (then killed).
int WaitFor(pid_t pid, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  int domain = 150 + getpid() % 50;
  CLI::App app{
      "How long one `parasim-ctl list` takes against an idle parasim-server on loopback, process\n"
      "start to exit, run N times one after the other (bench/README.md)."};
  app.add_option("--runs", runs, "parasim-ctl invocations")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--domain", domain, "DDS domain id (default: 150 + pid % 50)")
      ->check(CLI::Range(0, 232));
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  const std::string dir = "/tmp/parasim_ctl_latency_bench_" + std::to_string(getpid());
  const std::string server_id = "bench";
  const pid_t server = Spawn({PARASIM_SERVER_EXE, "--loopback", "--domain", std::to_string(domain),
                              "--server-id", server_id, "--data-dir", "", "--log-level", "warn"},
                             dir + "_server.log");
  if (server < 0) {
    std::fprintf(stderr, "could not start %s\n", PARASIM_SERVER_EXE);
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the server's set-up, not measured

  std::vector<double> seconds;
  int failures = 0;
  for (int i = 0; i < runs; ++i) {
    const auto start = Clock::now();
    const pid_t ctl = Spawn({PARASIM_CTL_EXE, "--loopback", "--domain", std::to_string(domain),
                             "--server", server_id, "list"},
                            dir + "_ctl.log");
    const int code = ctl < 0 ? -1 : WaitFor(ctl, std::chrono::seconds(20));
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    if (code != 0) ++failures;
    seconds.push_back(s);
    std::printf("run %2d: %.3f s%s\n", i + 1, s, code == 0 ? "" : " (failed)");
  }
  kill(server, SIGINT);
  WaitFor(server, std::chrono::seconds(20));

  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  const double p50 = sorted[sorted.size() / 2];
  std::printf(
      "parasim-ctl list, %d runs against an idle server: p50 %.3f s, max %.3f s, "
      "%d failed; target p50 <= 0.5 s: %s\n",
      runs, p50, sorted.back(), failures, p50 <= 0.5 ? "met" : "NOT met");
  return failures == 0 ? 0 : 1;
}
