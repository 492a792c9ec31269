// parasim-replay: streams a recorded session (docs/recording.md) again over DDS, as a server
// would have streamed it: parasim/<server_id>/<session_id>/{state,info}, paced by the recorded
// simulated time times a time scale.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "common/cli_checks.h"
#include "common/error.h"
#include "common/identifier.h"
#include "session/recorder.h"
#include "sim/results.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"
#include "transport/server_bridge.h"

int main(int argc, char** argv) {
  CLI::App app{
      "parasim-replay: stream a recorded session again (a run folder of a server's "
      "data directory, or any `parasim run --out` CSV)"};
  std::string input, server_id = "replay", session_id, qos_file;
  int domain = 0;
  bool loopback = false, loop = false;
  double time_scale = 1.0, rate_hz = 50.0, start_delay_s = 0.5;
  app.add_option("recording", input, "Run folder (with state.csv) or a time-history CSV")
      ->required()
      ->check(CLI::ExistingPath);
  app.add_option("--domain,-d", domain, "DDS domain id")
      ->capture_default_str()
      ->check(CLI::Range(0, parasim::transport::kMaxDomainId));
  app.add_option("--server-id", server_id, "Server id of the replayed keys")->capture_default_str();
  app.add_option("--session", session_id,
                 "Session id of the replayed keys (default: the "
                 "recording's folder name)");
  app.add_option("--time-scale", time_scale,
                 "Simulated seconds per wall second (0 = as fast "
                 "as possible)")
      ->capture_default_str()
      ->check(parasim::cli::kNonNegative);
  app.add_option("--rate", rate_hz, "State stream rate (Hz)")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--start-delay", start_delay_s,
                 "Seconds to wait before the first sample, for readers to discover the "
                 "stream (its samples are not kept for late joiners)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--loop", loop, "Start again at the end");
  app.add_flag("--loopback", loopback, "Use this host's loopback interface only");
  app.add_option("--qos-file", qos_file, "QoS profiles (XML)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // 2: bad usage, as in every parasim program
  }

  namespace fs = std::filesystem;
  fs::path csv = input;
  if (fs::is_directory(csv)) csv /= "state.csv";
  const fs::path folder = fs::is_directory(input) ? fs::path(input) : fs::path(input).parent_path();
  // A run folder (<start>-run-<n>, or run-<n> of older servers) lies in its session's folder;
  // its samples are replayed as that run.
  const std::optional<uint32_t> recorded_run =
      parasim::session::RunOfFolderName(folder.filename().string());
  const bool session_given = !session_id.empty();
  if (!session_given) {
    const std::string name = folder.filename().string();
    session_id = recorded_run ? folder.parent_path().filename().string() : name;
    if (session_id.empty()) session_id = "replay";
  }
  // A folder's name need not be an identifier ("my run", ".."): say where the id came from.
  if (parasim::Status s = parasim::ValidateIdentifier(session_id, "session id"); !s.ok()) {
    std::cerr << "error: " << (session_given ? "--session: " : "") << s.message()
              << (session_given ? "" : " (from the recording's folder name; give --session ID)")
              << "\n";
    return 2;
  }
  if (parasim::Status s = parasim::ValidateIdentifier(server_id, "server id"); !s.ok()) {
    std::cerr << "error: --server-id: " << s.message() << "\n";
    return 2;
  }
  parasim::sim::TimeHistory history;
  try {
    history = parasim::sim::ReadTimeHistoryCsv(csv.string());
    for (const std::string& warning : history.warnings) std::cerr << "warning: " << warning << "\n";
  } catch (const parasim::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (history.samples.empty()) {
    std::cerr << "error: " << csv.string() << ": no samples\n";
    return 2;
  }
  parasim::transport::SilenceFastDdsLog();
  parasim::transport::ServerBridgeOptions options;
  options.server_id = server_id;
  options.domain_id = domain;
  options.loopback_only = loopback;
  options.qos_file = qos_file;
  std::unique_ptr<parasim::transport::ServerBridge> bridge;
  try {
    bridge = std::make_unique<parasim::transport::ServerBridge>(options);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  parasim::session::SessionInfoView info;
  info.session_id = session_id;
  info.run = recorded_run.value_or(1);
  info.mission_name = "replay of " + csv.string();
  info.model = "replay";
  info.clock_mode = parasim::session::ClockMode::kRealTime;
  info.time_scale = time_scale;
  info.stream_rate_hz = rate_hz;
  info.status = parasim::session::SessionStatus::kRunning;
  auto now_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  info.created_wall_time_ns = now_ns();
  std::cout << "replaying " << history.samples.size() << " samples of " << csv.string()
            << " as parasim/" << server_id << "/" << session_id << " on domain " << domain
            << std::endl;
  std::this_thread::sleep_for(std::chrono::duration<double>(start_delay_s));  // readers match
  uint64_t seq = 0;
  do {
    info.seq++;
    bridge->OnInfo(info, now_ns());
    const auto wall0 = std::chrono::steady_clock::now();
    const double t0 = history.samples.front().time_s;
    double next_stream_s = t0;
    for (const parasim::sim::Sample& s : history.samples) {
      if (s.time_s + 1e-9 < next_stream_s && &s != &history.samples.back()) continue;
      while (next_stream_s <= s.time_s + 1e-9) next_stream_s += 1.0 / rate_hz;
      if (time_scale > 0) {
        std::this_thread::sleep_until(
            wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double>((s.time_s - t0) / time_scale)));
      }
      info.sim_time_s = s.time_s;
      bridge->OnState(info.session_id, info.run, history.parachute_names, s, ++seq, now_ns());
    }
  } while (loop);
  info.status = parasim::session::SessionStatus::kFinished;
  info.seq++;
  bridge->OnInfo(info, now_ns());
  std::cout << "replayed " << seq << " state samples" << std::endl;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the last ones be acknowledged
  return 0;
}
