// Session scaling of the server: how many real-time sessions streaming at 50 Hz the server
// sustains with every sample on time, as the server runs by default: the real DDS writers
// (loopback participant), every session recorded to disk at full rate, and one display process
// subscribed to the state of every session (reliable, 8 samples a session) that counts what
// it receives and the gaps in each session's sequence numbers.
//
// For each session count N it creates N real-time (1x) sessions of the ARD mission at 50 Hz,
// starts them together (one START after the other, as fast as the manager takes them; the
// server spreads their phases over the 20 ms period), runs them for a few seconds of wall time
// and reports the lateness of every published state sample (wall time of publication minus the
// wall time it was due on the session's own clock): p50, p99, max, the process CPU, the memory
// per session, what the display received and lost, and the machine's UDP datagrams sent per
// second and dropped at a full receive buffer (/proc/net/snmp: other processes count too). Target:
// p99 lateness under 5 ms and no sample lost with N >= 500 on this 2-core machine; 1,000 if the CPU
// allows.
//
//   parasim_server_scaling_bench [--sessions 200,500,1000] [--seconds 5] [--threads 2]
//                                [--spread S] [--no-record] [--no-display] [--frames]
//                                [--cpu-partition off|always|while_bulk] [--bulk]
//
// --spread S starts the sessions over S seconds instead (different mission phases, as sessions
// started by different clients are). --cpu-partition splits the CPUs as the server's
// cpu_partition does (always: its threads on the lowest CPU, the bulk threads on the others;
// while_bulk, the server's default: so only while bulk work runs; the display process keeps
// every CPU), to measure what that costs real-time sessions. --bulk runs bulk work beside
// them: an SM2 session run to the ground again and again (RUN_UNTIL, then RESET), as another
// client's long runs are.
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"
#include "parasim/client/parasim_client.h"
#include "percentile.h"
#include "session/session_manager.h"
#include "transport/fastdds_log.h"
#include "transport/server_bridge.h"

extern char** environ;

