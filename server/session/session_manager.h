// The server's sessions: creation by mission name or inline YAML, the commands of the protocol
// (docs/protocol.md), and the scheduler that runs them.
//
// Sessions are actors. Submit (any thread: the transport's) checks what it can without touching
// a session, then queues the command on its session and returns at once; the scheduler's worker
// threads run each session's commands in order, and its clock-driven advance, in slices of at most
// ManagerOptions::slice_wall_s, round robin across sessions. A STEP or RUN_UNTIL runs slice by
// slice and can be cancelled by PAUSE, RESET, DELETE or Stop; quick commands of the same session
// queued behind it wait, those of other sessions do not. Every command gets exactly one reply,
// through its completion, called on a worker thread (or on Submit's thread when it is refused at
// once), never with a lock held. Bulk work (ManagerOptions::bulk_threads) runs on threads of
// lower priority, so that the kernel preempts it for interactive work.
//
// Lock order (a lock is only ever taken after the ones above it):
//   1. Entry::mutex       a session, its recording and its ordered queue; held for one slice
//   2. Entry::inbox_mutex commands submitted but not yet seen by a worker, and the catalog entry
//   3. schedule_mutex_    the ready queue and the timer heap
//   map_mutex_ is a leaf: nothing else is taken while it is held.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <queue>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/status.h"
#include "session/campaign_session.h"
#include "session/cpu_partition.h"
#include "session/recorder.h"
#include "session/session.h"

