#include "app/server_config.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "common/error.h"
#include "common/identifier.h"
#include "common/key_expr.h"
#include "common/text_file.h"

namespace parasim::app {

namespace {

int LineOf(const YAML::Node& n) { return n.Mark().is_null() ? 0 : n.Mark().line + 1; }

[[noreturn]] void Fail(const std::string& file, const YAML::Node& n, const std::string& key,
                       const std::string& what) {
  throw InputError(FormatInputError(file, LineOf(n), key, what));
}

template <typename T>
T Scalar(const std::string& file, const YAML::Node& n, const std::string& key, const char* type) {
  if (!n.IsScalar()) Fail(file, n, key, std::string("expected ") + type);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    Fail(file, n, key, std::string("expected ") + type + ", got '" + n.Scalar() + "'");
  }
}

// A key of a map: a name (YAML also allows a list or a map as a key, which no setting is).
std::string Key(const std::string& file, const YAML::Node& key, const std::string& parent) {
  if (key.IsScalar()) return key.Scalar();
  const char* got = key.IsMap() ? "a map" : key.IsSequence() ? "a list" : "an empty key";
  Fail(file, key, parent, std::string("keys must be names, got ") + got);
}

std::string Resolve(const std::string& file, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(file).parent_path() / path).lexically_normal().string();
}

}  // namespace

void LoadServerConfig(const std::string& path, ServerConfig* c) {
  // Only a regular file of bounded size is read (a folder, a FIFO or /dev/zero is refused).
  LoadServerConfigFromString(
      ReadRegularTextFile(path, kMaxServerConfigBytes, "server configuration"), path, c);
}

