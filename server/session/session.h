// One simulation session of the server: a mission run with a clock mode, a status and streams.
//
// A Session is a state machine fed by commands (Start, Pause, Step, Deploy, ...) and, for
// real-time and as-fast-as-possible sessions, by Tick(wall time) calls from the scheduler. It has
// no threads, no locks and no DDS: what it produces goes to a SessionSink (the transport, a
// recorder, a test). Wall time is always passed in, so that tests drive the clock.
//
//   CREATED --Start--> RUNNING <--Pause/Resume--> PAUSED
//      |                  |  (end of the run)         |
//      |                  v                           |
//      +---------------> FINISHED      any --solver failure--> FAULTED
//   Reset: any status -> CREATED (initial state again)
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/protocol.h"
#include "common/status.h"
#include "mission/mission.h"
#include "sensors/sensors.h"
#include "sim/simulation.h"

namespace parasim::session {

using protocol::ClockMode;
using protocol::SessionStatus;

const char* ClockModeName(ClockMode mode);
const char* SessionStatusName(SessionStatus status);

/// Kinds of session events: the protocol's (common/protocol.h).
using protocol::EventKind;

/// The protocol kind of a simulation record, one to one.
EventKind SessionEventKind(sim::EventKind kind);

struct SessionEvent {
  uint32_t run = 0;  ///< the session's run (Session::run_number) that produced it
  uint64_t seq = 0;
  std::string name;
  EventKind kind = EventKind::kTimelineEvent;
  std::string parachute_name;  ///< the parachute concerned, empty if none
  std::string message;
  double sim_time_s = 0;
  double altitude_m = 0;
  double airspeed_m_s = 0;
  double load_factor_g = 0;
  double riser_force_N = 0;
};

/// One sample of one of the mission's sensors (mission::Sensor; docs/hil.md): the reading of its
/// kind, at the sim time of the output sample it was taken at.
struct SensorSample {
  uint32_t run = 0;
  uint64_t seq = 0;  ///< per sensor, from 1 at the session's creation, across resets
  const mission::Sensor* sensor = nullptr;  ///< the mission's, never null
  double sim_time_s = 0;
  sensors::ImuReading imu;              ///< kImu
  sensors::BarometerReading barometer;  ///< kBarometer
  sensors::GnssReading gnss;            ///< kGnss
};

struct SessionSettings {
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 1.0;       ///< simulated seconds per wall second (real time)
  double stream_rate_hz = 50.0;  ///< state stream rate
  std::string model = "sm1";
};

struct SessionLimits {
  double min_time_scale = 0.1, max_time_scale = 100.0;
  double max_stream_rate_hz = 1000.0;
  /// As fast as possible: at most this much simulated work per Tick, so that one session never
  /// holds a scheduler thread for long.
  double afap_slice_wall_s = 0.005;
  /// Output samples of one run (from CREATE or RESET) at most; 0: no limit but the mission's own
  /// (integrator.max_time_s). A run that reaches it ends there, FINISHED with a "run_limit" event,
  /// as it would at the mission's max_time_s: it bounds what one session can cost the server.
  long max_run_samples = 0;
  /// Simulated seconds between two checkpoints of the session's simulation (at the first sample
  /// at or after each multiple of it, counted from the run's start; SessionSink::OnCheckpoint
  /// receives them); 0: none. Simulated, not wall, time: each checkpoint restarts the
  /// integrator (sim/checkpoint.h), and a lockstep session must compute the same whatever the
  /// wall clock did.
  double checkpoint_interval_s = 0;
  /// Lockstep sessions (docs/hil.md, "Watchdog"): wall seconds after the end of a STEP or
  /// RUN_UNTIL within which the next must arrive; beyond, a LOCKSTEP_WATCHDOG event (once per
  /// gap) and, with lockstep_watchdog_pause, the session PAUSED until a RESUME (a STEP is
  /// refused meanwhile). 0: no watchdog. SET watchdog_s / watchdog_pause change a session's.
  double lockstep_watchdog_s = 0;
  bool lockstep_watchdog_pause = false;
};

/// Issues run numbers (docs/protocol.md, "Runs and sequence numbers"): every Next() is larger than
/// every number this issuer gave before, whichever session asked. A server's sessions share one,
/// started above the highest run recorded in its data directory, so that no run number of a session
/// id repeats: not after DELETE and CREATE of the same id, not after RESET, not after a restart.
class RunNumbers {
 public:
  explicit RunNumbers(uint32_t last_issued = 0) : last_(last_issued) {}
  uint32_t Next() { return ++last_; }
  uint32_t last_issued() const { return last_; }