namespace parasim::session {

using protocol::CommandKind;

struct CommandRequest {
  CommandKind kind = CommandKind::kList;
  std::string session_id;
  std::string client_id;  ///< who asked (rate limit per client); empty: not limited
  /// Who is answerable for the command: with DDS Security, the authenticated identity of the
  /// sender (transport/security.h); empty without. A session keeps the principal of its CREATE.
  std::string principal;
  /// The sender may command only the sessions its principal created (the hil role,
  /// docs/security.md): a command for another session is refused PERMISSION_DENIED. LIST and GET,
  /// which change nothing, are not refused.
  bool own_sessions_only = false;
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
  // RESTORE: the run whose latest checkpoint to restore (a run folder of data_dir); 0: the run
  // the OFFERED session session_id offers.
  uint32_t restore_run = 0;
  // FIRE
  std::string pyro_channel;
  // CREATE of a campaign session (session/campaign_session.h): the campaign file's text; then
  // `model` (empty: the file's) overrides the file's model and the clock settings are unused.
  std::string campaign_yaml;
};

/// A session's catalog entry (the info stream, LIST and GET replies).
struct SessionInfoView {
  std::string session_id;
  uint32_t run = 0;  ///< the session's current run (docs/protocol.md, "Runs and sequence numbers")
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
  /// The mission has sensors (docs/hil.md): the transport opens the session's sensor stream with
  /// its first catalog entry, so that a flight computer can wait for it before its first step.
  bool has_sensors = false;
};

struct CommandResult {
  Status status;
  std::string session_id;
  /// The latest sample of the session's state stream, exactly: run, seq, values and the wall
  /// time it was stamped with (a command that moved or changed the simulation publishes its
  /// result first; GET and refused commands publish nothing).
  std::optional<sim::Sample> state;
  uint32_t state_run = 0;
  uint64_t state_seq = 0;
  int64_t state_wall_time_ns = 0;
  std::vector<std::string> parachute_names;  ///< of `state`
  std::vector<SessionInfoView> sessions;
};

/// What the manager's sessions produce, with the session's catalog entry: the transport.
class ManagerSink {
 public:
  virtual ~ManagerSink() = default;
  /// The hot path (every streamed sample): the session id and run only, no catalog entry.
  virtual void OnState(const std::string& session_id, uint32_t run,
                       const std::vector<std::string>& parachutes, const sim::Sample& sample,
                       uint64_t seq, int64_t wall_time_ns) = 0;
  virtual void OnEvent(const SessionInfoView& info, const SessionEvent& event,
                       int64_t wall_time_ns) = 0;
  virtual void OnInfo(const SessionInfoView& info, int64_t wall_time_ns) = 0;
  /// The session was deleted: dispose its instances.
  virtual void OnDeleted(const std::string& session_id, int64_t wall_time_ns) = 0;
  /// A scheduler thread has served every session that was due and is about to wait, for
  /// `wait_ns` nanoseconds (its next session's due time) or, if negative, until work arrives:
  /// what the sink batched from the OnState calls so far may go out now (the state frames of
  /// transport/server_bridge.h). Called without any of the manager's locks.
  virtual void OnIdle(int64_t /*wait_ns*/) {}
  /// A sample of one of the session's sensors (docs/hil.md).
  virtual void OnSensor(const std::string& /*session_id*/, const SensorSample& /*sample*/,
                        int64_t /*wall_time_ns*/) {}
  /// A campaign session's progress (after a slice that finished runs, and status changes).
  virtual void OnCampaignProgress(const CampaignProgressView& /*progress*/,
                                  int64_t /*wall_time_ns*/) {}
};

/// The scheduling policy of the bulk threads (ManagerOptions::bulk_policy).
enum class BulkPolicy { kNice, kIdle };

struct ManagerOptions {
  std::string missions_dir;  ///< CREATE by mission name: <missions_dir>/<name>.yaml
  /// Besides missions_dir, the folders whose files an inline mission (mission_yaml) may name as
  /// tables; every other path is refused (mission::FileAccess).
  std::vector<std::string> table_dirs;
  std::string data_dir;  ///< recordings; empty: none
  /// A recording that cannot be written (a full disk, an I/O error) is reported as a
  /// recording_failed event either way; with this set the session is also PAUSED (a STEP or
  /// RUN_UNTIL in progress CANCELLED), so that no unrecorded run goes on unnoticed; RESUME runs
  /// it on, unrecorded. Unset (the default): it keeps running, unrecorded.
  bool pause_on_recording_failure = false;
  size_t max_sessions = 256;
  size_t max_mission_yaml_bytes = 1 << 20;
  /// Commands waiting on one session (a STEP in progress included); beyond: RESOURCE_EXHAUSTED.
  size_t max_queue_depth = 64;
  /// Commands per second one client_id may send (token bucket with a burst of twice as many);
  /// beyond: RESOURCE_EXHAUSTED. 0: unlimited.
  double max_commands_per_s_per_client = 20000;
  double default_stream_rate_hz = 50;
  SessionLimits limits;
  int worker_threads = 2;
  /// Threads that run bulk work only: the slices after the first of a STEP or RUN_UNTIL that
  /// outlasts one slice, and the advance of as-fast-as-possible sessions. They run at nice value
  /// `bulk_nice` (lower priority than the workers and the transport), so that interactive work
  /// (a lockstep STEP, a real-time session's tick, a command's reply, a client on the same host)
  /// takes the CPU from bulk work as soon as it wakes instead of waiting for the kernel's time
  /// slice. 0: the workers run bulk work too, at their own priority.
  int bulk_threads = 2;
  int bulk_nice = 10;
  /// Keep the bulk threads off the lowest-numbered CPU the process may use (Linux CPU affinity),
  /// so that the workers, the transport's threads and clients on the same host find that CPU
  /// free when they wake. The nice value alone does not do it: the kernel often places a waking
  /// interactive thread on the CPU a bulk thread runs on. Costs the bulk work that CPU (on two
  /// CPUs, two bulk jobs then share one); with a single CPU it does nothing (a warning says so).
  bool bulk_spare_cpu = false;
  /// How the bulk threads are scheduled (Linux). kNice: the normal policy at `bulk_nice`.
  /// kIdle: SCHED_IDLE, CPU time only when no other thread of the machine wants it; a waking
  /// normal thread preempts a bulk thread at once. With bulk_spare_cpu it brings a lockstep
  /// STEP's p99 beside a RUN_UNTIL within 2x of idle in most runs (README, "Performance"); alone
  /// it does not help (the waking thread still lands on the bulk thread's CPU). Bulk work gets
  /// less of the CPU (about a quarter fewer RUN_UNTILs beside the lockstep benchmark's STEPs).
  BulkPolicy bulk_policy = BulkPolicy::kNice;
  /// The CPUs the bulk threads run on when the server splits the CPUs between interactive and
  /// bulk work (PartitionThisThreadsCpus, ServerConfig::cpu_partition); it then replaces
  /// bulk_spare_cpu's choice. Empty: bulk_spare_cpu decides.
  std::vector<int> bulk_cpus;
  /// The CPUs split only while bulk work runs (WhileBulkCpuPartition; ServerConfig::
  /// cpu_partition "while_bulk", the server's default): while bulk work runs on no more
  /// sessions than there are CPUs but the lowest, and the other threads need little CPU, the
  /// bulk threads on every CPU but the lowest and every other thread of the process on the
  /// lowest. Replaces bulk_cpus; with bulk_spare_cpu the bulk threads keep off the lowest CPU
  /// when not split too. Needs bulk_threads > 0 and two CPUs (with one it does nothing).
  bool partition_while_bulk = false;
  /// Longest a worker spends on one session before it serves the next (wall seconds).
  double slice_wall_s = 0.005;
  /// Wall clock for time stamps, nanoseconds since the epoch (tests may replace it).
  std::function<int64_t()> clock;
  /// Monotonic clock for pacing and scheduling, nanoseconds (tests may replace it): a step of
  /// the wall clock (NTP) never stalls or bursts a real-time session.
  std::function<int64_t()> steady_clock;
};

/// The phase (0 <= phase < 1, of a stream period) of the k-th real-time START or RESUME: any n
/// consecutive ones are spread over the period with no gap wider than 3/n (Session::Start).
double SpreadPhase(uint64_t k);

/// Called once per command with its outcome.
using Completion = std::function<void(CommandResult)>;

/// What the manager measures about itself (the health stream).
struct ManagerHealth {
  size_t sessions = 0;
  size_t queued_commands = 0;  ///< over all sessions, long commands in progress included
  size_t deepest_queue = 0;
  uint64_t commands_done = 0;
  uint64_t commands_refused = 0;  ///< RESOURCE_EXHAUSTED from the queue and rate limits
  double lateness_p50_s = 0, lateness_p99_s = 0, lateness_max_s = 0;  ///< real-time samples
};

class SessionManager {
 public:
  /// Reads data_dir's run folders once, to start the run numbers above them, and to offer the
  /// runs an earlier lifetime left unended at their last checkpoint (OfferedRuns): each is a
  /// catalog entry with status OFFERED until RESTORE takes it or DELETE declines it.
  SessionManager(ManagerOptions options, ManagerSink* sink);
  ~SessionManager();