void LoadServerConfigFromString(const std::string& text, const std::string& origin,
                                ServerConfig* c) {
  const std::string& path = origin;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(FormatInputError(path, e.mark.line + 1, "", e.msg));
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) Fail(path, root, "", "expected a map of settings");
  const char* allowed =
      "server_id, domain_id, network, data_dir, missions_dir, table_dirs, qos_file, "
      "default_stream_rate_hz, "
      "scheduler_threads, bulk_threads, bulk_nice, bulk_spare_cpu, bulk_policy, cpu_partition, "
      "log_level, checkpoint_interval_s, limits, "
      "security, recording_failure, lockstep_watchdog_s, lockstep_watchdog_pause, "
      "transport_watchdog_s";
  for (const auto& kv : root) {
    const std::string key = Key(path, kv.first, "");
    const YAML::Node& v = kv.second;
    if (key == "server_id") {
      c->server_id = Scalar<std::string>(path, v, key, "a string");
    } else if (key == "domain_id") {
      c->domain_id = Scalar<int>(path, v, key, "an integer");
    } else if (key == "network") {
      const std::string n = Scalar<std::string>(path, v, key, "a string");
      if (n != "all" && n != "loopback") Fail(path, v, key, "'" + n + "'; allowed: all, loopback");
      c->loopback_only = n == "loopback";
    } else if (key == "data_dir") {
      c->data_dir = Resolve(path, v.IsNull() ? "" : Scalar<std::string>(path, v, key, "a string"));
    } else if (key == "missions_dir") {
      c->missions_dir = Resolve(path, Scalar<std::string>(path, v, key, "a string"));
    } else if (key == "table_dirs") {
      if (!v.IsSequence()) Fail(path, v, key, "expected a list of folders, e.g. [aero]");
      c->table_dirs.clear();
      for (const YAML::Node& item : v) {
        const std::string folder = Scalar<std::string>(path, item, key, "a folder path");
        if (folder.empty()) Fail(path, item, key, "an empty folder path; allowed: a folder");
        c->table_dirs.push_back(Resolve(path, folder));
      }
    } else if (key == "qos_file") {
      c->qos_file = Resolve(path, Scalar<std::string>(path, v, key, "a string"));
    } else if (key == "default_stream_rate_hz") {
      c->default_stream_rate_hz = Scalar<double>(path, v, key, "a number");
    } else if (key == "scheduler_threads") {
      c->scheduler_threads = Scalar<int>(path, v, key, "an integer");
    } else if (key == "bulk_threads") {
      c->bulk_threads = Scalar<int>(path, v, key, "an integer");
    } else if (key == "bulk_nice") {
      c->bulk_nice = Scalar<int>(path, v, key, "an integer");
    } else if (key == "bulk_spare_cpu") {
      c->bulk_spare_cpu = Scalar<bool>(path, v, key, "true or false");
    } else if (key == "bulk_policy") {
      c->bulk_policy = Scalar<std::string>(path, v, key, "a string");
    } else if (key == "cpu_partition") {
      c->cpu_partition = Scalar<std::string>(path, v, key, "a string");
      if (c->cpu_partition == "true") c->cpu_partition = "always";
      if (c->cpu_partition == "false") c->cpu_partition = "off";
      const auto& modes = session::kCpuPartitionModes;
      if (std::find(modes.begin(), modes.end(), c->cpu_partition) == modes.end()) {
        std::string listed;
        for (const std::string& mode : modes) listed += (listed.empty() ? "" : ", ") + mode;
        Fail(path, v, key, "'" + c->cpu_partition + "'; allowed: " + listed);
      }
    } else if (key == "log_level") {
      c->log_level = Scalar<std::string>(path, v, key, "a string");
    } else if (key == "checkpoint_interval_s") {
      c->checkpoint_interval_s = Scalar<double>(path, v, key, "a number");
    } else if (key == "recording_failure") {
      c->recording_failure = Scalar<std::string>(path, v, key, "a string");
    } else if (key == "lockstep_watchdog_s") {
      c->lockstep_watchdog_s = Scalar<double>(path, v, key, "a number");
    } else if (key == "lockstep_watchdog_pause") {
      c->lockstep_watchdog_pause = Scalar<bool>(path, v, key, "true or false");
    } else if (key == "transport_watchdog_s") {
      c->transport_watchdog_s = Scalar<int>(path, v, key, "an integer");
    } else if (key == "limits") {
      if (!v.IsMap()) Fail(path, v, key, "expected a map");
      for (const auto& l : v) {
        const std::string k = Key(path, l.first, key);
        const std::string field = "limits." + k;
        if (k == "max_sessions") {
          c->max_sessions = Scalar<size_t>(path, l.second, field, "an integer");
        } else if (k == "max_stream_rate_hz") {
          c->max_stream_rate_hz = Scalar<double>(path, l.second, field, "a number");
        } else if (k == "min_time_scale") {
          c->min_time_scale = Scalar<double>(path, l.second, field, "a number");
        } else if (k == "max_time_scale") {
          c->max_time_scale = Scalar<double>(path, l.second, field, "a number");
        } else if (k == "max_mission_yaml_bytes") {
          c->max_mission_yaml_bytes = Scalar<size_t>(path, l.second, field, "an integer");
        } else if (k == "max_queue_depth") {
          c->max_queue_depth = Scalar<size_t>(path, l.second, field, "an integer");
        } else if (k == "max_commands_per_s_per_client") {
          c->max_commands_per_s_per_client = Scalar<double>(path, l.second, field, "a number");
        } else if (k == "max_run_samples") {
          c->max_run_samples = Scalar<long>(path, l.second, field, "an integer");
        } else {
          Fail(path, l.first, field,
               "unknown key; allowed: max_sessions, max_stream_rate_hz, min_time_scale, "
               "max_time_scale, max_mission_yaml_bytes, max_queue_depth, "
               "max_commands_per_s_per_client, max_run_samples");
        }
      }
    } else if (key == "security") {
      if (!v.IsMap() && !v.IsNull()) {
        Fail(path, v, key, "expected a map of files ({} for security off)");
      }
      c->security = SecurityFiles();
      for (const auto& entry : v) {
        const std::string k = Key(path, entry.first, key);
        const std::string field = "security." + k;
        std::string SecurityFiles::*member = nullptr;
        for (const SecurityFileField& f : SecurityFileFields()) {
          if (k == f.key) member = f.path;
        }
        if (member == nullptr) {
          std::string keys;
          for (const SecurityFileField& f : SecurityFileFields()) {
            keys += keys.empty() ? f.key : std::string(", ") + f.key;
          }
          Fail(path, entry.first, field, "unknown key; allowed: " + keys);
        }
        const std::string file = Scalar<std::string>(path, entry.second, field, "a file path");
        if (file.empty()) Fail(path, entry.second, field, "an empty path; allowed: a file");
        c->security.*member = Resolve(path, file);
      }
    } else {
      Fail(path, kv.first, key, std::string("unknown key; allowed: ") + allowed);
    }
  }
  ValidateServerConfig(*c, path);
}

