// parasim-server: hosts many simulation sessions and streams them over DDS.
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "app/server_config.h"
#include "app/wedge_watch.h"
#include "common/cli_checks.h"
#include "common/error.h"
#include "session/session_manager.h"
#include "transport/dds_error.h"
#include "transport/fastdds_log.h"
#include "transport/server_bridge.h"

#ifndef PARASIM_DEFAULT_SERVER_CONFIG
#define PARASIM_DEFAULT_SERVER_CONFIG "config/server.yaml"
#endif

int main(int argc, char** argv) {
  CLI::App app{
      "parasim-server: simulation sessions of capsules under parachutes, streamed over "
      "DDS (commands and streams: docs/protocol.md, docs/transport.md)"};
  app.set_version_flag("--version", PARASIM_VERSION);
  std::string config_path = PARASIM_DEFAULT_SERVER_CONFIG;
  app.add_option("--config,-c", config_path, "Server configuration file (YAML)")
      ->capture_default_str();
  // Overrides; unset ones keep the configuration file's value.
  std::optional<std::string> server_id, data_dir, missions_dir, qos_file, log_level, security_dir;
  std::optional<int> domain_id, threads, bulk_threads;
  std::optional<double> stream_rate, checkpoint_interval;
  std::optional<int> transport_watchdog;
  std::optional<std::string> recording_failure, bulk_policy, cpu_partition;
  std::optional<size_t> max_sessions;
  bool loopback = false, bulk_spare_cpu = false;
  app.add_option("--server-id", server_id, "Server id: keys are parasim/<id>/...");
  app.add_option("--domain,-d", domain_id, "DDS domain id (0..232)");
  app.add_flag("--loopback", loopback, "Use this host's loopback interface only");
  app.add_option("--data-dir", data_dir, "Folder for the recordings (\"\" for none)");
  app.add_option("--missions-dir", missions_dir, "Folder of the missions CREATE can name");
  app.add_option("--qos-file", qos_file, "QoS profiles (XML)");
  app.add_option("--stream-rate", stream_rate, "Default state stream rate (Hz)");
  // Checked as text: CLI11 reads -5 into the unsigned limit as 2^64 - 5 (no limit at all).
  app.add_option("--max-sessions", max_sessions, "Most sessions at once")
      ->check(parasim::cli::kPositive);
  app.add_option("--threads", threads, "Scheduler threads");
  app.add_option("--bulk-threads", bulk_threads,
                 "Lower-priority threads for bulk work (0: the scheduler threads do it)");
  app.add_flag("--bulk-spare-cpu", bulk_spare_cpu,
               "Keep the bulk threads off the lowest CPU, for interactive work (needs 2+ CPUs)");
  app.add_option("--cpu-partition", cpu_partition,
                 "Split the CPUs between the server's threads (the lowest CPU) and the bulk "
                 "threads (the others), for lockstep STEPs beside long runs: off; always (real-"
                 "time sessions then get one CPU); while_bulk (the shipped configuration's), "
                 "only while bulk work runs on one session per spare CPU and the server's "
                 "threads need little CPU (needs 2+ CPUs; docs/hil.md)")
      ->check(CLI::IsMember(parasim::session::kCpuPartitionModes));
  app.add_option("--bulk-policy", bulk_policy,
                 "The bulk threads' scheduling: nice (at bulk_nice) or idle (Linux SCHED_IDLE: "
                 "CPU time only when nothing else wants it; with --bulk-spare-cpu, for HIL rigs)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  app.add_option("--checkpoint-interval", checkpoint_interval,
                 "Simulated seconds between checkpoints of every session, next to its "
                 "recording (0: none)");
  app.add_option("--recording-failure", recording_failure,
                 "A recording that cannot be written (disk full): continue (unrecorded) or "
                 "pause the session");
  app.add_option("--transport-watchdog", transport_watchdog,
                 "Seconds without a pass of the transport's liveliness loop, or without a "
                 "discovery probe discovered (one every 10 s; at least 30 s), after which the "
                 "server exits with code 70, for a supervisor to restart it (0: no watch)");
  app.add_option("--security-dir", security_dir,
                 "DDS Security: the server's identity folder (identity_ca.pem, cert.pem, key.pem, "
                 "permissions_ca.pem, governance.p7s, permissions.p7s, optional "
                 "identity_crl.pem; scripts/make-security-demo.sh DIR makes DIR/server); replaces "
                 "the configuration's security files (docs/security.md)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  parasim::app::ServerConfig config;
  try {
    parasim::app::LoadServerConfig(config_path, &config);
    if (server_id) config.server_id = *server_id;
    if (domain_id) config.domain_id = *domain_id;
    if (loopback) config.loopback_only = true;
    if (data_dir) config.data_dir = *data_dir;
    if (missions_dir) config.missions_dir = *missions_dir;
    if (qos_file) config.qos_file = *qos_file;
    if (stream_rate) config.default_stream_rate_hz = *stream_rate;
    if (max_sessions) config.max_sessions = *max_sessions;
    if (threads) config.scheduler_threads = *threads;
    if (bulk_threads) config.bulk_threads = *bulk_threads;
    if (bulk_spare_cpu) config.bulk_spare_cpu = true;
    if (bulk_policy) config.bulk_policy = *bulk_policy;
    if (cpu_partition) config.cpu_partition = *cpu_partition;
    if (log_level) config.log_level = *log_level;
    if (checkpoint_interval) config.checkpoint_interval_s = *checkpoint_interval;
    if (recording_failure) config.recording_failure = *recording_failure;
    if (transport_watchdog) config.transport_watchdog_s = *transport_watchdog;
    if (security_dir) config.security = parasim::SecurityFilesInDir(*security_dir);
    parasim::app::ValidateServerConfig(config, "command line");
    std::set<std::string> from_command_line;
    if (data_dir) from_command_line.insert("data_dir");
    if (missions_dir) from_command_line.insert("missions_dir");
    parasim::app::PrepareFolders(config, config_path, from_command_line);
  } catch (const parasim::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }

  auto logger = spdlog::stderr_color_mt("parasim-server");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  // Before any thread starts (Fast DDS' log thread included): the threads inherit the pin.
  parasim::session::CpuPartition cpus;
  if (config.cpu_partition == "always") {
    cpus = parasim::session::PartitionThisThreadsCpus();
    if (cpus.bulk.empty()) {
      spdlog::warn("{}", cpus.why_not);
    } else {
      spdlog::info("cpu_partition: the server's threads on CPU {}, the bulk threads on CPU {}",
                   cpus.interactive, fmt::join(cpus.bulk, ","));
    }
  }
  // Fast DDS' security plugins repeat themselves: a refused peer's certificate error comes with
  // each handshake attempt (every second, for as long as the peer runs), and "No key material
  // yet" with every packet that arrives while keys are being exchanged or after a peer left. The
  // first is logged once a minute; the second is expected and is debug output.
  struct Repeats {
    std::mutex mutex;
    std::map<std::string, std::chrono::steady_clock::time_point> last;
  };
  auto repeats = std::make_shared<Repeats>();
  parasim::transport::RouteFastDdsLog([repeats](parasim::transport::DdsLogLevel level,
                                                std::string_view category,
                                                std::string_view message) {
    auto lvl = level == parasim::transport::DdsLogLevel::kError     ? spdlog::level::err
               : level == parasim::transport::DdsLogLevel::kWarning ? spdlog::level::warn
                                                                    : spdlog::level::debug;
    if (category.substr(0, 8) == "SECURITY") {
      if (message.substr(0, 19) == "No key material yet") lvl = spdlog::level::debug;
      if (lvl != spdlog::level::debug) {
        const auto now = std::chrono::steady_clock::now();
        std::lock_guard<std::mutex> lock(repeats->mutex);
        if (repeats->last.size() > 1000) repeats->last.clear();
        auto [it, fresh] =
            repeats->last.emplace(std::string(category) + " " + std::string(message), now);
        if (!fresh && now - it->second < std::chrono::minutes(1)) return;
        it->second = now;
      }
    }
    spdlog::log(lvl, "fastdds [{}] {}", category, message);
  });

  // Signals are taken synchronously by the main thread: block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::unique_ptr<parasim::transport::ServerBridge> bridge;
  try {
    parasim::transport::ServerBridgeOptions options;
    options.server_id = config.server_id;
    options.domain_id = config.domain_id;
    options.loopback_only = config.loopback_only;
    options.qos_file = config.qos_file;
    options.version = PARASIM_VERSION;
    options.security = config.security;
    options.security_log = [](bool warning, const std::string& message) {
      spdlog::log(warning ? spdlog::level::warn : spdlog::level::info, "{}", message);
    };
    if (config.transport_watchdog_s > 0) {
      options.discovery_probe_period_s = parasim::app::kDiscoveryProbePeriod_s;
    }
    bridge = std::make_unique<parasim::transport::ServerBridge>(options);
  } catch (const std::exception& e) {
    spdlog::error("cannot set up DDS: {}", e.what());
    return 1;
  }
  parasim::session::ManagerOptions manager_options = parasim::app::ToManagerOptions(config);
  manager_options.bulk_cpus = cpus.bulk;
  parasim::session::SessionManager manager(manager_options, bridge.get());
  manager.StartScheduler();
  bridge->Serve(&manager);
  spdlog::info("parasim-server {} ready: server id '{}', domain {}{}, missions {}, data {}{}",
               PARASIM_VERSION, config.server_id, config.domain_id,
               config.loopback_only ? " (loopback)" : "", config.missions_dir,
               config.data_dir.empty() ? "(not recorded)" : config.data_dir,
               config.security.enabled()
                   ? ", DDS Security on (certificate " + config.security.certificate + ")"
                   : std::string());

  // The transport's watch (app/wedge_watch.h): a wedged Fast DDS never recovers, so the server
  // exits for its supervisor to restart it. Written with write(2) and left with _exit: a wedged
  // process's logger or destructors may block.
  std::mutex watch_mutex;
  std::condition_variable watch_cv;
  bool watch_stop = false;
  std::thread watch;
  if (config.transport_watchdog_s > 0) {
    watch = std::thread([&] {
      parasim::app::WedgeWatch wedge(config.transport_watchdog_s);
      const int discovery_limit_s =
          parasim::app::DiscoveryWatchLimit_s(config.transport_watchdog_s);
      parasim::app::WedgeWatch discovery(discovery_limit_s);
      std::unique_lock<std::mutex> lock(watch_mutex);
      while (!watch_cv.wait_for(lock, std::chrono::seconds(1), [&] { return watch_stop; })) {
        std::string what;
        if (wedge.Check(bridge->liveliness_passes())) {
          what = "no pass of its liveliness loop for " +
                 std::to_string(config.transport_watchdog_s) + " s";
        } else if (discovery.Check(bridge->discovery_probes_passed())) {
          what = "its discovery found none of its probes for " + std::to_string(discovery_limit_s) +
                 " s: no new client can discover it";
        } else {
          continue;
        }
        const std::string why = "parasim-server: the transport is wedged (" + what +
                                "; a Fast DDS 2.9 deadlock, docs/transport.md); exiting with "
                                "code 70 for a restart\n";
        (void)!::write(STDERR_FILENO, why.data(), why.size());
        ::_exit(parasim::app::kWedgedExitCode);
      }
    });
  }

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  spdlog::info("{}: shutting down", signal_number == SIGINT ? "SIGINT" : "SIGTERM");
  bridge->Stop();          // no more commands
  if (watch.joinable()) {  // the loop has stopped, cleanly
    {
      std::lock_guard<std::mutex> lock(watch_mutex);
      watch_stop = true;
    }
    watch_cv.notify_all();
    watch.join();
  }
  manager.Stop();  // scheduler threads joined, recordings closed
  bridge.reset();  // DDS entities torn down in reverse order, shared memory released
  spdlog::info("stopped cleanly ({} sessions open at shutdown, recordings closed)",
               manager.session_count());
  parasim::transport::FlushFastDdsLog();
  return 0;
}