  /// Starts the scheduler threads (idempotent).
  void StartScheduler();
  /// Cancels long commands (CANCELLED), answers queued ones (UNAVAILABLE), stops the threads and
  /// closes every recording (idempotent). Later commands are answered UNAVAILABLE.
  void Stop();

  /// Queues `request`; `done` is called once with its result (see the file comment).
  void Submit(const CommandRequest& request, Completion done);
  /// Submit and wait. Without the scheduler running, the calling thread does the work.
  CommandResult Execute(const CommandRequest& request);

  size_t session_count() const;
  std::vector<SessionInfoView> List() const;
  ManagerHealth Health();
  /// How many times ManagerOptions::partition_while_bulk split the CPUs (0 without it).
  uint64_t CpuPartitionSplits() const { return partition_ ? partition_->splits() : 0; }
  const ManagerOptions& options() const { return options_; }
  /// The highest run number given to a session so far (or found in data_dir at the start).
  uint32_t last_run() const { return runs_.last_issued(); }
  /// Real-time lateness samples of every session (seconds), for the scaling benchmark.
  std::vector<double> CollectLateness();
  void ClearLateness();
  void set_record_lateness(bool on) { record_lateness_ = on; }

 private:
  struct Entry;
  struct Pending;
  class EntrySink;
  using Replies = std::vector<std::pair<Completion, CommandResult>>;