 private:
  std::atomic<uint32_t> last_;
};

class Session;

/// Receives what a session produces. Called from whichever thread drives the session.
class SessionSink {
 public:
  virtual ~SessionSink() = default;
  virtual void OnState(const Session& session, const sim::Sample& sample, uint64_t seq,
                       int64_t wall_time_ns) = 0;
  virtual void OnEvent(const Session& session, const SessionEvent& event, int64_t wall_time_ns) = 0;
  /// Status or settings changed (the info stream).
  virtual void OnInfo(const Session& session, int64_t wall_time_ns) = 0;
  /// Every sample at full rate (recording).
  virtual void OnSample(const Session& /*session*/, const sim::Sample& /*sample*/) {}
  /// A checkpoint of the simulation (SessionLimits::checkpoint_interval_s), just after the
  /// sample at its time (OnSample) and its events: the blob of sim::Simulation::Checkpoint.
  virtual void OnCheckpoint(const Session& /*session*/, const std::string& /*blob*/,
                            int64_t /*wall_time_ns*/) {}
  /// A sample of one of the mission's sensors, at its own rate (docs/hil.md).
  virtual void OnSensor(const Session& /*session*/, const SensorSample& /*sample*/,
                        int64_t /*wall_time_ns*/) {}
};

/// When to stop a RunUntil.
struct UntilCondition {
  using Kind = protocol::UntilKind;
  Kind kind = Kind::kSimTime;
  double value = 0;   ///< sim time (s) or altitude (m)
  std::string event;  ///< event name
};

/// A STEP or RUN_UNTIL in progress: the scheduler advances it in bounded slices
/// (Session::Continue), so that one long command never holds a worker, or delays another session,
/// for more than a slice.
struct LongCommand {
  enum class Kind { kStepSamples, kStepDuration, kRunUntil } kind = Kind::kStepSamples;
  int samples_left = 0;   ///< kStepSamples
  double end_time_s = 0;  ///< kStepDuration
  UntilCondition until;   ///< kRunUntil
  size_t events_before = 0;
  /// Slices of a RUN_UNTIL run so far (Session::Continue): from the second on its state stream
  /// is thinned to the server's maximum stream rate in wall time (docs/protocol.md, "Streams").
  int slices_done = 0;
};

class Session {
 public:
  /// Builds the session and its simulation (initial state, trim); a mission that cannot start
  /// is an error here, not a FAULTED session. Its runs (this first one, and one per Reset) take
  /// their numbers from `runs`, or count 1, 2, ... without one.
  static StatusOr<std::unique_ptr<Session>> Create(std::string id,
                                                   std::shared_ptr<const mission::Mission> mission,
                                                   const SessionSettings& settings,
                                                   const SessionLimits& limits, SessionSink* sink,
                                                   int64_t wall_now_ns, RunNumbers* runs = nullptr);
  /// A session that continues a checkpoint (sim::Simulation::Restore's blob) of `mission` as a
  /// new run, status PAUSED at the checkpoint's sample: RESUME or STEP go on from there exactly
  /// as the checkpointed run went on. The model comes from the blob (settings.model is
  /// replaced); `restored_from_run` names the run it continues (restored_from_run()). Restore's
  /// refusals (another mission, a corrupted blob) as INVALID_ARGUMENT with its message.
  static StatusOr<std::unique_ptr<Session>> Restore(
      std::string id, std::shared_ptr<const mission::Mission> mission,
      const SessionSettings& settings, const SessionLimits& limits, SessionSink* sink,
      int64_t wall_now_ns, RunNumbers* runs, const std::string& blob, uint32_t restored_from_run);

