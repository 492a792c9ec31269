#include "session/session.h"

#include "sim/checkpoint.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

namespace parasim::session {

namespace {

constexpr double kSameTime_s = 1e-9;

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Nanoseconds from a double, saturated at the ends of int64_t (NaN: the far end). A stream period
// of a tiny rate at a small time scale (the protocol bounds neither from below) is beyond them:
// such a sample is due never, not at once (converting inf or 1e66 is undefined, and on x86 gave
// INT64_MIN: a session due since the epoch, ticked without pause; found by the command fuzzer).
int64_t SaturatedNs(double ns) {
  constexpr double kLimit = 9.2e18;  // below 2^63 = 9.223e18, so that the cast is defined
  if (!(ns < kLimit)) return std::numeric_limits<int64_t>::max();
  if (ns < -kLimit) return std::numeric_limits<int64_t>::min();
  return static_cast<int64_t>(ns);
}

// a + b without overflow.
int64_t SaturatedSum(int64_t a, int64_t b) {
  if (b > 0 && a > std::numeric_limits<int64_t>::max() - b) {
    return std::numeric_limits<int64_t>::max();
  }
  if (b < 0 && a < std::numeric_limits<int64_t>::min() - b) {
    return std::numeric_limits<int64_t>::min();
  }
  return a + b;
}

std::string FormatSeconds(double s) {
  std::ostringstream os;
  os << s;
  return os.str();
}

bool ParseDouble(const std::string& text, double* value) {
  std::istringstream in(text);
  in >> *value;
  return !in.fail() && in.eof() && std::isfinite(*value);
}

}  // namespace

const char* ClockModeName(ClockMode mode) {
  switch (mode) {
    case ClockMode::kRealTime:
      return "realtime";
    case ClockMode::kAsFastAsPossible:
      return "afap";
    case ClockMode::kLockstep:
      return "lockstep";
  }
  return "?";
}

const char* SessionStatusName(SessionStatus status) {
  switch (status) {
    case SessionStatus::kCreated:
      return "CREATED";
    case SessionStatus::kRunning:
      return "RUNNING";
    case SessionStatus::kPaused:
      return "PAUSED";
    case SessionStatus::kFinished:
      return "FINISHED";
    case SessionStatus::kFaulted:
      return "FAULTED";
    case SessionStatus::kOffered:
      return "OFFERED";
  }
  return "?";
}

EventKind SessionEventKind(sim::EventKind kind) {
  switch (kind) {
    case sim::EventKind::kTimeline:
      return EventKind::kTimelineEvent;
    case sim::EventKind::kCommand:
      return EventKind::kCommandApplied;
    case sim::EventKind::kTouchdown:
      return EventKind::kTouchdown;
    case sim::EventKind::kAnomaly:
      return EventKind::kAnomaly;
    case sim::EventKind::kDeployed:
      return EventKind::kParachuteDeployed;
    case sim::EventKind::kLineStretch:
      return EventKind::kParachuteLineStretch;
    case sim::EventKind::kInflated:
      return EventKind::kParachuteInflated;
    case sim::EventKind::kDisreefed:
      return EventKind::kParachuteDisreefed;
    case sim::EventKind::kReleased:
      return EventKind::kParachuteReleased;
    case sim::EventKind::kBridleCut:
      return EventKind::kBridleCut;
    case sim::EventKind::kPeakLoad:
      return EventKind::kPeakLoad;
  }
  return EventKind::kTimelineEvent;
}

Session::Session(std::string id, std::shared_ptr<const mission::Mission> mission,
                 const SessionSettings& settings, const SessionLimits& limits, SessionSink* sink,
                 int64_t wall_now_ns, RunNumbers* runs)
    : id_(std::move(id)),
      mission_(std::move(mission)),
      settings_(settings),
      limits_(limits),
      sink_(sink),
      created_wall_time_ns_(wall_now_ns),
      runs_(runs) {}

StatusOr<std::unique_ptr<Session>> Session::Create(std::string id,
                                                   std::shared_ptr<const mission::Mission> mission,
                                                   const SessionSettings& settings,
                                                   const SessionLimits& limits, SessionSink* sink,
                                                   int64_t wall_now_ns, RunNumbers* runs) {
  if (StatusOr<sim::ModelKind> model = sim::ParseModelName(settings.model); !model.ok()) {
    return model.status();
  }
  if (!(settings.time_scale >= limits.min_time_scale &&
        settings.time_scale <= limits.max_time_scale)) {
    std::ostringstream os;
    os << "time_scale " << settings.time_scale
       << " is out of range; allowed: " << limits.min_time_scale << " to " << limits.max_time_scale;
    return InvalidArgumentError(os.str());
  }
  if (!(settings.stream_rate_hz > 0 && settings.stream_rate_hz <= limits.max_stream_rate_hz)) {
    std::ostringstream os;
    os << "stream_rate_hz " << settings.stream_rate_hz
       << " is out of range; allowed: > 0 and <= " << limits.max_stream_rate_hz;
    return InvalidArgumentError(os.str());
  }
  std::unique_ptr<Session> session(
      new Session(std::move(id), std::move(mission), settings, limits, sink, wall_now_ns, runs));
  if (Status s = session->Build(wall_now_ns); !s.ok()) return s;
  return session;
}

StatusOr<std::unique_ptr<Session>> Session::Restore(
    std::string id, std::shared_ptr<const mission::Mission> mission,
    const SessionSettings& settings, const SessionLimits& limits, SessionSink* sink,
    int64_t wall_now_ns, RunNumbers* runs, const std::string& blob, uint32_t restored_from_run) {
  // The settings' checks are Create's; the model is the checkpoint's, whatever settings say.
  StatusOr<sim::SimulationState> state = sim::DecodeCheckpoint(blob);
  if (!state.ok()) return state.status();
  SessionSettings restored = settings;
  restored.model = sim::ModelName(state->model);
  if (!(restored.time_scale >= limits.min_time_scale &&
        restored.time_scale <= limits.max_time_scale) ||
      !(restored.stream_rate_hz > 0 && restored.stream_rate_hz <= limits.max_stream_rate_hz)) {
    std::ostringstream os;
    os << "the run's time_scale " << restored.time_scale << " or stream_rate_hz "
       << restored.stream_rate_hz << " is beyond this server's limits";
    return InvalidArgumentError(os.str());
  }
  std::unique_ptr<Session> session(
      new Session(std::move(id), std::move(mission), restored, limits, sink, wall_now_ns, runs));
  session->restored_from_run_ = restored_from_run;
  if (Status s = session->Build(wall_now_ns, &blob); !s.ok()) return s;
  return session;
}

Status Session::Build(int64_t wall_now_ns, const std::string* blob) {
  sim::SimulationOptions options;
  options.model = *sim::ParseModelName(settings_.model);
  options.output_interval_s = OutputIntervalFor(settings_.stream_rate_hz);
  if (blob) {
    // What the run is (its output interval too) is the checkpoint's.
    StatusOr<std::unique_ptr<sim::Simulation>> restored =
        sim::Simulation::Restore(mission_, *blob, options);
    if (!restored.ok()) {
      return Status(restored.status().code() == StatusCode::kInternal ? StatusCode::kInvalidArgument
                                                                      : restored.status().code(),
                    "cannot restore the checkpoint: " + restored.status().message());
    }
    simulation_ = std::move(restored).value();
  } else {
    restored_from_run_ = 0;
    simulation_ = std::make_unique<sim::Simulation>(mission_, options);
    if (Status s = simulation_->Initialize(); !s.ok()) {
      return Status(s.code() == StatusCode::kInternal ? StatusCode::kInvalidArgument : s.code(),
                    "mission '" + mission_->name + "' cannot start: " + s.message());
    }
  }
  parachute_names_ = simulation_->parachute_names();
  run_number_ = runs_ ? runs_->Next() : run_number_ + 1;
  // A restored run is held at its checkpoint: it has run before, and goes on when told to.
  status_ = blob ? SessionStatus::kPaused : SessionStatus::kCreated;
  fault_reason_.clear();
  // The checkpoint's events are the earlier run's: already published there, and in its
  // recording. The new run's stream and recording start at the checkpoint.
  events_published_ = blob ? simulation_->events().size() : 0;
  run_samples_ = 0;
  const double t = simulation_->current().time_s;
  const double interval = limits_.checkpoint_interval_s;
  // The next periodic checkpoint where the checkpointed run had its next: the same restarts,
  // so the same bits.
  next_checkpoint_s_ =
      interval > 0 && t > 0 ? (std::floor((t + kSameTime_s) / interval) + 1) * interval : interval;
  last_published_time_s_ = -1;
  next_stream_time_s_ = 0;
  if (blob && t > 0) {
    const double period = 1.0 / settings_.stream_rate_hz;
    next_stream_time_s_ = std::floor(t / period) * period;
  }
  lateness_s_.clear();
  StartSensors();
  pyro_fired_s_.assign(mission_->pyros.size(), std::nullopt);
  if (blob) {
    // The sensors and pyro channels go on as the checkpointed run's: its samples at the
    // checkpoint's time were taken there, so none is taken again here.
    StatusOr<sim::SimulationState> state = sim::DecodeCheckpoint(*blob);
    if (!state.ok()) return state.status();
    if (Status s = LoadHil(state->hil); !s.ok()) return s;
  }
  if (sink_) sink_->OnSample(*this, simulation_->current());
  PublishState(wall_now_ns);
  PublishNewEvents(wall_now_ns);
  if (!blob) SampleSensors(wall_now_ns);
  if (sink_) {
    ++info_seq_;
    sink_->OnInfo(*this, wall_now_ns);
  }
  if (blob) {
    std::ostringstream os;
    os << "run " << run_number_ << " continues run " << restored_from_run_
       << " from its checkpoint at t = " << t << " s (PAUSED: RESUME or STEP it)";
    Emit("restored", EventKind::kCommandApplied, os.str(), wall_now_ns);
    // The restored state is a checkpoint of this run too: a crash before its next one offers it
    // back from here (docs/checkpoints.md).
    if (sink_) sink_->OnCheckpoint(*this, *blob, wall_now_ns);
  }
  return OkStatus();
}

Status Session::CheckpointNow(std::string* blob, int64_t wall_now_ns) {
  if (status_ == SessionStatus::kFinished || status_ == SessionStatus::kFaulted) {
    return FailedPreconditionError("session '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; CHECKPOINT needs a run that goes on (RESET for a new one)");
  }
  if (Status s = simulation_->Checkpoint(blob, SaveHil()); !s.ok()) {
    if (s.code() == StatusCode::kFailedPrecondition) return s;
    return Fault(s, wall_now_ns);
  }
  return OkStatus();
}

void Session::SetStatus(SessionStatus status, int64_t wall_now_ns) {
  if (status == status_) return;
  const SessionStatus before = status_;
  status_ = status;
  Emit("status_" + std::string(SessionStatusName(status)), EventKind::kSessionStatusChanged,
       std::string(SessionStatusName(before)) + " -> " + SessionStatusName(status), wall_now_ns);
  if (sink_) {
    ++info_seq_;
    sink_->OnInfo(*this, wall_now_ns);
  }
}

void Session::Emit(const std::string& name, EventKind kind, const std::string& message,
                   int64_t wall_now_ns) {
  if (!sink_) return;
  const sim::Sample& s = simulation_->current();
  SessionEvent e;
  e.run = run_number_;
  e.seq = ++event_seq_;
  e.name = name;
  e.kind = kind;
  e.message = message;
  e.sim_time_s = s.time_s;
  e.altitude_m = s.altitude_m;
  e.airspeed_m_s = s.airspeed_m_s;
  e.load_factor_g = s.load_factor_g;
  for (const sim::ParachuteSample& p : s.parachutes) e.riser_force_N += p.riser_force_N;
  sink_->OnEvent(*this, e, wall_now_ns);
}

void Session::PublishCurrent(int64_t wall_now_ns) { PublishState(wall_now_ns); }

void Session::Report(const std::string& name, EventKind kind, const std::string& message,
                     int64_t wall_now_ns) {
  Emit(name, kind, message, wall_now_ns);
}

void Session::PublishNewEvents(int64_t wall_now_ns) {
  const std::vector<sim::EventRecord>& events = simulation_->events();
  for (; events_published_ < events.size(); ++events_published_) {
    const sim::EventRecord& r = events[events_published_];
    if (!sink_) continue;
    SessionEvent e;
    e.run = run_number_;
    e.seq = ++event_seq_;
    e.name = r.name;
    e.kind = SessionEventKind(r.kind);
    e.parachute_name = r.parachute;
    e.message = r.what;
    e.sim_time_s = r.time_s;
    e.altitude_m = r.altitude_m;
    e.airspeed_m_s = r.airspeed_m_s;
    e.load_factor_g = r.load_factor_g;
    e.riser_force_N = r.riser_force_N;
    sink_->OnEvent(*this, e, wall_now_ns);
  }
}

Status Session::CheckpointIfDue(int64_t wall_now_ns) {
  const double interval = limits_.checkpoint_interval_s;
  const double t = simulation_->current().time_s;
  if (!(interval > 0) || t + kSameTime_s < next_checkpoint_s_) return OkStatus();
  // The next one at the first multiple of the interval after this sample (a long sample
  // interval may pass several).
  next_checkpoint_s_ = (std::floor((t + kSameTime_s) / interval) + 1) * interval;
  std::string blob;
  if (Status s = simulation_->Checkpoint(&blob, SaveHil()); !s.ok()) return s;
  if (sink_) sink_->OnCheckpoint(*this, blob, wall_now_ns);
  return OkStatus();
}

namespace {
// Thins the state stream for one slice of bulk work, on every way out of it.
class ThinnedStream {
 public:
  ThinnedStream(bool* flag, bool on) : flag_(flag) { *flag_ = on; }
  ~ThinnedStream() { *flag_ = false; }
  ThinnedStream(const ThinnedStream&) = delete;
  ThinnedStream& operator=(const ThinnedStream&) = delete;