  int64_t WallNow() const;
  int64_t SteadyNow() const;
  /// Queues on the session that serves the request and returns it, or answers at once (null).
  std::shared_ptr<Entry> Enqueue(const CommandRequest& request, Completion done);
  bool TakeToken(const std::string& client_id);
  /// Queues `entry` for a worker; `bulk`: for a bulk thread (ManagerOptions::bulk_threads). A
  /// session queued for bulk work that gets a command moves to the workers' queue.
  void MarkReady(const std::shared_ptr<Entry>& entry, bool bulk);
  /// One slice of a session's work; true if it has more to do now.
  void Service(const std::shared_ptr<Entry>& entry);
  /// Returns true if the slice was bulk work (see ManagerOptions::bulk_threads).
  bool ServiceLocked(Entry& entry, Replies* replies);
  StatusOr<std::shared_ptr<const mission::Mission>> LoadMission(const CommandRequest& request);
  void BuildSession(Entry& entry, const CommandRequest& request, CommandResult* result);
  /// RESTORE: the entry's session from a run's checkpoint (Entry::offer, or restore_run).
  void BuildRestored(Entry& entry, const CommandRequest& request, CommandResult* result);
  /// CREATE with campaign_yaml: the entry's campaign session.
  void BuildCampaign(Entry& entry, const CommandRequest& request, CommandResult* result);
  /// A campaign session's commands and one slice of its runs (ServiceLocked's part for it).
  bool ServiceCampaign(Entry& entry, Replies* replies,
                       std::chrono::steady_clock::time_point slice_end);
  /// A campaign's status change: its event, catalog entry, info and progress.
  void PublishCampaignStatus(Entry& entry, SessionStatus before);
  void PublishCampaignProgress(Entry& entry);
  SessionInfoView CampaignInfoOf(const Entry& entry) const;
  /// The names the wire carries in bounded strings (idl/parasim.idl), of a mission.
  static Status CheckMissionBounds(const mission::Mission& mission);
  /// The session's run has ended (FINISHED, FAULTED, RESET, DELETE): in the journal of ended
  /// runs, once, if it was recorded, so that a restart does not offer it.
  void EndRun(Entry& entry, const char* why);
  /// Answers a command for an OFFERED session id (GET, DELETE; others refused), or nullopt if
  /// `id` is not offered. Under no lock.
  std::optional<CommandResult> AnswerOffered(const CommandRequest& request);
  bool IsOffered(const std::string& session_id);
  /// The hil rule (CommandRequest::own_sessions_only) for an offer: RESTORE and DELETE only by
  /// the principal that created the offered run (RecordedRun::owner, from its session.yaml);
  /// PERMISSION_DENIED otherwise. The second form looks the offer up (OK if none).
  static Status MayTakeOffer(const CommandRequest& request, const OfferedRun& offer);
  Status MayTakeOffer(const CommandRequest& request);
  // Runs `task` on a worker (before the sessions it has ready), or here if no worker runs.
  void RunOnScheduler(std::function<void()> task);
  SessionInfoView InfoOf(const OfferedRun& offer) const;
  CommandResult RunQuick(Entry& entry, const CommandRequest& request);
  /// The phase (0..1 of a stream period) of the next real-time START or RESUME.
  double NextPhase();
  void StartLong(Entry& entry, Pending pending, Replies* replies);
  /// Answers the STEP or RUN_UNTIL in progress; `publish`: its state on the stream first.
  void FinishLong(Entry& entry, const Status& status, Replies* replies, bool publish = true);
  void CancelLong(Entry& entry, const std::string& why, Replies* replies);
  void DeleteLocked(Entry& entry);
  void RefreshInfo(Entry& entry);
  void RefreshInfo(Entry& entry, const Session& session);
  void ScheduleTick(const std::shared_ptr<Entry>& entry, bool bulk);
  /// Takes the first session of `lane` (ready_ or bulk_ready_; not empty) and runs one slice of
  /// it with schedule_mutex_ released: `lock` holds it on entry and again on return.
  void ServeFront(std::deque<std::shared_ptr<Entry>>& lane, std::unique_lock<std::mutex>& lock);
  // Tells the sink that this scheduler thread is about to wait `wait_ns` (negative: until
  // notified; ManagerSink::OnIdle), with schedule_mutex_ released around the call.
  void IdleUnlocked(std::unique_lock<std::mutex>& lock, int64_t wait_ns);
  void WorkerLoop();
  /// A bulk thread's name, CPUs and scheduling (ManagerOptions' bulk_* settings), as it starts.
  void SetUpBulkThread();
  void BulkWorkerLoop();
  std::shared_ptr<Entry> Find(const std::string& id) const;
  std::vector<std::shared_ptr<Entry>> Entries() const;
  SessionInfoView InfoOf(const Entry& entry) const;
  SessionInfoView InfoOf(const Entry& entry, const Session& session) const;
  /// The stream's latest sample into `result`; `publish`: the current state first (see
  /// CommandResult::state).
  void FillState(Entry& entry, CommandResult* result, bool publish);

