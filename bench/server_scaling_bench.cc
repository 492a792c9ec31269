// Session scaling of the server: how many real-time sessions streaming at 50 Hz the server
// sustains with every sample on time, with the real DDS writers (loopback participant; no reader
// needed for the writer's cost, and one optional monitoring reader can run alongside).
//
// For each session count N it creates N real-time (1x) sessions of the ARD mission at 50 Hz,
// runs them for a few seconds of wall time on the scheduler threads, and reports the lateness of
// every published state sample (wall time of publication minus the wall time it was due):
// p50, p99, max, and the process CPU use. The target: p99 lateness under 5 ms at N >= 200 on
// this 2-core machine. Also the server's memory: resident set idle and per session.
//
//   parasim_server_scaling_bench [--sessions 50,100,200,300] [--seconds 5] [--threads 2]
//                                [--spread 5 | --burst]
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "session/session_manager.h"
#include "transport/fastdds_log.h"
#include "transport/server_bridge.h"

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

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoi(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> counts = {50, 100, 200, 300};
  double seconds = 5;
  int threads = 2;
  bool burst = false;
  double spread_s = 5.0;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--burst") burst = true;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--burst") {
      --i;
      continue;
    }
    if (a == "--sessions")
      counts = ParseList(argv[i + 1]);
    else if (a == "--seconds")
      seconds = std::stod(argv[i + 1]);
    else if (a == "--threads")
      threads = std::stoi(argv[i + 1]);
    else if (a == "--spread")
      spread_s = std::stod(argv[i + 1]);
  }
  parasim::transport::SilenceFastDdsLog();
  const double rss_start = ResidentMiB();
  parasim::transport::ServerBridgeOptions bridge_options;
  bridge_options.server_id = "bench";
  bridge_options.domain_id = 200 + static_cast<int>(getpid() % 30);
  bridge_options.loopback_only = true;
  parasim::transport::ServerBridge bridge(bridge_options);
  parasim::session::ManagerOptions options;
  options.missions_dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  options.max_sessions = 100000;
  options.worker_threads = threads;
  parasim::session::SessionManager manager(options, &bridge);
  manager.set_record_lateness(true);
  manager.StartScheduler();
  bridge.Serve(&manager);
  const double rss_idle = ResidentMiB();
  std::printf(
      "Server scaling: real-time 1x sessions of the ARD mission streaming at 50 Hz,\n"
      "%d scheduler threads, %.0f s of wall time per step, loopback DDS writers,\n"
      "sessions started %s\n",
      threads, seconds,
      burst ? "all at once (equal phases)"
            : ("spread over " + std::to_string(spread_s) + " s").c_str());
  std::printf("  resident set: %.1f MiB before the server, %.1f MiB idle server\n\n", rss_start,
              rss_idle);
  std::printf("  %8s %10s %10s %10s %10s %8s %12s  %s\n", "sessions", "samples", "p50 ms", "p99 ms",
              "max ms", "CPU %", "MiB/session", "on time (p99 < 5 ms)");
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
    // Warm up 1 s (discovery, first allocations), then measure.
    // Sessions start as clients start them: spread over `spread_s` seconds, so that they are in
    // different phases of the mission (with --burst, all at once: every session reaches the
    // drogue snatch, the costliest transient of the run, in the same instant).
    const auto start0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      if (!burst) {
        std::this_thread::sleep_until(
            start0 + std::chrono::microseconds(static_cast<int64_t>(spread_s * 1e6 * i / n)));
      }
      parasim::session::CommandRequest s;
      s.kind = parasim::session::CommandKind::kStart;
      s.session_id = "b" + std::to_string(i);
      manager.Execute(s);
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
    manager.ClearLateness();  // the measured window starts now
    const double cpu0 = CpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = CpuSeconds() - cpu0;
    std::vector<double> lateness = manager.CollectLateness();
    for (double& l : lateness) l *= 1e3;
    const double p99 = Percentile(lateness, 0.99);
    const bool ok = p99 < 5.0 && lateness.size() > static_cast<size_t>(0.9 * n * 50 * seconds);
    if (ok) best = std::max(best, n);
    std::printf("  %8d %10zu %10.3f %10.3f %10.3f %8.0f %12.3f  %s\n", n, lateness.size(),
                Percentile(lateness, 0.5), p99,
                lateness.empty() ? 0.0 : *std::max_element(lateness.begin(), lateness.end()),
                100 * cpu / wall, (rss_after - rss_before) / n, ok ? "yes" : "NO");
  }
  std::printf("\n  most sessions with every sample on time: %d (target >= 200): %s\n", best,
              best >= 200 ? "met" : "NOT met");
  bridge.Stop();
  manager.Stop();
  return 0;
}