void ValidateServerConfig(const ServerConfig& c, const std::string& origin) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw InputError(FormatInputError(origin, 0, key, what));
  };
  if (Status s = ValidateChunk(c.server_id, "server id"); !s.ok()) {
    fail("server_id", s.message());
  }
  if (c.domain_id < 0 || c.domain_id > 232) fail("domain_id", "allowed: 0 to 232");
  if (!(c.default_stream_rate_hz > 0) || c.default_stream_rate_hz > c.max_stream_rate_hz) {
    fail("default_stream_rate_hz", "allowed: > 0 and <= limits.max_stream_rate_hz");
  }
  if (c.scheduler_threads < 1 || c.scheduler_threads > 64) {
    fail("scheduler_threads", "allowed: 1 to 64");
  }
  if (c.bulk_threads < 0 || c.bulk_threads > 64) fail("bulk_threads", "allowed: 0 to 64");
  if (c.bulk_nice < 0 || c.bulk_nice > 19) fail("bulk_nice", "allowed: 0 to 19");
  if (c.bulk_policy != "nice" && c.bulk_policy != "idle") {
    fail("bulk_policy", "'" + c.bulk_policy + "'; allowed: nice, idle");
  }
  if (c.log_level != "trace" && c.log_level != "debug" && c.log_level != "info" &&
      c.log_level != "warn" && c.log_level != "error" && c.log_level != "off") {
    fail("log_level", "'" + c.log_level + "'; allowed: trace, debug, info, warn, error, off");
  }
  if (c.max_sessions < 1) fail("limits.max_sessions", "allowed: >= 1");
  if (c.max_queue_depth < 1 || c.max_queue_depth > 100000) {
    fail("limits.max_queue_depth", "allowed: 1 to 100000");
  }
  if (!(c.max_commands_per_s_per_client >= 0) || !std::isfinite(c.max_commands_per_s_per_client)) {
    fail("limits.max_commands_per_s_per_client", "allowed: a number >= 0 (0: no limit)");
  }
  if (c.max_run_samples < 0) {
    fail("limits.max_run_samples", "allowed: an integer >= 0 (0: no limit)");
  }
  if (c.recording_failure != "continue" && c.recording_failure != "pause") {
    fail("recording_failure", "'" + c.recording_failure + "'; allowed: continue, pause");
  }
  if (!(c.lockstep_watchdog_s >= 0) || !(c.lockstep_watchdog_s <= 3600)) {
    fail("lockstep_watchdog_s", "allowed: wall seconds from 0 (off) to 3600");
  }
  if (c.transport_watchdog_s < 0 || c.transport_watchdog_s > 3600) {
    fail("transport_watchdog_s", "allowed: wall seconds from 0 (off) to 3600");
  }
  if (!(c.checkpoint_interval_s >= 0) || !std::isfinite(c.checkpoint_interval_s)) {
    fail("checkpoint_interval_s", "allowed: a number of simulated seconds >= 0 (0: none)");
  }
  if (!(c.min_time_scale > 0) || !(c.max_time_scale >= c.min_time_scale)) {
    fail("limits.min_time_scale", "allowed: 0 < min_time_scale <= max_time_scale");
  }
  if (Status s = CheckSecurityFiles(c.security, "security."); !s.ok()) {
    // The message starts with the key: "security.certificate: '...' does not exist".
    const std::string& m = s.message();
    const size_t colon = m.find(": ");
    fail(m.substr(0, colon), m.substr(colon + 2));
  }
}