 private:
  bool* flag_;
};
}  // namespace

bool Session::StreamAllowsAnother() const {
  return !thin_stream_ ||
         SteadySeconds() - last_state_steady_s_ >= 1.0 / limits_.max_stream_rate_hz;
}

void Session::PublishState(int64_t wall_now_ns) {
  const sim::Sample& s = simulation_->current();
  if (s.time_s == last_published_time_s_) return;
  last_published_time_s_ = s.time_s;
  if (thin_stream_) last_state_steady_s_ = SteadySeconds();
  const double period = 1.0 / settings_.stream_rate_hz;
  while (next_stream_time_s_ <= s.time_s + kSameTime_s) next_stream_time_s_ += period;
  ++state_seq_;
  if (record_lateness_ && settings_.clock_mode == ClockMode::kRealTime &&
      status_ == SessionStatus::kRunning) {
    const double due_ns = static_cast<double>(anchor_wall_ns_) +
                          (s.time_s - anchor_sim_s_) / settings_.time_scale * 1e9;
    lateness_s_.push_back((static_cast<double>(wall_now_ns) - due_ns) * 1e-9);
    if (lateness_s_.size() > kLatenessWindow) lateness_s_.pop_front();
  }
  if (sink_) sink_->OnState(*this, s, state_seq_, wall_now_ns);
}

Status Session::Fault(const Status& why, int64_t wall_now_ns) {
  fault_reason_ = why.message();
  PublishNewEvents(wall_now_ns);
  Emit("fault", EventKind::kSessionFault, fault_reason_, wall_now_ns);
  SetStatus(SessionStatus::kFaulted, wall_now_ns);
  return Status(StatusCode::kSessionFaulted, "session '" + id_ + "' faulted: " + fault_reason_);
}

void Session::ForceFault(const std::string& why, int64_t now_ns) {
  if (status_ == SessionStatus::kFaulted) return;
  (void)Fault(Status(StatusCode::kSessionFaulted, why), now_ns);
}

StatusOr<bool> Session::AdvanceOne(int64_t wall_now_ns) {
  StatusOr<bool> more = simulation_->Advance();
  if (!more.ok()) return Fault(more.status(), wall_now_ns);
  if (!*more) {
    SetStatus(SessionStatus::kFinished, wall_now_ns);
    return false;
  }
  const sim::Sample& s = simulation_->current();
  if (sink_) sink_->OnSample(*this, s);
  SampleSensors(wall_now_ns);
  if ((s.time_s + kSameTime_s >= next_stream_time_s_ && StreamAllowsAnother()) ||
      simulation_->finished()) {
    PublishState(wall_now_ns);
  }
  PublishNewEvents(wall_now_ns);
  if (!simulation_->finished()) {
    if (Status c = CheckpointIfDue(wall_now_ns); !c.ok()) return Fault(c, wall_now_ns);
  }
  if (simulation_->finished()) {
    PublishState(wall_now_ns);
    SetStatus(SessionStatus::kFinished, wall_now_ns);
  } else if (limits_.max_run_samples > 0 && ++run_samples_ >= limits_.max_run_samples) {
    PublishState(wall_now_ns);
    Emit("run_limit", EventKind::kSessionStatusChanged,
         "the run ends after " + std::to_string(limits_.max_run_samples) +
             " output samples, the server's limit per run; RESET to run again",
         wall_now_ns);
    SetStatus(SessionStatus::kFinished, wall_now_ns);
  }
  return true;
}

void Session::AnchorClock(int64_t wall_now_ns) {
  anchor_wall_ns_ = wall_now_ns;
  anchor_sim_s_ = simulation_->current().time_s;
}

void Session::AnchorClockWithPhase(int64_t wall_now_ns, double phase) {
  if (settings_.clock_mode != ClockMode::kRealTime || !(phase > 0 && phase < 1)) {
    AnchorClock(wall_now_ns);
    return;
  }
  const double period_wall_ns = 1e9 / (settings_.stream_rate_hz * settings_.time_scale);
  AnchorClock(SaturatedSum(wall_now_ns, SaturatedNs(phase * period_wall_ns)));
}

Status Session::Start(int64_t wall_now_ns, double phase) {
  if (status_ != SessionStatus::kCreated) {
    return FailedPreconditionError("session '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; START needs CREATED (RESUME a paused one, RESET to rerun)");
  }
  AnchorClockWithPhase(wall_now_ns, phase);
  SetStatus(SessionStatus::kRunning, wall_now_ns);
  return OkStatus();
}

Status Session::Pause(int64_t wall_now_ns) {
  if (status_ != SessionStatus::kRunning) {
    return FailedPreconditionError("session '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; PAUSE needs RUNNING");
  }
  watchdog_due_ns_.reset();
  SetStatus(SessionStatus::kPaused, wall_now_ns);
  return OkStatus();
}

Status Session::Resume(int64_t wall_now_ns, double phase) {
  if (status_ != SessionStatus::kPaused) {
    return FailedPreconditionError("session '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; RESUME needs PAUSED");
  }
  watchdog_paused_ = false;
  AnchorClockWithPhase(wall_now_ns, phase);
  SetStatus(SessionStatus::kRunning, wall_now_ns);
  return OkStatus();
}

Status Session::RequireMovable(const char* what) const {
  const bool lockstep = settings_.clock_mode == ClockMode::kLockstep;
  if (watchdog_paused_) {
    return FailedPreconditionError(std::string(what) + ": session '" + id_ +
                                   "' was paused by its lockstep watchdog (no STEP within " +
                                   FormatSeconds(limits_.lockstep_watchdog_s) +
                                   " s); RESUME it to step again");
  }
  if (status_ == SessionStatus::kPaused) return OkStatus();
  if (lockstep && (status_ == SessionStatus::kCreated || status_ == SessionStatus::kRunning)) {
    return OkStatus();
  }
  return FailedPreconditionError(std::string(what) +
                                 " needs a LOCKSTEP session (CREATED, RUNNING "
                                 "or PAUSED) or a PAUSED one; session '" +
                                 id_ + "' is " + ClockModeName(settings_.clock_mode) + " and " +
                                 SessionStatusName(status_));
}

StatusOr<LongCommand> Session::BeginStep(int samples, double duration_s, int64_t wall_now_ns) {
  if (Status s = RequireMovable("STEP"); !s.ok()) return s;
  watchdog_due_ns_.reset();  // a step arrived
  if (samples < 0 || (samples == 0 && !(duration_s > 0)) || !std::isfinite(duration_s)) {
    return InvalidArgumentError("STEP needs step_samples >= 1 or step_duration_s > 0");
  }
  if (status_ == SessionStatus::kCreated) SetStatus(SessionStatus::kRunning, wall_now_ns);
  LongCommand command;
  if (samples > 0) {
    command.kind = LongCommand::Kind::kStepSamples;
    command.samples_left = samples;
  } else {
    command.kind = LongCommand::Kind::kStepDuration;
    command.end_time_s = simulation_->current().time_s + duration_s;
  }
  return command;
}

StatusOr<LongCommand> Session::BeginRunUntil(const UntilCondition& until, int64_t wall_now_ns) {
  if (Status s = RequireMovable("RUN_UNTIL"); !s.ok()) return s;
  watchdog_due_ns_.reset();
  if (until.kind == UntilCondition::Kind::kEvent && until.event.empty()) {
    return InvalidArgumentError("RUN_UNTIL until_event needs an event name");
  }
  if (status_ == SessionStatus::kCreated) SetStatus(SessionStatus::kRunning, wall_now_ns);
  LongCommand command;
  command.kind = LongCommand::Kind::kRunUntil;
  command.until = until;
  command.events_before = simulation_->events().size();
  return command;
}

StatusOr<bool> Session::Continue(LongCommand& command,
                                 std::chrono::steady_clock::time_point deadline,
                                 int64_t wall_now_ns) {
  auto reached = [&]() {
    const sim::Sample& s = simulation_->current();
    switch (command.kind) {
      case LongCommand::Kind::kStepSamples:
        return command.samples_left <= 0;
      case LongCommand::Kind::kStepDuration:
        return s.time_s + kSameTime_s >= command.end_time_s;
      case LongCommand::Kind::kRunUntil:
        break;
    }
    switch (command.until.kind) {
      case UntilCondition::Kind::kSimTime:
        return s.time_s + kSameTime_s >= command.until.value;
      case UntilCondition::Kind::kAltitude:
        return s.altitude_m <= command.until.value;
      case UntilCondition::Kind::kEvent:
        for (size_t i = command.events_before; i < simulation_->events().size(); ++i) {
          if (simulation_->events()[i].name == command.until.event) return true;
        }
        return false;
    }
    return true;
  };
  // A RUN_UNTIL past its first slice is bulk work: its stream is thinned to the server's
  // maximum stream rate in wall time, and the slice's last state ends it. At thousands of
  // simulated seconds a second it would otherwise write a hundred thousand states a second and
  // more through the server's one state writer, which every other session's state waits for (its
  // lock, and Fast DDS' event thread), and which no reader can take: each keeps the latest. A
  // STEP streams every state due, however long (the states a rig stepped through; docs/
  // protocol.md, "Streams").
  const ThinnedStream thinned(
      &thin_stream_, command.kind == LongCommand::Kind::kRunUntil && command.slices_done++ > 0);
  // The deadline is checked every few samples: a sample takes microseconds to a millisecond.
  constexpr int kSamplesBetweenClockReads = 4;
  for (int n = 1; !reached() && !simulation_->finished() && status_ != SessionStatus::kFaulted &&
                  status_ != SessionStatus::kFinished;
       ++n) {
    StatusOr<bool> more = AdvanceOne(wall_now_ns);
    if (!more.ok()) return more.status();
    if (!*more) break;
    --command.samples_left;
    if (n % kSamplesBetweenClockReads == 0 && std::chrono::steady_clock::now() >= deadline &&
        !reached()) {
      if (thin_stream_) PublishState(wall_now_ns);  // the slice's last state
      return false;
    }
  }
  PublishState(wall_now_ns);  // the stream's latest is the state the reply carries
  ArmWatchdog(wall_now_ns);
  return true;
}

void Session::ArmWatchdog(int64_t now_ns) {
  last_step_end_ns_ = now_ns;
  watchdog_due_ns_.reset();
  if (settings_.clock_mode != ClockMode::kLockstep || !(limits_.lockstep_watchdog_s > 0) ||
      status_ != SessionStatus::kRunning) {
    return;
  }
  watchdog_due_ns_ = SaturatedSum(now_ns, SaturatedNs(limits_.lockstep_watchdog_s * 1e9));
}

Status Session::RunToEnd(StatusOr<LongCommand> command, int64_t wall_now_ns) {
  if (!command.ok()) return command.status();
  StatusOr<bool> done =
      Continue(command.value(), std::chrono::steady_clock::time_point::max(), wall_now_ns);
  return done.ok() ? OkStatus() : done.status();
}

Status Session::Step(int samples, double duration_s, int64_t wall_now_ns) {
  return RunToEnd(BeginStep(samples, duration_s, wall_now_ns), wall_now_ns);
}

Status Session::RunUntil(const UntilCondition& until, int64_t wall_now_ns) {
  return RunToEnd(BeginRunUntil(until, wall_now_ns), wall_now_ns);
}

Status Session::AfterCommand(const Status& s, int64_t wall_now_ns) {
  if (!s.ok()) {
    if (s.code() == StatusCode::kInternal) return Fault(s, wall_now_ns);
    return s;
  }
  PublishNewEvents(wall_now_ns);
  last_published_time_s_ = -1;  // the state changed at the same time: publish it again
  const double keep = next_stream_time_s_;
  PublishState(wall_now_ns);
  next_stream_time_s_ = keep;
  return OkStatus();
}

namespace {
Status NotActive(const std::string& id, SessionStatus status) {
  return FailedPreconditionError("session '" + id + "' is " + SessionStatusName(status) +
                                 ": parachute commands need CREATED, RUNNING or PAUSED");
}
bool Active(SessionStatus s) {
  return s == SessionStatus::kCreated || s == SessionStatus::kRunning ||
         s == SessionStatus::kPaused;
}
}  // namespace

Status Session::Deploy(const std::string& parachute, int64_t wall_now_ns) {
  if (!Active(status_)) return NotActive(id_, status_);
  return AfterCommand(simulation_->Deploy(parachute), wall_now_ns);
}

Status Session::Disreef(const std::string& parachute, int64_t wall_now_ns) {
  if (!Active(status_)) return NotActive(id_, status_);
  return AfterCommand(simulation_->Disreef(parachute), wall_now_ns);
}

Status Session::Release(const std::string& parachute, int64_t wall_now_ns) {
  if (!Active(status_)) return NotActive(id_, status_);
  return AfterCommand(simulation_->Release(parachute), wall_now_ns);
}

Status Session::CutBridles(const std::string& parachute, int count, int64_t wall_now_ns) {
  if (!Active(status_)) return NotActive(id_, status_);
  return AfterCommand(simulation_->CutBridles(parachute, count), wall_now_ns);
}

Status Session::Fire(const std::string& channel, int64_t wall_now_ns) {
  if (!Active(status_)) return NotActive(id_, status_);
  for (size_t i = 0; i < mission_->pyros.size(); ++i) {
    const mission::PyroChannel& c = mission_->pyros[i];
    if (c.name != channel) continue;
    if (pyro_fired_s_[i]) {
      return Status(StatusCode::kOk, "pyro channel '" + c.name + "' already fired at t = " +
                                         FormatSeconds(*pyro_fired_s_[i]) +
                                         " s in this run; a channel fires once: not fired again");
    }
    const double t = simulation_->current().time_s;
    Status s = simulation_->ScheduleCommand("pyro_" + c.name, c.actions, c.delay_s);
    if (s.ok()) pyro_fired_s_[i] = t;
    return AfterCommand(s, wall_now_ns);
  }
  std::string known;
  for (const mission::PyroChannel& c : mission_->pyros)
    known += (known.empty() ? "" : ", ") + c.name;
  return NotFoundError("no pyro channel '" + channel + "' in mission '" + mission_->name + "'" +
                       (known.empty() ? std::string("; it has none (the mission's `pyros` list)")
                                      : "; its channels: " + known));
}

double Session::OutputIntervalFor(double stream_rate_hz) const {
  double interval = std::min(mission_->integrator.output_interval_s, 1.0 / stream_rate_hz);
  for (const mission::Sensor& sensor : mission_->sensors) {
    interval = std::min(interval, 1.0 / sensor.rate_hz);
  }
  return interval;
}

void Session::StartSensors() {
  const std::vector<mission::Sensor>& list = mission_->sensors;
  sensor_channels_.resize(list.size());
  gnss_history_.clear();
  gnss_history_s_ = 0;
  for (size_t i = 0; i < list.size(); ++i) {
    SensorChannel& c = sensor_channels_[i];
    c.imu = sensors::InitialImuState(list[i].imu);
    c.barometer = sensors::InitialBarometerState(list[i].barometer);
    c.gnss = sensors::InitialGnssState(list[i].gnss);
    c.next_due_s = 0;
    c.last_time_s = 0;
    c.sampled = false;
    if (list[i].kind == mission::SensorKind::kGnss) {
      gnss_history_s_ = std::max(gnss_history_s_, list[i].gnss.latency_s);
    }
  }
}

sim::HilState Session::SaveHil() const {
  sim::HilState hil;
  hil.sensors.assign(sensor_channels_.begin(), sensor_channels_.end());
  hil.gnss_history.assign(gnss_history_.begin(), gnss_history_.end());
  hil.pyro_fired_s = pyro_fired_s_;
  return hil;
}

Status Session::LoadHil(const sim::HilState& hil) {
  if (hil.sensors.size() != mission_->sensors.size() ||
      hil.pyro_fired_s.size() != mission_->pyros.size()) {
    return InvalidArgumentError("cannot restore the checkpoint: it holds the state of " +
                                std::to_string(hil.sensors.size()) + " sensors and " +
                                std::to_string(hil.pyro_fired_s.size()) +
                                " pyro channels, mission '" + mission_->name + "' has " +
                                std::to_string(mission_->sensors.size()) + " and " +
                                std::to_string(mission_->pyros.size()) +
                                " (a checkpoint of a simulation without a session?)");
  }
  for (size_t i = 0; i < hil.sensors.size(); ++i) {
    static_cast<sim::SensorChannelState&>(sensor_channels_[i]) = hil.sensors[i];
  }
  gnss_history_.assign(hil.gnss_history.begin(), hil.gnss_history.end());
  pyro_fired_s_ = hil.pyro_fired_s;
  return OkStatus();
}

void Session::SampleSensors(int64_t wall_now_ns) {
  const std::vector<mission::Sensor>& list = mission_->sensors;
  if (list.empty()) return;
  const sim::Sample& s = simulation_->current();
  const double t = s.time_s;
  sensors::GnssTruth truth;
  truth.time_s = t;
  truth.north_m = s.north_m;
  truth.east_m = s.east_m;
  truth.altitude_m = s.altitude_m;
  truth.v_E_m_s = {s.v_north_m_s, s.v_east_m_s, s.v_down_m_s};
  if (gnss_history_s_ > 0) {
    gnss_history_.push_back(truth);
    // Keep the newest truth at least the latency old, and nothing older than it.
    while (gnss_history_.size() > 1 &&
           gnss_history_[1].time_s <= t - gnss_history_s_ + kSameTime_s) {
      gnss_history_.pop_front();
    }
  }
  sensors::RigidBodyMotion motion;
  motion.specific_force_B_m_s2 = s.specific_force_B_m_s2;
  motion.angular_rate_B_rad_s =
      Eigen::Vector3d(s.p_deg_s, s.q_deg_s, s.r_deg_s) * (3.14159265358979323846 / 180);
  motion.angular_acceleration_B_rad_s2 = s.angular_acceleration_B_rad_s2;
  for (size_t i = 0; i < list.size(); ++i) {
    SensorChannel& c = sensor_channels_[i];
    if (t + kSameTime_s < c.next_due_s) continue;
    const mission::Sensor& sensor = list[i];
    const double period = 1.0 / sensor.rate_hz;
    // The next due time on the sensor's own grid, past this sample.
    c.next_due_s = (std::floor((t + kSameTime_s) / period) + 1) * period;
    const double dt = c.sampled ? t - c.last_time_s : 0.0;
    c.sampled = true;
    c.last_time_s = t;
    SensorSample out;
    out.run = run_number_;
    out.seq = ++c.seq;
    out.sensor = &sensor;
    out.sim_time_s = t;
    switch (sensor.kind) {
      case mission::SensorKind::kImu:
        out.imu = sensors::SampleImu(sensor.imu, &c.imu, motion, s.cg_B_m, dt);
        break;
      case mission::SensorKind::kBarometer:
        out.barometer =
            sensors::SampleBarometer(sensor.barometer, &c.barometer, s.static_pressure_Pa, dt);
        break;
      case mission::SensorKind::kGnss: {
        // The latest truth at least latency_s old (the oldest kept, early in the run).
        const sensors::GnssTruth* delayed = &truth;
        if (!gnss_history_.empty()) {
          delayed = &gnss_history_.front();
          for (const sensors::GnssTruth& h : gnss_history_) {
            if (h.time_s <= t - sensor.gnss.latency_s + kSameTime_s) delayed = &h;
          }
        }
        out.gnss = sensors::SampleGnss(sensor.gnss, &c.gnss, *delayed);
        break;
      }
    }
    if (sink_) sink_->OnSensor(*this, out, wall_now_ns);
  }
}

Status Session::Set(const std::string& key, const std::string& value, int64_t wall_now_ns) {
  if (status_ == SessionStatus::kFaulted) {
    return FailedPreconditionError("session '" + id_ + "' is FAULTED (" + fault_reason_ +
                                   "); RESET or DELETE it");
  }
  if (key == "time_scale") {
    double scale = 0;
    if (!ParseDouble(value, &scale) || scale < limits_.min_time_scale ||
        scale > limits_.max_time_scale) {
      std::ostringstream os;
      os << "time_scale '" << value << "': allowed a number from " << limits_.min_time_scale
         << " to " << limits_.max_time_scale;
      return InvalidArgumentError(os.str());
    }
    AnchorClock(wall_now_ns);  // the new scale counts from now
    settings_.time_scale = scale;
  } else if (key == "stream_rate_hz") {
    double rate = 0;
    if (!ParseDouble(value, &rate) || !(rate > 0) || rate > limits_.max_stream_rate_hz) {
      std::ostringstream os;
      os << "stream_rate_hz '" << value
         << "': allowed a number > 0 and <= " << limits_.max_stream_rate_hz;
      return InvalidArgumentError(os.str());
    }
    settings_.stream_rate_hz = rate;
    if (Status s = simulation_->SetOutputInterval(OutputIntervalFor(rate)); !s.ok()) {
      return s;
    }
    next_stream_time_s_ = simulation_->current().time_s + 1.0 / rate;
  } else if (key == "wind") {
    const size_t comma = value.find(',');
    double north = 0, east = 0;
    if (comma == std::string::npos || !ParseDouble(value.substr(0, comma), &north) ||
        !ParseDouble(value.substr(comma + 1), &east)) {
      return InvalidArgumentError("wind '" + value +
                                  "': allowed 'north_m_s,east_m_s', e.g. '3.5,-2'");
    }
    if (std::hypot(north, east) > protocol::kMaxWindSpeed_m_s) {
      const std::string bound = std::to_string(static_cast<int>(protocol::kMaxWindSpeed_m_s));
      return InvalidArgumentError("wind '" + value + "': its speed is above " + bound +
                                  " m/s; allowed: a speed of 0 to " + bound + " m/s");
    }
    if (!Active(status_)) return NotActive(id_, status_);
    if (Status s = AfterCommand(simulation_->SetWind(physics::WindProfile({{0.0, north, east}})),
                                wall_now_ns);
        !s.ok()) {
      return s;
    }
  } else if (key == "watchdog_s") {
    double timeout = 0;
    if (!ParseDouble(value, &timeout) || timeout < 0 || timeout > 3600) {
      return InvalidArgumentError("watchdog_s '" + value +
                                  "': allowed wall seconds from 0 (off) to 3600");
    }
    limits_.lockstep_watchdog_s = timeout;
    if (watchdog_due_ns_) ArmWatchdog(last_step_end_ns_);
  } else if (key == "watchdog_pause") {
    if (value != "true" && value != "false") {
      return InvalidArgumentError("watchdog_pause '" + value + "': allowed true or false");
    }
    limits_.lockstep_watchdog_pause = value == "true";
  } else {
    return InvalidArgumentError(
        "unknown setting '" + key +
        "'; allowed: time_scale, stream_rate_hz, wind, watchdog_s, watchdog_pause");
  }
  Emit("set_" + key, EventKind::kCommandApplied, key + " = " + value, wall_now_ns);
  if (sink_) {
    ++info_seq_;
    sink_->OnInfo(*this, wall_now_ns);
  }
  return OkStatus();
}

Status Session::Reset(int64_t wall_now_ns) {
  const SessionStatus before = status_;
  watchdog_due_ns_.reset();
  watchdog_paused_ = false;
  if (Status s = Build(wall_now_ns); !s.ok()) return s;
  status_ = before;
  SetStatus(SessionStatus::kCreated, wall_now_ns);
  return OkStatus();
}

std::optional<int64_t> Session::NextDue() const {
  if (status_ != SessionStatus::kRunning) return std::nullopt;
  if (settings_.clock_mode == ClockMode::kLockstep) return watchdog_due_ns_;
  if (settings_.clock_mode == ClockMode::kAsFastAsPossible) return anchor_wall_ns_;
  const double due = static_cast<double>(anchor_wall_ns_) +
                     (next_stream_time_s_ - anchor_sim_s_) / settings_.time_scale * 1e9;
  return SaturatedNs(std::ceil(due));
}

std::optional<int64_t> Session::Tick(int64_t wall_now_ns) {
  if (status_ == SessionStatus::kRunning && settings_.clock_mode == ClockMode::kLockstep) {
    // Never advances by itself; the only clock a lockstep session has is its watchdog.
    if (watchdog_due_ns_ && wall_now_ns >= *watchdog_due_ns_) {
      watchdog_due_ns_.reset();
      const double waited_s = static_cast<double>(wall_now_ns - last_step_end_ns_) * 1e-9;
      const bool pause = limits_.lockstep_watchdog_pause;
      Emit("lockstep_watchdog", EventKind::kLockstepWatchdog,
           "no STEP for " + FormatSeconds(waited_s) + " s (watchdog " +
               FormatSeconds(limits_.lockstep_watchdog_s) + " s) at sim time " +
               FormatSeconds(simulation_->current().time_s) + " s" +
               (pause ? "; paused: RESUME to step again" : ""),
           wall_now_ns);
      if (pause) {
        watchdog_paused_ = true;
        SetStatus(SessionStatus::kPaused, wall_now_ns);
      }
    }
    return watchdog_due_ns_;
  }
  if (status_ != SessionStatus::kRunning || settings_.clock_mode == ClockMode::kLockstep) {
    return std::nullopt;
  }
  if (settings_.clock_mode == ClockMode::kAsFastAsPossible) {
    // Bulk work: the stream thinned in wall time, as in Continue's later slices.
    const double stop = SteadySeconds() + limits_.afap_slice_wall_s;
    const ThinnedStream thinned(&thin_stream_, true);
    do {
      StatusOr<bool> more = AdvanceOne(wall_now_ns);
      if (!more.ok() || !*more || status_ != SessionStatus::kRunning) return std::nullopt;
    } while (SteadySeconds() < stop);
    PublishState(wall_now_ns);
    anchor_wall_ns_ = wall_now_ns;
    return wall_now_ns;
  }
  // Real time: simulated time follows the wall clock times the time scale.
  const double target_s = anchor_sim_s_ + static_cast<double>(wall_now_ns - anchor_wall_ns_) *
                                              1e-9 * settings_.time_scale;
  while (simulation_->current().time_s + simulation_->output_interval_s() <=
         target_s + kSameTime_s) {
    StatusOr<bool> more = AdvanceOne(wall_now_ns);
    if (!more.ok() || !*more || status_ != SessionStatus::kRunning) return std::nullopt;
  }
  return NextDue();
}

}  // namespace parasim::session
