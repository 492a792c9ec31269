// parasim-server's configuration: config/server.yaml, then command-line overrides.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "common/security_files.h"
#include "session/session_manager.h"

namespace parasim::app {

struct ServerConfig {
  std::string server_id = "local";
  int domain_id = 0;
  bool loopback_only = false;
  std::string data_dir;
  std::string missions_dir;
  /// Besides missions_dir, folders whose files an inline mission may name as tables.
  std::vector<std::string> table_dirs;
  std::string qos_file;
  double default_stream_rate_hz = 50;
  int scheduler_threads = 2;
  /// Lower-priority threads for bulk work (session::ManagerOptions::bulk_threads) and their nice.
  int bulk_threads = 2;
  int bulk_nice = 10;
  /// session::ManagerOptions::bulk_spare_cpu.
  bool bulk_spare_cpu = false;
  /// session::ManagerOptions::bulk_policy: "nice" or "idle".
  std::string bulk_policy = "nice";
  /// Split the CPUs between interactive and bulk work (session/cpu_partition.h): "off";
  /// "always", the server's threads (the transport's, the workers) on the lowest CPU it may use
  /// for good, the bulk threads on the others (session::PartitionThisThreadsCpus; costs
  /// real-time sessions and commands every CPU but one); "while_bulk" (the default), the same
  /// split only while bulk work runs on at most as many sessions as the bulk CPUs and the
  /// interactive threads need little CPU (session::WhileBulkCpuPartition). YAML's true and
  /// false read as always and off.
  std::string cpu_partition = "while_bulk";
  std::string log_level = "info";
  size_t max_sessions = 256;
  double max_stream_rate_hz = 1000;
  double min_time_scale = 0.1;
  double max_time_scale = 100;
  size_t max_mission_yaml_bytes = 1 << 20;
  size_t max_queue_depth = 64;
  double max_commands_per_s_per_client = 20000;
  /// Output samples of one run at most (session::SessionLimits::max_run_samples); 0: no limit.
  long max_run_samples = 0;
  /// Simulated seconds between checkpoints of every session, written next to its recording
  /// (session::SessionLimits::checkpoint_interval_s, docs/checkpoints.md); 0: none.
  double checkpoint_interval_s = 0;
  /// What a session does when its recording cannot be written (a full disk): "continue"
  /// (unrecorded) or "pause" (session::ManagerOptions::pause_on_recording_failure).
  std::string recording_failure = "continue";
  /// Lockstep watchdog (session::SessionLimits::lockstep_watchdog_s, docs/hil.md): wall
  /// seconds a lockstep session may wait for its next STEP; 0: none. With the pause, a session
  /// that waited longer is PAUSED until a RESUME.
  double lockstep_watchdog_s = 0;
  bool lockstep_watchdog_pause = false;
  /// Seconds without a pass of the transport's liveliness loop, or without a discovery probe
  /// discovered (app::DiscoveryWatchLimit_s), after which the server exits with
  /// app::kWedgedExitCode (app/wedge_watch.h); 0: no watch and no probe.
  int transport_watchdog_s = 30;
  /// DDS Security (docs/security.md): the server's identity, the CAs and the signed documents.
  /// All empty: security off, the participant exactly as without it.
  SecurityFiles security;
};

/// Largest server configuration file read (the shipped one is 2 KiB).
constexpr size_t kMaxServerConfigBytes = size_t{1} << 20;

/// Reads a server configuration file over `config`; throws parasim::InputError naming the file,
/// line, key and the allowed values.
void LoadServerConfig(const std::string& path, ServerConfig* config);

/// The same from the file's text; `origin` is its path, which names it in messages and whose
/// folder relative paths in it are relative to.
void LoadServerConfigFromString(const std::string& text, const std::string& origin,
                                ServerConfig* config);

/// Checks values (ranges, id syntax); throws parasim::InputError naming the key.
void ValidateServerConfig(const ServerConfig& config, const std::string& origin);

/// The folders of the final configuration (after the command line's overrides), so that a server
/// that could not read its missions or keep its recordings says so when it starts, not at a
/// client's first CREATE: missions_dir and every table_dirs entry must be folders; data_dir
/// (unless "") is made if it is not there and must take a file (one is written and removed:
/// permission bits say nothing for root, a read-only file system shows only on writing). Throws
/// parasim::InputError naming where the value came from (`file_origin`, or "command line" for
/// the keys in `from_command_line`), the key, the folder and the reason.
void PrepareFolders(const ServerConfig& config, const std::string& file_origin,
                    const std::set<std::string>& from_command_line = {});

session::ManagerOptions ToManagerOptions(const ServerConfig& config);

}  // namespace parasim::app
