// The server's sessions: creation by mission name or inline YAML, the commands of the protocol
// (docs/protocol.md), and the scheduler threads that advance real-time and as-fast-as-possible
// sessions. Thread-safe: Execute may be called from any thread; each session has its own lock,
// so a slow or failing session never blocks or takes down the others.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <queue>
#include <string>
#include <thread>
#include <vector>

#include "common/status.h"
#include "session/recorder.h"
#include "session/session.h"

namespace parasim::session {

enum class CommandKind {
  kCreate,
  kStart,
  kPause,
  kResume,
  kStep,
  kRunUntil,
  kDeploy,
  kDisreef,
  kRelease,
  kCutBridle,
  kSet,
  kReset,
  kDelete,
  kList,
  kGet,
};

struct CommandRequest {
  CommandKind kind = CommandKind::kList;
  std::string session_id;
  // CREATE
  std::string mission_name;
  std::string mission_yaml;
  std::string model;  ///< empty: sm1
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 0;      ///< 0: 1
  double stream_rate_hz = 0;  ///< 0: the server's default
  // STEP
  int step_samples = 0;
  double step_duration_s = 0;
  // RUN_UNTIL
  UntilCondition until;
  // parachute commands
  std::string parachute;
  int bridle_count = 1;
  // SET
  std::string set_key, set_value;
};

/// A session's catalog entry (the info stream, LIST and GET replies).
struct SessionInfoView {
  std::string session_id;
  uint64_t seq = 0;
  double sim_time_s = 0;
  std::string mission_name;
  std::string model;
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 1;
  SessionStatus status = SessionStatus::kCreated;
  std::string fault_reason;
  double stream_rate_hz = 0;
  int64_t created_wall_time_ns = 0;
};

struct CommandResult {
  Status status;
  std::string session_id;
  std::optional<sim::Sample> state;
  uint64_t state_seq = 0;                    ///< seq of `state` on the session's state stream
  std::vector<std::string> parachute_names;  ///< of `state`
  std::vector<SessionInfoView> sessions;
};

/// What the manager's sessions produce, with the session's catalog entry: the transport.
class ManagerSink {
 public:
  virtual ~ManagerSink() = default;
  /// The hot path (every streamed sample): the session id only, no catalog entry.
  virtual void OnState(const std::string& session_id, const std::vector<std::string>& parachutes,
                       const sim::Sample& sample, uint64_t seq, int64_t wall_time_ns) = 0;
  virtual void OnEvent(const SessionInfoView& info, const SessionEvent& event,
                       int64_t wall_time_ns) = 0;
  virtual void OnInfo(const SessionInfoView& info, int64_t wall_time_ns) = 0;
  /// The session was deleted: dispose its instances.
  virtual void OnDeleted(const std::string& session_id, int64_t wall_time_ns) = 0;
};

struct ManagerOptions {
  std::string missions_dir;  ///< CREATE by mission name: <missions_dir>/<name>.yaml
  /// Besides missions_dir, the folders whose files an inline mission (mission_yaml) may name as
  /// tables; every other path is refused (mission::FileAccess).
  std::vector<std::string> table_dirs;
  std::string data_dir;  ///< recordings; empty: none
  size_t max_sessions = 256;
  size_t max_mission_yaml_bytes = 1 << 20;
  double default_stream_rate_hz = 50;
  SessionLimits limits;
  int worker_threads = 2;
  /// Wall clock, nanoseconds since the epoch (tests may replace it).
  std::function<int64_t()> clock;
};

class SessionManager {
 public:
  SessionManager(ManagerOptions options, ManagerSink* sink);
  ~SessionManager();

  /// Starts the scheduler threads (idempotent).
  void StartScheduler();
  /// Stops them and closes every recording (idempotent).
  void Stop();

  CommandResult Execute(const CommandRequest& request);

  size_t session_count() const;
  std::vector<SessionInfoView> List() const;
  const ManagerOptions& options() const { return options_; }
  /// Real-time lateness samples of every session (seconds), for the scaling benchmark.
  std::vector<double> CollectLateness();
  void ClearLateness();
  void set_record_lateness(bool on) { record_lateness_ = on; }

 private:
  struct Entry;
  class EntrySink;

  int64_t Now() const;
  CommandResult Create(const CommandRequest& request);
  std::shared_ptr<Entry> Find(const std::string& id) const;
  void Reschedule(const std::shared_ptr<Entry>& entry);
  void WorkerLoop();
  static SessionInfoView InfoOf(const Session& session);

  ManagerOptions options_;
  ManagerSink* sink_;
  mutable std::mutex map_mutex_;
  std::map<std::string, std::shared_ptr<Entry>> sessions_;
  uint64_t next_auto_id_ = 1;

  // Scheduler: a min-heap of (due wall time, entry, generation); stale entries are skipped.
  struct Due {
    int64_t wall_ns;
    uint64_t generation;
    std::weak_ptr<Entry> entry;
    bool operator>(const Due& other) const { return wall_ns > other.wall_ns; }
  };
  std::mutex schedule_mutex_;
  std::condition_variable schedule_cv_;
  std::priority_queue<Due, std::vector<Due>, std::greater<Due>> schedule_;
  std::vector<std::thread> workers_;
  bool stopping_ = false;
  std::atomic<bool> record_lateness_{false};
};

}  // namespace parasim::session