  ManagerOptions options_;
  ManagerSink* sink_;
  mutable std::mutex map_mutex_;
  std::map<std::string, std::shared_ptr<Entry>> sessions_;
  /// Runs of an earlier lifetime offered back, by session id (under map_mutex_): an id is either
  /// a session's or an offer's.
  std::map<std::string, OfferedRun> offers_;
  uint64_t next_auto_id_ = 1;
  /// The run numbers of all sessions, started above those recorded in data_dir.
  RunNumbers runs_;

  struct TokenBucket {
    double tokens = 0;
    int64_t refilled_ns = 0;
  };
  std::mutex rate_mutex_;
  std::map<std::string, TokenBucket> buckets_;

  // Scheduler: sessions with work now (FIFO: round robin), and a min-heap of (due steady time,
  // entry, generation) for clock-driven advance; stale heap entries are skipped.
  struct Due {
    int64_t steady_ns;
    uint64_t generation;
    std::weak_ptr<Entry> entry;
    bool operator>(const Due& other) const { return steady_ns > other.steady_ns; }
  };
  std::mutex schedule_mutex_;
  std::condition_variable schedule_cv_;
  std::deque<std::shared_ptr<Entry>> ready_;
  // Work for a scheduler thread that is not a session's (RunOnScheduler), under schedule_mutex_.
  std::deque<std::function<void()>> deferred_;
  std::deque<std::shared_ptr<Entry>> bulk_ready_;  // served by the bulk threads only
  std::condition_variable bulk_cv_;
  std::vector<std::thread> bulk_workers_;
  bool bulk_lane_ = false;                   // bulk threads run (under schedule_mutex_)
  std::vector<const Entry*> bulk_in_slice_;  // the sessions the bulk threads serve now (under
                                             // schedule_mutex_)
  std::unique_ptr<WhileBulkCpuPartition> partition_;  // ManagerOptions::partition_while_bulk
  std::priority_queue<Due, std::vector<Due>, std::greater<Due>> schedule_;
  std::vector<std::thread> workers_;
  bool stopping_ = false;
  std::atomic<bool> stopped_{false};
  std::atomic<bool> record_lateness_{true};
  /// The bulk threads' set-up warnings (one CPU only, a policy refused) already logged: every
  /// bulk thread meets the same, the first to meet one logs it.
  std::mutex bulk_warnings_mutex_;
  std::set<std::string> bulk_warnings_;
  std::atomic<uint64_t> commands_done_{0}, commands_refused_{0};
  std::atomic<uint64_t> phases_given_{0};
};

}  // namespace parasim::session