void PrepareFolders(const ServerConfig& c, const std::string& file_origin,
                    const std::set<std::string>& from_command_line) {
  namespace fs = std::filesystem;
  auto fail = [&](const std::string& key, const std::string& folder, const std::string& what) {
    const std::string& origin = from_command_line.count(key) ? "command line" : file_origin;
    throw InputError(
        FormatInputError(origin, 0, key, "'" + PrintableExcerpt(folder, 200) + "' " + what));
  };
  std::error_code ec;
  // Folders that sessions read later: a missing one fails here, not at a client's CREATE.
  auto require_folder = [&](const std::string& key, const std::string& folder) {
    if (!fs::is_directory(folder, ec)) {
      fail(key, folder,
           fs::exists(folder, ec) ? "is not a folder" : "is not a folder (it does not exist)");
    }
  };
  if (!c.missions_dir.empty()) require_folder("missions_dir", c.missions_dir);
  for (const std::string& folder : c.table_dirs) require_folder("table_dirs", folder);
  if (c.data_dir.empty()) return;
  fs::create_directories(c.data_dir, ec);
  if (ec) fail("data_dir", c.data_dir, "cannot be created: " + ec.message());
  if (!fs::is_directory(c.data_dir, ec)) fail("data_dir", c.data_dir, "is not a folder");
  // Permission bits say nothing for root, and a read-only file system shows only on writing.
  const fs::path probe =
      fs::path(c.data_dir) / (".parasim-write-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) {
    fail("data_dir", c.data_dir, std::string("takes no file: ") + std::strerror(errno));
  }
  std::fclose(f);
  fs::remove(probe, ec);
}

session::ManagerOptions ToManagerOptions(const ServerConfig& c) {
  session::ManagerOptions o;
  o.missions_dir = c.missions_dir;
  o.table_dirs = c.table_dirs;
  o.data_dir = c.data_dir;
  o.max_sessions = c.max_sessions;
  o.max_mission_yaml_bytes = c.max_mission_yaml_bytes;
  o.default_stream_rate_hz = c.default_stream_rate_hz;
  o.limits.max_stream_rate_hz = c.max_stream_rate_hz;
  o.limits.min_time_scale = c.min_time_scale;
  o.limits.max_time_scale = c.max_time_scale;
  o.limits.max_run_samples = c.max_run_samples;
  o.limits.checkpoint_interval_s = c.checkpoint_interval_s;
  o.pause_on_recording_failure = c.recording_failure == "pause";
  o.limits.lockstep_watchdog_s = c.lockstep_watchdog_s;
  o.limits.lockstep_watchdog_pause = c.lockstep_watchdog_pause;
  o.worker_threads = c.scheduler_threads;
  o.bulk_threads = c.bulk_threads;
  o.bulk_nice = c.bulk_nice;
  o.bulk_spare_cpu = c.bulk_spare_cpu;
  o.partition_while_bulk = c.cpu_partition == "while_bulk";
  o.bulk_policy = c.bulk_policy == "idle" ? session::BulkPolicy::kIdle : session::BulkPolicy::kNice;
  o.max_queue_depth = c.max_queue_depth;
  o.max_commands_per_s_per_client = c.max_commands_per_s_per_client;
  return o;
}

}  // namespace parasim::app