namespace {

double ResidentMiB() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// UDP counters of the whole machine (/proc/net/snmp): datagrams sent, and datagrams dropped
// because a receiver's socket buffer was full. Other processes count too: read them on an
// otherwise quiet loopback.
struct UdpCounters {
  unsigned long long out = 0;
  unsigned long long rcvbuf_errors = 0;
};
UdpCounters ReadUdpCounters() {
  std::ifstream in("/proc/net/snmp");
  std::string names, values;
  while (std::getline(in, names)) {
    if (names.rfind("Udp:", 0) != 0) continue;
    std::getline(in, values);
    std::istringstream n(names), v(values);
    std::string name, value;
    UdpCounters c;
    while (n >> name && v >> value) {
      if (name == "OutDatagrams") c.out = std::stoull(value);
      if (name == "RcvbufErrors") c.rcvbuf_errors = std::stoull(value);
    }
    return c;
  }
  return {};
}

using parasim::bench::Percentile;

// The display: a child process subscribed to parasim/<server>/*/state, reliable, keeping 8
// samples per session (it must see every one). On each line "report" on its stdin it prints
// "received R lost L" for the time since the previous report (L: the gaps in each session's
// seq) and the process' CPU seconds in that time, and starts counting again; it ends when stdin
// closes.
int Display(int domain, const std::string& server_id, bool frames) {
  parasim::client::ClientOptions o;
  o.domain_id = domain;
  o.server_id = server_id;
  o.loopback_only = true;
  o.receive_buffer_bytes = 4u << 20;  // a display of hundreds of sessions (ClientOptions)
  o.client_id = "bench-display-" + std::to_string(getpid());
  parasim::client::Client client(o);
  std::mutex mutex;
  std::map<std::string, uint64_t> last_seq;
  uint64_t received = 0, lost = 0;
  parasim::client::SubscriptionCallbacks callbacks;
  callbacks.on_state = [&](const parasim::client::StateSample& s) {
    // The bulk session (--bulk) streams a RUN_UNTIL, held to the server's wall-clock cap
    // (docs/protocol.md, "Streams"): its seq skips the samples not streamed by design.
    if (s.session_id == "bulk") return;
    std::lock_guard<std::mutex> lock(mutex);
    ++received;
    uint64_t& last = last_seq[s.session_id];
    if (last != 0 && s.seq > last + 1) lost += s.seq - last - 1;
    if (s.seq > last) last = s.seq;
  };
  parasim::client::SubscribeOptions options;
  options.state_history_depth = 8;
  options.state_frames = frames;
  auto sub = client.Subscribe("parasim/" + server_id + "/*/state", callbacks, options);
  if (!sub.ok()) {
    std::fprintf(stderr, "display: %s\n", sub.status().ToString().c_str());
    return 1;
  }
  std::printf("display ready\n");
  std::fflush(stdout);
  std::string line;
  double cpu_before = CpuSeconds();
  while (std::getline(std::cin, line)) {
    std::lock_guard<std::mutex> lock(mutex);
    if (line == "forget") {
      last_seq.clear();  // the next sessions reuse the ids
    } else {
      std::printf("received %llu lost %llu cpu %.3f\n", static_cast<unsigned long long>(received),
                  static_cast<unsigned long long>(lost), CpuSeconds() - cpu_before);
    }
    std::fflush(stdout);
    received = lost = 0;
    cpu_before = CpuSeconds();
  }
  return 0;
}

// The display child, driven through two pipes.
class DisplayProcess {
 public:
  DisplayProcess(const char* self, int domain, const std::string& server_id, bool frames) {
    int to_child[2], from_child[2];
    if (pipe(to_child) != 0 || pipe(from_child) != 0) std::exit(1);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, to_child[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, from_child[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, to_child[1]);
    posix_spawn_file_actions_addclose(&actions, from_child[0]);
    std::vector<std::string> argv = {self, "--display", std::to_string(domain), server_id,
                                     frames ? "frames" : "states"};
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    if (posix_spawn(&pid_, self, &actions, nullptr, args.data(), environ) != 0) std::exit(1);
    posix_spawn_file_actions_destroy(&actions);
    close(to_child[0]);
    close(from_child[1]);
    to_ = fdopen(to_child[1], "w");
    from_ = fdopen(from_child[0], "r");
    if (ReadLine().rfind("display ready", 0) != 0) {
      std::fprintf(stderr, "the display did not start\n");
      std::exit(1);
    }
  }
  pid_t pid() const { return pid_; }
  ~DisplayProcess() {
    std::fclose(to_);
    int status = 0;
    waitpid(pid_, &status, 0);
    std::fclose(from_);
  }
  void Say(const char* what) {
    std::fprintf(to_, "%s\n", what);
    std::fflush(to_);
  }
  struct Counts {
    uint64_t received = 0;
    uint64_t lost = 0;
    double cpu_s = 0;
  };
  // Received, lost and the display's CPU seconds since the previous report.
  Counts Report() {
    Say("report");
    unsigned long long received = 0, lost = 0;
    double cpu = 0;
    std::sscanf(ReadLine().c_str(), "received %llu lost %llu cpu %lf", &received, &lost, &cpu);
    return {received, lost, cpu};
  }

 private:
  std::string ReadLine() {
    char buffer[256] = {0};
    if (std::fgets(buffer, sizeof buffer, from_) == nullptr) return "";
    return buffer;
  }
  pid_t pid_ = 0;
  std::FILE* to_ = nullptr;
  std::FILE* from_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--display") {
    parasim::transport::SilenceFastDdsLog();
    return Display(std::atoi(argv[2]), argv[3], std::string(argv[4]) == "frames");
  }
  std::vector<int> counts = {200, 500, 1000};
  double seconds = 5;
  int threads = 2;
  double spread_s = 0;
  bool no_record = false, no_display = false, frames = false, bulk = false;
  std::string cpu_partition = "while_bulk";  // the server's default (config/server.yaml)
  CLI::App app{
      "Session scaling: N real-time sessions of the ARD mission at 50 Hz in one server, recorded\n"
      "and watched by one display process; the lateness of every sample (bench/README.md)."};
  app.add_option("--sessions", counts, "Session counts to measure, one after the other")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--seconds", seconds, "Wall time each count runs")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--threads", threads, "The server's scheduler threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  app.add_option("--spread", spread_s,
                 "Start the sessions over this many seconds instead of together (different "
                 "mission phases, as sessions started by different clients are)")
      ->capture_default_str()
      ->check(parasim::cli::kNonNegative);
  app.add_flag("--no-record", no_record, "Do not record the sessions to disk");
  app.add_flag("--no-display", no_display, "No display process");
  app.add_flag("--frames", frames, "The display subscribes to state frames instead of states");
  app.add_option("--cpu-partition", cpu_partition,
                 "Split the CPUs as the server's cpu_partition does: the server's threads on "
                 "the lowest, the bulk threads on the others, always or while_bulk (the "
                 "server's default), or off (the display keeps every CPU)")
      ->capture_default_str()
      ->check(CLI::IsMember(parasim::session::kCpuPartitionModes));
  app.add_flag("--bulk", bulk,
               "Bulk work beside the real-time sessions: an SM2 session run to the ground "
               "again and again");
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  const bool record = !no_record, display = !no_display;
  parasim::transport::SilenceFastDdsLog();
  // The recordings of runs that were killed before they could remove them (gigabytes each at
  // 500 sessions): a folder whose process is gone is removed.
  {
    std::error_code ec;
    for (const auto& e :
         std::filesystem::directory_iterator(std::filesystem::temp_directory_path(), ec)) {
      const std::string name = e.path().filename().string();
      const std::string prefix = "parasim_scaling_";
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string pid = name.substr(prefix.size());
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (std::filesystem::exists("/proc/" + pid, ec)) continue;
      std::filesystem::remove_all(e.path(), ec);
    }
  }
  const double rss_start = ResidentMiB();
  const std::string data_dir = record ? (std::filesystem::temp_directory_path() /
                                         ("parasim_scaling_" + std::to_string(getpid())))
                                            .string()
                                      : std::string();
  parasim::session::CpuPartition partition;
  const bool always = cpu_partition == "always";
  if (always) {
    // Before the transport and the workers start: they inherit the pin.
    partition = parasim::session::PartitionThisThreadsCpus();
    if (partition.bulk.empty()) {
      std::fprintf(stderr, "--cpu-partition: %s\n", partition.why_not.c_str());
      return 1;
    }
  }
  parasim::transport::ServerBridgeOptions bridge_options;
  bridge_options.server_id = "bench";
  bridge_options.domain_id = 200 + static_cast<int>(getpid() % 30);
  bridge_options.loopback_only = true;
  parasim::transport::ServerBridge bridge(bridge_options);
  parasim::session::ManagerOptions options;
  options.missions_dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  options.data_dir = data_dir;
  options.max_sessions = 100000;
  options.worker_threads = threads;
  options.max_commands_per_s_per_client = 0;
  options.bulk_cpus = partition.bulk;
  options.partition_while_bulk = cpu_partition == "while_bulk";
  parasim::session::SessionManager manager(options, &bridge);
  manager.set_record_lateness(true);
  manager.StartScheduler();
  bridge.Serve(&manager);
  const double rss_idle = ResidentMiB();
  std::unique_ptr<DisplayProcess> viewer;
  if (display) {
    viewer = std::make_unique<DisplayProcess>(argv[0], bridge_options.domain_id,
                                              bridge_options.server_id, frames);
    // A client of its own, as a display on the same host is: not held to the server's CPU.
    if (always) {
      cpu_set_t every_cpu;
      CPU_ZERO(&every_cpu);
      CPU_SET(partition.interactive, &every_cpu);
      for (int cpu : partition.bulk) CPU_SET(cpu, &every_cpu);
      if (sched_setaffinity(viewer->pid(), sizeof every_cpu, &every_cpu) != 0) {
        std::fprintf(stderr, "cannot give the display every CPU: %s\n", std::strerror(errno));
        return 1;
      }
    }
  }
  std::printf(
      "Server scaling: real-time 1x sessions of the ARD mission streaming at 50 Hz,\n"
      "%d scheduler threads, %.0f s of wall time per step, loopback DDS writers, recording %s,\n"
      "%s, sessions started %s\n",
      threads, seconds, record ? "on" : "off",
      !display ? "no display"
      : frames ? "one display process subscribed to every session's state (reliable, in frames)"
               : "one display process subscribed to every session's state (reliable)",
      spread_s > 0 ? ("over " + std::to_string(spread_s) + " s").c_str() : "together");
  if (always) {
    std::printf(
        "  cpu_partition always: the server's threads on CPU %d alone, the display on "
        "any\n",
        partition.interactive);
  } else {
    std::printf("  cpu_partition %s\n", cpu_partition.c_str());
  }
  // Bulk work beside the real-time sessions (--bulk): a lockstep SM2 session run to the ground
  // again and again, as another client's RUN_UNTILs are.
  std::atomic<bool> bulk_stop{false};
  std::atomic<int> bulk_runs{0};
  std::thread bulk_client;
  if (bulk) {
    parasim::session::CommandRequest c;
    c.kind = parasim::session::CommandKind::kCreate;
    c.session_id = "bulk";
    c.mission_name = "ard";
    c.model = "sm2";
    c.clock_mode = parasim::session::ClockMode::kLockstep;
    if (const auto r = manager.Execute(c); !r.status.ok()) {
      std::fprintf(stderr, "create bulk failed: %s\n", r.status.ToString().c_str());
      return 1;
    }
    bulk_client = std::thread([&] {
      while (!bulk_stop) {
        parasim::session::CommandRequest run;
        run.kind = parasim::session::CommandKind::kRunUntil;
        run.session_id = "bulk";
        run.until.kind = parasim::protocol::UntilKind::kAltitude;
        run.until.value = 0;
        if (manager.Execute(run).status.ok()) ++bulk_runs;
        parasim::session::CommandRequest reset;
        reset.kind = parasim::session::CommandKind::kReset;
        reset.session_id = "bulk";
        manager.Execute(reset);
      }
    });
    std::printf("  bulk work beside them: an SM2 session run to the ground again and again\n");
  }
  std::printf("  resident set: %.1f MiB before the server, %.1f MiB idle server\n\n", rss_start,
              rss_idle);
  std::printf("  %8s %10s %9s %9s %9s %6s %11s %10s %6s %6s %9s %8s  %s\n", "sessions", "samples",
              "p50 ms", "p99 ms", "max ms", "CPU %", "MiB/session", "displayed", "lost", "disp %",
              "UDP out/s", "UDP drop", "on time (p99 < 5 ms, none lost)");
  int created = 0;
  int best = 0;
  for (int n : counts) {
    // Delete the previous sessions, create n new ones and start them together.
    for (int i = 0; i < created; ++i) {
      parasim::session::CommandRequest del;
      del.kind = parasim::session::CommandKind::kDelete;
      del.session_id = "b" + std::to_string(i);
      manager.Execute(del);
    }
    if (viewer) viewer->Say("forget");
    const double rss_before = ResidentMiB();
    for (int i = 0; i < n; ++i) {
      parasim::session::CommandRequest r;
      r.kind = parasim::session::CommandKind::kCreate;
      r.session_id = "b" + std::to_string(i);
      r.mission_name = "ard";
      r.clock_mode = parasim::session::ClockMode::kRealTime;
      r.stream_rate_hz = 50;
      const auto result = manager.Execute(r);
      if (!result.status.ok()) {
        std::fprintf(stderr, "create failed: %s\n", result.status.ToString().c_str());
        return 1;
      }
    }
    created = n;
    const double rss_after = ResidentMiB();
    // Let the display discover the new writers, then start.
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const auto start0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      if (spread_s > 0) {
        std::this_thread::sleep_until(
            start0 + std::chrono::microseconds(static_cast<int64_t>(spread_s * 1e6 * i / n)));
      }
      parasim::session::CommandRequest s;
      s.kind = parasim::session::CommandKind::kStart;
      s.session_id = "b" + std::to_string(i);
      manager.Execute(s);
    }
    // Warm up 1 s (the first allocations, the drogue's mortar fire), then measure.
    std::this_thread::sleep_for(std::chrono::seconds(1));
    manager.ClearLateness();  // the measured window starts now
    if (viewer) viewer->Report();
    const UdpCounters udp0 = ReadUdpCounters();
    const double cpu0 = CpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = CpuSeconds() - cpu0;
    const UdpCounters udp1 = ReadUdpCounters();
    std::vector<double> lateness = manager.CollectLateness();
    // What the display got of the window, once the samples in flight have arrived.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const DisplayProcess::Counts shown = viewer ? viewer->Report() : DisplayProcess::Counts{};
    const uint64_t displayed = shown.received, lost = shown.lost;
    for (double& l : lateness) l *= 1e3;
    const double p99 = Percentile(lateness, 0.99);
    const bool ok =
        p99 < 5.0 && lateness.size() > static_cast<size_t>(0.9 * n * 50 * seconds) && lost == 0;
    if (ok) best = std::max(best, n);
    std::printf("  %8d %10zu %9.3f %9.3f %9.3f %6.0f %11.3f %10llu %6llu %6.0f %9.0f %8llu  %s\n",
                n, lateness.size(), Percentile(lateness, 0.5), p99,
                lateness.empty() ? 0.0 : *std::max_element(lateness.begin(), lateness.end()),
                100 * cpu / wall, (rss_after - rss_before) / n,
                static_cast<unsigned long long>(displayed), static_cast<unsigned long long>(lost),
                100 * shown.cpu_s / (wall + 0.5), static_cast<double>(udp1.out - udp0.out) / wall,
                udp1.rcvbuf_errors - udp0.rcvbuf_errors, ok ? "yes" : "NO");
    std::fflush(stdout);
  }
  std::printf("\n  most sessions with every sample on time: %d (target >= 500): %s\n", best,
              best >= 500 ? "met" : "NOT met");
  if (cpu_partition == "while_bulk") {
    std::printf("  cpu_partition while_bulk: the CPUs split %llu times\n",
                static_cast<unsigned long long>(manager.CpuPartitionSplits()));
  }
  if (bulk) {
    std::printf("  SM2 runs to the ground beside them: %d\n", bulk_runs.load());
    bulk_stop = true;
    // The run in progress ends with the manager's Stop (cancelled), which its Execute returns.
  }
  viewer.reset();
  bridge.Stop();
  manager.Stop();
  if (bulk_client.joinable()) bulk_client.join();
  if (!data_dir.empty()) std::filesystem::remove_all(data_dir);
  return 0;
}
