// How long one `parasim-ctl list` takes against an idle real server on loopback, as a user runs
// it: process start, discovery, LIST and its reply, exit. Starts parasim-server on a domain of its
// own, runs parasim-ctl N times one after the other, prints every time, p50, p90 and max, and
// says whether the p50 meets the 0.5 s target (README, performance). With --security-dir, both
// run with DDS Security (the server's and the operator's identities of a folder made by
// scripts/make-security-demo.sh); with --loss, every process drops that fraction of the UDP
// datagrams it sends (datagram_loss_shim.cc, preloaded), to see how discovery copes.
//
//   parasim_ctl_latency_bench [--runs N] [--domain D] [--security-dir DIR] [--loss F]
//                             [--timeout S]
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
#include "percentile.h"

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
  std::string security_dir;
  app.add_option("--security-dir", security_dir,
                 "DDS Security for both: DIR/server for the server, DIR/operator for parasim-ctl "
                 "(a folder made by scripts/make-security-demo.sh)")
      ->check(CLI::ExistingDirectory);
  double loss = 0;
  app.add_option("--loss", loss,
                 "fraction of the UDP datagrams every process drops when it sends them")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  double timeout_s = 5;
  app.add_option("--timeout", timeout_s, "parasim-ctl's --timeout, in seconds")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  // The spawned processes inherit the shim; this one, already loaded, sends no datagram.
  if (loss > 0) {
    setenv("LD_PRELOAD", PARASIM_DATAGRAM_LOSS_SHIM, 1);
    setenv("PARASIM_DATAGRAM_LOSS", std::to_string(loss).c_str(), 1);
  }
  // Appends the identity's --security-dir (both programs take it among their options).
  auto with_security = [&](std::vector<std::string> command, const char* identity) {
    if (!security_dir.empty()) {
      command.insert(command.end(), {"--security-dir", security_dir + "/" + identity});
    }
    return command;
  };
  const std::string dir = "/tmp/parasim_ctl_latency_bench_" + std::to_string(getpid());
  const std::string server_id = "bench";
  const pid_t server =
      Spawn(with_security({PARASIM_SERVER_EXE, "--loopback", "--domain", std::to_string(domain),
                           "--server-id", server_id, "--data-dir", "", "--log-level", "warn"},
                          "server"),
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
    std::vector<std::string> command =
        with_security({PARASIM_CTL_EXE, "--loopback", "--domain", std::to_string(domain),
                       "--server", server_id, "--timeout", std::to_string(timeout_s)},
                      "operator");
    command.push_back("list");
    const pid_t ctl = Spawn(command, dir + "_ctl.log");
    const int code =
        ctl < 0 ? -1 : WaitFor(ctl, std::chrono::seconds(20 + static_cast<int>(2 * timeout_s)));
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    if (code != 0) ++failures;
    seconds.push_back(s);
    std::printf("run %2d: %.3f s%s\n", i + 1, s, code == 0 ? "" : " (failed)");
  }
  kill(server, SIGINT);
  WaitFor(server, std::chrono::seconds(20));

  using parasim::bench::Percentile;
  const double p50 = Percentile(seconds, 0.5);
  const double p90 = Percentile(seconds, 0.9);
  std::printf(
      "parasim-ctl list, %d runs against an idle server (DDS Security %s, %.0f %% of datagrams "
      "dropped): p50 %.3f s, p90 %.3f s, max %.3f s, %d failed; target p50 <= 0.5 s: %s\n",
      runs, security_dir.empty() ? "off" : "on", 100 * loss, p50, p90, Percentile(seconds, 1.0),
      failures, p50 <= 0.5 ? "met" : "NOT met");
  return failures == 0 ? 0 : 1;
}