  // Commands. Each returns OK or why not (FAILED_PRECONDITION for the wrong status,
  // INVALID_ARGUMENT for bad values, NOT_FOUND for an unknown parachute, INTERNAL when the
  // solver failed: the session is then FAULTED).
  /// START and RESUME. A real-time session's clock starts `phase` (0 <= phase < 1) of one
  /// stream period after `wall_now_ns`: the manager gives sessions different phases, so that
  /// sessions started together publish at different instants of the period instead of all at
  /// once (docs/protocol.md, "How the server runs commands"). Other clock modes ignore it.
  Status Start(int64_t wall_now_ns, double phase = 0);
  Status Pause(int64_t wall_now_ns);
  Status Resume(int64_t wall_now_ns, double phase = 0);
  /// n output samples, or (n == 0) duration_s of simulated time, to the end in one call.
  Status Step(int samples, double duration_s, int64_t wall_now_ns);
  Status RunUntil(const UntilCondition& until, int64_t wall_now_ns);

  /// The same in slices: Begin* checks the command and returns the work to do; Continue does it
  /// until it is done (true) or the steady clock passes `deadline` (false: call again). A failure
  /// of the simulation faults the session and is returned (kSessionFaulted).
  StatusOr<LongCommand> BeginStep(int samples, double duration_s, int64_t wall_now_ns);
  StatusOr<LongCommand> BeginRunUntil(const UntilCondition& until, int64_t wall_now_ns);
  StatusOr<bool> Continue(LongCommand& command, std::chrono::steady_clock::time_point deadline,
                          int64_t wall_now_ns);
  Status Deploy(const std::string& parachute, int64_t wall_now_ns);
  Status Disreef(const std::string& parachute, int64_t wall_now_ns);
  Status Release(const std::string& parachute, int64_t wall_now_ns);
  Status CutBridles(const std::string& parachute, int count, int64_t wall_now_ns);
  /// Fires the mission's pyro channel `channel` (mission::PyroChannel) now: its actions apply
  /// after the channel's delay, at that simulated time exactly (sim::Simulation::
  /// ScheduleCommand). Between steps of a lockstep session "now" is the step boundary, the
  /// current sample's time, whatever the wall clock did: the same commands give the same run.
  /// A channel fires once per run, as a squib does: a FIRE of a channel already fired changes
  /// nothing, publishes nothing and is OK, with a message that says when it fired (so that a
  /// controller may repeat a FIRE whose reply it did not get; docs/hil.md).
  /// NOT_FOUND for an unknown channel; FAILED_PRECONDITION unless CREATED, RUNNING or PAUSED.
  Status Fire(const std::string& channel, int64_t wall_now_ns);
  /// time_scale, stream_rate_hz, wind ("north_m_s,east_m_s").
  Status Set(const std::string& key, const std::string& value, int64_t wall_now_ns);
  /// Back to the initial state: a new run (run_number() changes), status CREATED. The stream
  /// sequences go on: seq never repeats within one Session.
  Status Reset(int64_t wall_now_ns);
  /// CHECKPOINT: the simulation's checkpoint now (sim::Simulation::Checkpoint restarts its
  /// integrator here, so the run goes on as every copy restored from `blob` does); the caller
  /// stores it. FAILED_PRECONDITION in FINISHED or FAULTED; a failure of the
  /// integrator's restart faults the session (SESSION_FAULTED).
  Status CheckpointNow(std::string* blob, int64_t wall_now_ns);

