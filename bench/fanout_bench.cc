// Fan-out: one session streaming at 1 kHz to 8 subscriber processes with the reliable state QoS;
// each counts the samples it received and the gaps in the sequence numbers (lost samples).
//
//   parasim_fanout_bench [--subscribers 8] [--rate 1000] [--seconds 10]
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"
#include "parasim/client/parasim_client.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;

pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!out_path.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

// A subscriber process: counts samples and sequence gaps of one session for `seconds`, prints
// "received first last gaps lost" and exits.
int Subscriber(int domain, const std::string& server_id, double seconds) {
  parasim::client::SetDdsLogging(parasim::client::DdsLogging::kSilent);
  parasim::client::ClientOptions o;
  o.domain_id = domain;
  o.server_id = server_id;
  o.loopback_only = true;
  parasim::client::Client client(o);
  std::mutex mutex;
  uint64_t received = 0, first = 0, last = 0, gaps = 0, lost = 0;
  parasim::client::SubscriptionCallbacks callbacks;
  callbacks.on_state = [&](const parasim::client::StateSample& s) {
    std::lock_guard<std::mutex> lock(mutex);
    if (received == 0) first = s.seq;
    if (received > 0 && s.seq != last + 1) {
      ++gaps;
      lost += s.seq > last ? s.seq - last - 1 : 0;
    }
    last = s.seq;
    ++received;
  };
  parasim::client::SubscribeOptions options;
  options.state_history_depth = 256;  // a consumer of every sample, not a display
  auto subscribed = client.Subscribe("parasim/" + server_id + "/fan/state", callbacks, options);
  if (!subscribed.ok()) return 1;
  parasim::client::Subscription sub = std::move(subscribed).value();
  std::printf("subscribed\n");
  std::fflush(stdout);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  sub.Stop();
  std::lock_guard<std::mutex> lock(mutex);
  std::printf("%llu %llu %llu %llu %llu\n", static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(last),
              static_cast<unsigned long long>(gaps), static_cast<unsigned long long>(lost));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 5 && std::string(argv[1]) == "--subscriber") {
    return Subscriber(std::atoi(argv[2]), argv[3], std::atof(argv[4]));
  }
  int subscribers = 8;
  double rate = 1000, seconds = 10;
  CLI::App app{
      "Fan-out: one session of a real parasim-server streaming to N subscriber processes with\n"
      "the reliable state QoS, each counting what it received and lost (bench/README.md)."};
  app.add_option("--subscribers", subscribers, "Subscriber processes")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--rate", rate, "The session's sample rate, Hz")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--seconds", seconds, "Wall time to stream")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  parasim::client::SetDdsLogging(parasim::client::DdsLogging::kSilent);
  const int domain = 100 + static_cast<int>(getpid() % 50);
  const std::string server_id = "fan" + std::to_string(getpid());
  const pid_t server = Spawn({PARASIM_SERVER_EXE, "--loopback", "--domain", std::to_string(domain),
                              "--server-id", server_id, "--data-dir", "", "--log-level", "warn"},
                             "");
  parasim::client::ClientOptions o;
  o.domain_id = domain;
  o.server_id = server_id;
  o.loopback_only = true;
  int exit_code = 0;
  {
    parasim::client::Client client(o);
    if (!client.WaitForServer(std::chrono::seconds(20)).ok()) {
      std::fprintf(stderr, "no server\n");
      kill(server, SIGKILL);
      return 1;
    }
    parasim::client::CreateRequest create;
    create.session_id = "fan";
    create.mission_name = "ard";
    create.clock_mode = parasim::client::ClockMode::kRealTime;
    create.stream_rate_hz = rate;
    auto created = client.Create(create);
    if (!created.ok() || !created->ok()) {
      std::fprintf(stderr, "create failed\n");
      kill(server, SIGKILL);
      return 1;
    }
    std::vector<pid_t> children;
    std::vector<std::string> outputs;
    const double listen_s = seconds + 2;
    for (int i = 0; i < subscribers; ++i) {
      outputs.push_back("/tmp/parasim_fanout_" + std::to_string(getpid()) + "_" +
                        std::to_string(i));
      children.push_back(Spawn({"/proc/self/exe", "--subscriber", std::to_string(domain), server_id,
                                std::to_string(listen_s)},
                               outputs.back()));
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));  // discovery of all subscribers
    if (auto started = client.Start("fan"); !started.ok() || !started->ok()) {
      std::fprintf(stderr, "start failed\n");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    auto paused = client.Pause("fan");
    const uint64_t published = paused.ok() && paused->result_state ? paused->result_state->seq : 0;
    for (pid_t c : children) waitpid(c, nullptr, 0);
    std::printf(
        "Fan-out: one real-time session streaming at %.0f Hz, %d subscriber processes, "
        "reliable state QoS, %.0f s\n",
        rate, subscribers, seconds);
    std::printf("  %-12s %10s %10s %10s %8s %8s\n", "subscriber", "received", "first seq",
                "last seq", "gaps", "lost");
    unsigned long long total_lost = 0;
    for (int i = 0; i < subscribers; ++i) {
      FILE* f = std::fopen(outputs[i].c_str(), "r");
      char line[256] = {0};
      unsigned long long received = 0, first = 0, last = 0, gaps = 0, lost = 0;
      while (f && std::fgets(line, sizeof line, f)) {
        std::sscanf(line, "%llu %llu %llu %llu %llu", &received, &first, &last, &gaps, &lost);
      }
      if (f) std::fclose(f);
      std::remove(outputs[i].c_str());
      total_lost += lost;
      std::printf("  %-12d %10llu %10llu %10llu %8llu %8llu\n", i, received, first, last, gaps,
                  lost);
    }
    std::printf("  published by the server (seq of the last state): %llu\n",
                static_cast<unsigned long long>(published));
    std::printf("  samples lost over all subscribers: %llu (target 0): %s\n", total_lost,
                total_lost == 0 ? "met" : "NOT met");
    exit_code = total_lost == 0 ? 0 : 3;
  }
  kill(server, SIGTERM);
  waitpid(server, nullptr, 0);
  return exit_code;
}