  /// Publishes the current state on the state stream unless it is the stream's latest already
  /// (a running session streams at its rate, and its state may be a sample or so past that): so
  /// that a reply can carry the very sample the stream has.
  void PublishCurrent(int64_t wall_now_ns);

  /// Publishes an event that does not come from the simulation (e.g. "recording_failed": the
  /// server could not record the session), numbered in the session's event sequence. A sink may
  /// call it from a callback once that callback has passed on what it was given.
  void Report(const std::string& name, EventKind kind, const std::string& message,
              int64_t wall_now_ns);

  /// Advances a running real-time or as-fast-as-possible session to the wall clock; returns the
  /// wall time at which it wants the next Tick, or nothing if it does not advance by itself.
  std::optional<int64_t> Tick(int64_t wall_now_ns);
  /// When the next Tick is due (nothing: not clock-driven now).
  std::optional<int64_t> NextDue() const;

  const std::string& id() const { return id_; }
  const mission::Mission& mission() const { return *mission_; }
  const SessionSettings& settings() const { return settings_; }
  SessionStatus status() const { return status_; }
  const std::string& fault_reason() const { return fault_reason_; }
  const sim::Sample& current() const { return simulation_->current(); }
  int64_t created_wall_time_ns() const { return created_wall_time_ns_; }
  uint64_t state_seq() const { return state_seq_; }
  uint64_t info_seq() const { return info_seq_; }
  const std::vector<std::string>& parachute_names() const { return parachute_names_; }
  sim::ModelKind model_kind() const { return *sim::ParseModelName(settings_.model); }
  /// The current run (docs/protocol.md, "Runs and sequence numbers"): from Create's RunNumbers, a
  /// new one at every Reset. A run is what a recording folder holds (<id>/<UTC>-run-<n>).
  uint32_t run_number() const { return run_number_; }
  /// The run this run continues from its checkpoint (Restore), or 0 (CREATE, RESET).
  uint32_t restored_from_run() const { return restored_from_run_; }
  /// Lateness of real-time samples: wall time of publication minus the wall time the sample was
  /// due, in seconds (for the scaling benchmark).
  /// The most recent kLatenessWindow of them.
  const std::deque<double>& lateness_s() const { return lateness_s_; }
  static constexpr size_t kLatenessWindow = 4096;
  /// Faults the session from outside (an exception its owner caught): FAULTED with `why`.
  void ForceFault(const std::string& why, int64_t now_ns);
  void set_record_lateness(bool on) { record_lateness_ = on; }
  void clear_lateness() { lateness_s_.clear(); }

 private:
  Session(std::string id, std::shared_ptr<const mission::Mission> mission,
          const SessionSettings& settings, const SessionLimits& limits, SessionSink* sink,
          int64_t wall_now_ns, RunNumbers* runs);
  /// The run's simulation: the mission's initial state, or (blob) a checkpoint's.
  Status Build(int64_t wall_now_ns, const std::string* blob = nullptr);
  /// The simulation's output interval for a stream rate: the mission's, or shorter for the
  /// stream and for the fastest sensor (each sensor samples at output samples).
  double OutputIntervalFor(double stream_rate_hz) const;
  /// The sensors' states at the start of a run.
  void StartSensors();
  /// Samples every sensor due at the current sample (its next due time reached).
  void SampleSensors(int64_t wall_now_ns);
  /// A long command in one call (Step, RunUntil).
  Status RunToEnd(StatusOr<LongCommand> command, int64_t wall_now_ns);
  void SetStatus(SessionStatus status, int64_t wall_now_ns);
  /// Pulls one sample; publishes it if it is due on the stream; publishes new events.
  StatusOr<bool> AdvanceOne(int64_t wall_now_ns);
  void PublishState(int64_t wall_now_ns);
  /// False while bulk work published a state less than 1 / max_stream_rate_hz of wall time ago.
  bool StreamAllowsAnother() const;
  void PublishNewEvents(int64_t wall_now_ns);
  /// A checkpoint if one is due at the current sample (SessionLimits::checkpoint_interval_s).
  Status CheckpointIfDue(int64_t wall_now_ns);
  void Emit(const std::string& name, EventKind kind, const std::string& message,
            int64_t wall_now_ns);
  Status Fault(const Status& why, int64_t wall_now_ns);
  Status RequireMovable(const char* what) const;
  Status AfterCommand(const Status& s, int64_t wall_now_ns);
  void AnchorClock(int64_t wall_now_ns);
  /// AnchorClock(wall_now_ns + phase of a stream period) for a real-time session.
  void AnchorClockWithPhase(int64_t wall_now_ns, double phase);

  std::string id_;
  std::shared_ptr<const mission::Mission> mission_;
  SessionSettings settings_;
  SessionLimits limits_;
  SessionSink* sink_;
  std::unique_ptr<sim::Simulation> simulation_;
  std::vector<std::string> parachute_names_;
  SessionStatus status_ = SessionStatus::kCreated;
  std::string fault_reason_;
  int64_t created_wall_time_ns_ = 0;
  RunNumbers* runs_;  ///< not owned; null: runs count from 1
  uint32_t run_number_ = 0;
  uint32_t restored_from_run_ = 0;

  uint64_t state_seq_ = 0, event_seq_ = 0, info_seq_ = 0;
  size_t events_published_ = 0;
  long run_samples_ = 0;  ///< output samples of the current run, for limits_.max_run_samples
  double next_checkpoint_s_ = 0;  ///< when the next is due (limits_.checkpoint_interval_s)
  double next_stream_time_s_ = 0;
  double last_published_time_s_ = -1;
  // Bulk work in progress (a long command past its first slice, an as-fast-as-possible tick):
  // a sample due on the state stream is published only if limits_.max_stream_rate_hz allows it
  // in wall time since the last one (steady clock, seconds); the slice publishes its last state
  // at its end.
  bool thin_stream_ = false;
  double last_state_steady_s_ = -1e300;

  // Sensors, one per mission::Sensor (in the mission's order).
  // What of it a checkpoint holds is sim::SensorChannelState's; its seq is the session's.
  struct SensorChannel : sim::SensorChannelState {
    uint64_t seq = 0;  ///< kept across resets
  };
  std::vector<SensorChannel> sensor_channels_;
  std::deque<sensors::GnssTruth> gnss_history_;  ///< recent truths, for the receivers' latency
  double gnss_history_s_ = 0;                    ///< how long back it reaches (largest latency)
  /// Per mission pyro channel (mission::PyroChannel, in its order): the sim time FIRE fired it
  /// in this run; a channel fires once (Fire).
  std::vector<std::optional<double>> pyro_fired_s_;
  /// What a checkpoint of this session holds beyond its simulation (sim::HilState).
  sim::HilState SaveHil() const;
  /// Sets the sensors and pyro channels from a checkpoint's; INVALID_ARGUMENT if it is not for
  /// this mission's sensors and channels.
  Status LoadHil(const sim::HilState& hil);

  // Real-time clock anchor: sim time anchor_sim_s_ at wall time anchor_wall_ns_.
  int64_t anchor_wall_ns_ = 0;
  double anchor_sim_s_ = 0;
  bool record_lateness_ = true;
  std::deque<double> lateness_s_;

  // Lockstep watchdog (SessionLimits::lockstep_watchdog_s): armed at the end of each STEP or
  // RUN_UNTIL, due then plus the timeout; tripped once per gap.
  void ArmWatchdog(int64_t now_ns);
  std::optional<int64_t> watchdog_due_ns_;
  int64_t last_step_end_ns_ = 0;
  bool watchdog_paused_ = false;
};

}  // namespace parasim::session
