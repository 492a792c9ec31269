#include "session/session_manager.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <stdexcept>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <spdlog/spdlog.h>

#include "common/error.h"
#include "common/key_expr.h"
#include "common/wire_bound.h"
#include "mission/mission_loader.h"

namespace parasim::session {

namespace {

constexpr size_t kCancellerSlack = 8;

bool IsLong(CommandKind kind) {
  return kind == CommandKind::kStep || kind == CommandKind::kRunUntil;
}

// PAUSE, RESET and DELETE cut a STEP or RUN_UNTIL short: an operator who pauses a session that
// runs to the ground means now, not after it.
bool Cancels(CommandKind kind) {
  return kind == CommandKind::kPause || kind == CommandKind::kReset || kind == CommandKind::kDelete;
}

CommandResult ResultOf(const Status& status, const std::string& session_id) {
  CommandResult r;
  r.status = status;
  r.session_id = session_id;
  return r;
}

double Percentile(std::vector<double>& values, double p) {
  if (values.empty()) return 0;
  const size_t k = static_cast<size_t>(std::floor(p * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// A session's latest streamed sample (Entry::streamed). At namespace scope, not nested in Entry:
// clang cannot use the default member initializers of a class nested in one still being defined
// (std::optional<T>::emplace() then finds T not default-constructible).
struct StreamedState {
  sim::Sample sample;
  uint32_t run = 0;
  uint64_t seq = 0;
  int64_t wall_time_ns = 0;
};

}  // namespace

struct SessionManager::Pending {
  CommandRequest request;
  Completion done;
};

struct SessionManager::Entry {
  Entry(std::string session_id, std::string creator)
      : id(std::move(session_id)), owner(std::move(creator)) {}
  const std::string id;
  const std::string owner;  // CommandRequest::principal of the CREATE

  // Lock 1: the session and everything a worker touches while serving it.
  std::mutex mutex;
  std::unique_ptr<Session> session;
  // A campaign session (CREATE with campaign_yaml) has this instead of `session`.
  std::unique_ptr<CampaignSession> campaign;
  Recorder recorder;
  uint32_t recorded_run = 0;
  uint32_t ended_run = 0;  // the last run put in the journal of ended runs (EndRun)
  // RESTORE of an offered run: the offer, taken from the catalog until the session is built (put
  // back if it cannot be).
  std::optional<OfferedRun> offer;
  // The latest sample of the session's state stream, as the sink was given it: what a reply
  // carries as result_state, so that it is the very sample subscribers have.
  using Streamed = StreamedState;
  std::optional<Streamed> streamed;
  std::unique_ptr<EntrySink> sink;
  std::deque<Pending> pending;  // seen by a worker, in arrival order
  struct Running {
    LongCommand command;
    Pending pending;
  };
  std::optional<Running> running;  // the STEP or RUN_UNTIL in progress
  bool deleted = false;
  bool pause_for_recording = false;  // ManagerOptions::pause_on_recording_failure, due
  int64_t created_wall_ns = 0;

  // Lock 2: what Submit and LIST touch without waiting for a slice.
  std::mutex inbox_mutex;
  std::deque<Pending> inbox;
  size_t depth = 0;  // inbox + pending + running
  std::optional<SessionInfoView> info;

  // Under schedule_mutex_.
  bool queued = false;
  bool bulk = false;  // its last slice was bulk work: queued in bulk_ready_ (if queued)
  std::atomic<bool> tick_due{false};
  std::atomic<uint64_t> generation{0};
};

// Fans a session's output out to its recording and to the manager's sink, stamped with the wall
// clock (the session itself runs on the monotonic one).
class SessionManager::EntrySink : public SessionSink {
 public:
  EntrySink(SessionManager* manager, Entry* entry) : manager_(manager), entry_(entry) {}

  void OnState(const Session& session, const sim::Sample& sample, uint64_t seq,
               int64_t /*steady_ns*/) override {
    const int64_t wall_ns = manager_->WallNow();
    if (!entry_->streamed) entry_->streamed.emplace();
    Entry::Streamed& latest = *entry_->streamed;
    latest.sample = sample;  // reuses its parachutes' storage: no allocation per sample
    latest.run = session.run_number();
    latest.seq = seq;
    latest.wall_time_ns = wall_ns;
    if (manager_->sink_) {
      manager_->sink_->OnState(session.id(), session.run_number(), session.parachute_names(),
                               sample, seq, wall_ns);
    }
  }
  void OnSensor(const Session& session, const SensorSample& sample,
                int64_t /*steady_ns*/) override {
    if (manager_->sink_) manager_->sink_->OnSensor(session.id(), sample, manager_->WallNow());
  }
  void OnEvent(const Session& session, const SessionEvent& event, int64_t /*steady_ns*/) override {
    const int64_t wall_ns = manager_->WallNow();
    Recording(session);
    Recorded(entry_->recorder.WriteEvent(event, wall_ns), session);
    if (manager_->sink_) {
      manager_->sink_->OnEvent(manager_->InfoOf(*entry_, session), event, wall_ns);
    }
    ReportRecordingFailure();
  }
  void OnInfo(const Session& session, int64_t /*steady_ns*/) override {
    Recording(session);
    if (session.status() == SessionStatus::kFinished) manager_->EndRun(*entry_, "finished");
    if (session.status() == SessionStatus::kFaulted) manager_->EndRun(*entry_, "faulted");
    manager_->RefreshInfo(*entry_, session);
    if (manager_->sink_) {
      manager_->sink_->OnInfo(manager_->InfoOf(*entry_, session), manager_->WallNow());
    }
    ReportRecordingFailure();
  }
  void OnSample(const Session& session, const sim::Sample& sample) override {
    Recording(session);
    Recorded(entry_->recorder.WriteSample(sample), session);
    if (!failure_.empty()) ReportRecordingFailure();
  }
  // A checkpoint that cannot be written is reported (checkpoint_failed, kind fault) and logged;
  // the session and its recording go on, and the next checkpoint tries again.
  void OnCheckpoint(const Session& session, const std::string& blob, int64_t) override {
    Recording(session);
    if (Status s = entry_->recorder.WriteCheckpoint(blob); !s.ok()) {
      const std::string message = "session '" + session.id() + "' run " +
                                  std::to_string(session.run_number()) +
                                  ": checkpoint not written (the session goes on): " + s.message();
      spdlog::warn("{}", message);
      if (entry_->session) {
        entry_->session->Report("checkpoint_failed", EventKind::kSessionFault, message,
                                manager_->SteadyNow());
      }
    }
  }
  /// A command has run: its rows are flushed (a lockstep or paused session may write nothing more
  /// for a long time, and a row must not wait in a buffer for that).
  void CommandDone() {
    if (entry_->session) Recorded(entry_->recorder.Flush(), *entry_->session);
    ReportRecordingFailure();
  }
  /// Reports a failure found while Session::Create was building the session (there was no
  /// session to report through yet); the manager calls it once the entry holds the session.
  void ReportPending() { ReportRecordingFailure(); }

 private:
  // Opens the recording of the session's current run on its first output.
  void Recording(const Session& session) {
    if (manager_->options_.data_dir.empty() || entry_->recorded_run == session.run_number()) {
      return;
    }
    if (entry_->recorded_run != 0) manager_->EndRun(*entry_, "reset");  // the run it replaces
    entry_->recorded_run = session.run_number();
    Recorded(entry_->recorder.Open(manager_->options_.data_dir, session, session.run_number(),
                                   manager_->WallNow(), entry_->owner),
             session);
  }

  // A recording that cannot be opened or written is closed, logged and reported once on the
  // session's event stream; the session keeps running, unrecorded until its next run (RESET)
  // tries again. It never stops the session or the server.
  void Recorded(const Status& s, const Session& session) {
    if (s.ok()) return;
    entry_->recorder.Close();
    const bool pause = manager_->options_.pause_on_recording_failure;
    failure_ = "session '" + session.id() + "' run " + std::to_string(session.run_number()) +
               " is not recorded from here on (" +
               (pause ? "the session is PAUSED (recording_failure: pause); RESUME runs it on"
                      : "the session keeps running") +
               "): " + s.message();
    if (pause) entry_->pause_for_recording = true;
    spdlog::warn("{}", failure_);
  }

  // After the callback has passed on its own output, so that event numbers stay in order.
  void ReportRecordingFailure() {
    if (failure_.empty() || !entry_->session) return;
    const std::string message = std::move(failure_);
    failure_.clear();
    entry_->session->Report("recording_failed", EventKind::kSessionFault, message,
                            manager_->SteadyNow());
  }

  std::string failure_;  ///< not yet reported
  SessionManager* manager_;
  Entry* entry_;
};

SessionManager::SessionManager(ManagerOptions options, ManagerSink* sink)
    : options_(std::move(options)), sink_(sink), runs_(HighestRecordedRun(options_.data_dir)) {
  for (OfferedRun& offer : OfferedRuns(options_.data_dir)) {
    spdlog::info("offering session '{}' back: run {} at its checkpoint at t = {} s ({})",
                 offer.recorded.session_id, offer.recorded.run, offer.sim_time_s,
                 offer.recorded.folder);
    const std::string id = offer.recorded.session_id;
    offers_.emplace(id, std::move(offer));
  }
}

void SessionManager::EndRun(Entry& entry, const char* why) {
  if (options_.data_dir.empty() || entry.recorded_run == 0 ||
      entry.ended_run == entry.recorded_run || entry.recorder.folder().empty()) {
    return;
  }
  entry.ended_run = entry.recorded_run;
  if (Status s = AppendEndedRun(options_.data_dir, entry.recorded_run, entry.id, why); !s.ok()) {
    // The run would be offered again after a restart, which DELETE settles: logged, not fatal.
    spdlog::warn("session '{}' run {}: {}", entry.id, entry.recorded_run, s.message());
  }
}

SessionInfoView SessionManager::InfoOf(const OfferedRun& offer) const {
  SessionInfoView v;
  const RecordedRun& r = offer.recorded;
  v.session_id = r.session_id;
  v.run = r.run;
  v.seq = 1;
  v.sim_time_s = offer.sim_time_s;
  v.mission_name = r.mission_name;
  v.model = r.model;
  v.clock_mode = r.clock_mode;
  v.time_scale = r.time_scale;
  v.status = SessionStatus::kOffered;
  v.stream_rate_hz = r.stream_rate_hz;
  v.created_wall_time_ns = r.created_wall_time_ns;
  return v;
}

Status SessionManager::MayTakeOffer(const CommandRequest& r, const OfferedRun& offer) {
  if (!r.own_sessions_only || (!r.principal.empty() && r.principal == offer.recorded.owner)) {
    return OkStatus();
  }
  return Status(StatusCode::kPermissionDenied,
                "session '" + r.session_id + "' (OFFERED, run " +
                    std::to_string(offer.recorded.run) + ") was created by " +
                    (offer.recorded.owner.empty() ? std::string("no identity known")
                                                  : std::string("another identity")) +
                    "; a client in this role may RESTORE or DELETE only the offers of the "
                    "sessions it created (docs/security.md)");
}

Status SessionManager::MayTakeOffer(const CommandRequest& r) {
  std::lock_guard<std::mutex> lock(map_mutex_);
  auto it = offers_.find(r.session_id);
  return it == offers_.end() ? OkStatus() : MayTakeOffer(r, it->second);
}

bool SessionManager::IsOffered(const std::string& session_id) {
  std::lock_guard<std::mutex> lock(map_mutex_);
  return offers_.count(session_id) > 0;
}

void SessionManager::RunOnScheduler(std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(schedule_mutex_);
    if (!workers_.empty() && !stopping_) {
      deferred_.push_back(std::move(task));
      schedule_cv_.notify_one();
      return;
    }
  }
  task();  // no scheduler thread (tests that Execute on their own thread, or stopping)
}

std::optional<CommandResult> SessionManager::AnswerOffered(const CommandRequest& r) {
  std::unique_lock<std::mutex> lock(map_mutex_);
  auto it = offers_.find(r.session_id);
  if (it == offers_.end()) return std::nullopt;
  CommandResult result;
  result.session_id = r.session_id;
  if (r.kind == CommandKind::kGet) {
    result.sessions.push_back(InfoOf(it->second));
    return result;
  }
  if (r.kind == CommandKind::kDelete) {
    const uint32_t run = it->second.recorded.run;
    offers_.erase(it);
    lock.unlock();
    if (Status s = AppendEndedRun(options_.data_dir, run, r.session_id, "declined"); !s.ok()) {
      spdlog::warn("session '{}' run {}: {}", r.session_id, run, s.message());
    }
    if (sink_) sink_->OnDeleted(r.session_id, WallNow());
    return result;
  }
  result.status = FailedPreconditionError(
      "session '" + r.session_id + "' is OFFERED (run " + std::to_string(it->second.recorded.run) +
      " of an earlier server, at its checkpoint at t = " + std::to_string(it->second.sim_time_s) +
      " s): RESTORE it to take it back, or DELETE it to decline it");
  return result;
}

SessionManager::~SessionManager() { Stop(); }

int64_t SessionManager::WallNow() const {
  if (options_.clock) return options_.clock();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int64_t SessionManager::SteadyNow() const {
  if (options_.steady_clock) return options_.steady_clock();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

SessionInfoView SessionManager::InfoOf(const Entry& entry) const {
  return InfoOf(entry, *entry.session);
}

SessionInfoView SessionManager::InfoOf(const Entry& entry, const Session& session) const {
  SessionInfoView v;
  v.session_id = session.id();
  v.run = session.run_number();
  v.seq = session.info_seq();
  v.sim_time_s = session.current().time_s;
  v.mission_name = session.mission().name;
  v.model = session.settings().model;
  v.clock_mode = session.settings().clock_mode;
  v.time_scale = session.settings().time_scale;
  v.status = session.status();
  v.fault_reason = session.fault_reason();
  v.stream_rate_hz = session.settings().stream_rate_hz;
  v.created_wall_time_ns = entry.created_wall_ns;
  v.has_sensors = !session.mission().sensors.empty();
  return v;
}

void SessionManager::RefreshInfo(Entry& entry) {
  if (entry.session) RefreshInfo(entry, *entry.session);
}

void SessionManager::RefreshInfo(Entry& entry, const Session& session) {
  SessionInfoView info = InfoOf(entry, session);
  std::lock_guard<std::mutex> lock(entry.inbox_mutex);
  entry.info = std::move(info);
}

void SessionManager::FillState(Entry& entry, CommandResult* result, bool publish) {
  if (publish) entry.session->PublishCurrent(SteadyNow());
  // A built session has streamed its initial state at least; if not, an invariant broke (the
  // worker faults the session with this and answers INTERNAL).
  if (!entry.streamed) throw std::logic_error("session '" + entry.id + "' has streamed no state");
  const Entry::Streamed& latest = *entry.streamed;
  result->state = latest.sample;
  result->state_run = latest.run;
  result->state_seq = latest.seq;
  result->state_wall_time_ns = latest.wall_time_ns;
  result->parachute_names = entry.session->parachute_names();
}

size_t SessionManager::session_count() const {
  std::lock_guard<std::mutex> lock(map_mutex_);
  return sessions_.size();
}

std::shared_ptr<SessionManager::Entry> SessionManager::Find(const std::string& id) const {
  std::lock_guard<std::mutex> lock(map_mutex_);
  auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<SessionManager::Entry>> SessionManager::Entries() const {
  std::vector<std::shared_ptr<Entry>> entries;
  std::lock_guard<std::mutex> lock(map_mutex_);
  entries.reserve(sessions_.size());
  for (const auto& [id, entry] : sessions_) entries.push_back(entry);
  return entries;
}

// From the catalog entries the workers keep current: LIST never waits for a slice.
std::vector<SessionInfoView> SessionManager::List() const {
  std::vector<SessionInfoView> out;
  for (const auto& entry : Entries()) {
    std::lock_guard<std::mutex> lock(entry->inbox_mutex);
    if (entry->info) out.push_back(*entry->info);
  }
  std::lock_guard<std::mutex> lock(map_mutex_);
  for (const auto& [id, offer] : offers_) out.push_back(InfoOf(offer));
  return out;
}

bool SessionManager::TakeToken(const std::string& client_id) {
  const double rate = options_.max_commands_per_s_per_client;
  if (client_id.empty() || !(rate > 0)) return true;
  const double burst = 2 * rate;
  const int64_t now = SteadyNow();
  std::lock_guard<std::mutex> lock(rate_mutex_);
  auto [it, fresh] = buckets_.try_emplace(client_id, TokenBucket{burst, now});
  TokenBucket& b = it->second;
  if (!fresh) {
    b.tokens = std::min(burst, b.tokens + static_cast<double>(now - b.refilled_ns) * 1e-9 * rate);
    b.refilled_ns = now;
  }
  // Forget clients that have been quiet long enough to be full again: the map stays as small as
  // the set of recently active clients.
  if (buckets_.size() > 4096) {
    for (auto i = buckets_.begin(); i != buckets_.end();) {
      const bool full = static_cast<double>(now - i->second.refilled_ns) * 1e-9 * rate >= burst;
      i = (full && i != it) ? buckets_.erase(i) : std::next(i);
    }
  }
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

void SessionManager::Submit(const CommandRequest& request, Completion done) {
  if (std::shared_ptr<Entry> entry = Enqueue(request, std::move(done))) MarkReady(entry, false);
}

std::shared_ptr<SessionManager::Entry> SessionManager::Enqueue(const CommandRequest& r,
                                                               Completion done) {
  auto refuse = [&](const Status& status, const std::string& id) {
    done(ResultOf(status, id));
    return nullptr;
  };
  if (stopped_) return refuse(Status(StatusCode::kUnavailable, "the server is stopping"), "");
  if (!TakeToken(r.client_id)) {
    ++commands_refused_;
    std::ostringstream os;
    os << "client '" << r.client_id << "' sends more than "
       << options_.max_commands_per_s_per_client
       << " commands per second (the server's limit); slow down and retry";
    return refuse(Status(StatusCode::kResourceExhausted, os.str()), r.session_id);
  }
  if (r.kind == CommandKind::kList) {
    CommandResult result;
    result.sessions = List();
    ++commands_done_;
    done(std::move(result));
    return nullptr;
  }

  std::shared_ptr<Entry> entry;
  if (r.kind == CommandKind::kCreate || r.kind == CommandKind::kRestore) {
    std::string id = r.session_id;
    if (!id.empty()) {
      if (Status s = ValidateChunk(id, "session id"); !s.ok()) return refuse(s, id);
    }
    if (r.mission_yaml.size() > options_.max_mission_yaml_bytes) {
      return refuse(
          InvalidArgumentError("mission_yaml is " + std::to_string(r.mission_yaml.size()) +
                               " bytes; allowed: up to " +
                               std::to_string(options_.max_mission_yaml_bytes)),
          id);
    }
    if (r.campaign_yaml.size() > options_.max_mission_yaml_bytes) {
      return refuse(
          InvalidArgumentError("campaign_yaml is " + std::to_string(r.campaign_yaml.size()) +
                               " bytes; allowed: up to " +
                               std::to_string(options_.max_mission_yaml_bytes)),
          id);
    }
    // The id is reserved now, so that a second CREATE of it is refused in order; the session is
    // built by a worker (loading and trimming a mission takes milliseconds to seconds).
    std::lock_guard<std::mutex> lock(map_mutex_);
    if (id.empty()) {
      auto taken = [&](const std::string& candidate) {
        return sessions_.count(candidate) || offers_.count(candidate);
      };
      while (taken("s" + std::to_string(next_auto_id_))) ++next_auto_id_;
      id = "s" + std::to_string(next_auto_id_++);
    }
    if (sessions_.count(id)) {
      return refuse(Status(StatusCode::kAlreadyExists, "session '" + id + "' exists already"), id);
    }
    std::optional<OfferedRun> offer;
    if (auto o = offers_.find(id); o != offers_.end()) {
      if (r.kind == CommandKind::kCreate) {
        return refuse(Status(StatusCode::kAlreadyExists,
                             "session '" + id + "' is OFFERED (run " +
                                 std::to_string(o->second.recorded.run) +
                                 " of an earlier server): RESTORE it, or DELETE it to decline "
                                 "it and free the id"),
                      id);
      }
      if (Status s = MayTakeOffer(r, o->second); !s.ok()) return refuse(s, id);
      if (r.restore_run != 0 && r.restore_run != o->second.recorded.run) {
        return refuse(InvalidArgumentError("session '" + id + "' offers run " +
                                           std::to_string(o->second.recorded.run) +
                                           "; RESTORE it with restore_run 0 (or that run), or "
                                           "restore run " +
                                           std::to_string(r.restore_run) + " under another id"),
                      id);
      }
    } else if (r.kind == CommandKind::kRestore && r.restore_run == 0) {
      return refuse(InvalidArgumentError(
                        "RESTORE needs restore_run (a run of the server's data directory, as "
                        "State.run and LIST show it) or the id of an OFFERED session"),
                    id);
    }
    if (sessions_.size() >= options_.max_sessions) {
      return refuse(
          Status(StatusCode::kResourceExhausted, "the server holds its maximum of " +
                                                     std::to_string(options_.max_sessions) +
                                                     " sessions; DELETE one first"),
          id);
    }
    // A restored offer stays its owner's, whoever (the owner or an operator) takes it back.
    const auto o = offers_.find(id);
    const bool owned_offer = o != offers_.end() && !o->second.recorded.owner.empty();
    entry = std::make_shared<Entry>(id, owned_offer ? o->second.recorded.owner : r.principal);
    entry->sink = std::make_unique<EntrySink>(this, entry.get());
    if (o != offers_.end()) {
      // Taken now, so that a second RESTORE of it is refused in order; put back if the session
      // cannot be built.
      entry->offer = std::move(o->second);
      offers_.erase(o);
    }
    sessions_[id] = entry;
    CommandRequest create = r;
    create.session_id = id;
    std::lock_guard<std::mutex> inbox_lock(entry->inbox_mutex);
    entry->inbox.push_back(Pending{std::move(create), std::move(done)});
    entry->depth = 1;
    return entry;
  }

  entry = Find(r.session_id);
  if (!entry) {
    if (r.kind == CommandKind::kDelete && IsOffered(r.session_id)) {
      if (Status s = MayTakeOffer(r); !s.ok()) return refuse(s, r.session_id);
      // Declining an offer writes the ended-runs file and tells the sink (which creates and
      // destroys DDS entities under its own lock): not on the caller's thread, which is the
      // transport's receive thread, inside Fast DDS' locks (a lock-order inversion
      // ThreadSanitizer found). A scheduler thread does it, then replies.
      RunOnScheduler([this, r, done = std::move(done)]() mutable {
        std::optional<CommandResult> declined = AnswerOffered(r);
        ++commands_done_;
        done(declined ? std::move(*declined)
                      : ResultOf(NotFoundError("no session '" + r.session_id +
                                               "' on this server (LIST shows them)"),
                                 r.session_id));
      });
      return nullptr;
    }
    if (std::optional<CommandResult> offered = AnswerOffered(r)) {
      ++commands_done_;
      done(std::move(*offered));
      return nullptr;
    }
    return refuse(
        NotFoundError("no session '" + r.session_id + "' on this server (LIST shows them)"),
        r.session_id);
  }
  if (r.own_sessions_only && r.kind != CommandKind::kGet &&
      (r.principal.empty() || r.principal != entry->owner)) {
    return refuse(Status(StatusCode::kPermissionDenied,
                         "session '" + r.session_id +
                             "' was created by another identity; a client in this role may "
                             "command only the sessions it created (docs/security.md)"),
                  r.session_id);
  }
  std::lock_guard<std::mutex> lock(entry->inbox_mutex);
  // PAUSE, RESET and DELETE get a few places beyond the limit: an operator can always stop a
  // session whose queue a client has filled.
  const size_t limit = options_.max_queue_depth + (Cancels(r.kind) ? kCancellerSlack : 0);
  if (entry->depth >= limit) {
    ++commands_refused_;
    return refuse(Status(StatusCode::kResourceExhausted,
                         "session '" + r.session_id + "' has " + std::to_string(entry->depth) +
                             " commands waiting, the server's limit; wait for their replies"),
                  r.session_id);
  }
  entry->inbox.push_back(Pending{r, std::move(done)});
  ++entry->depth;
  return entry;
}

CommandResult SessionManager::Execute(const CommandRequest& request) {
  std::promise<CommandResult> promise;
  std::future<CommandResult> future = promise.get_future();
  std::shared_ptr<Entry> entry =
      Enqueue(request, [&promise](CommandResult r) { promise.set_value(std::move(r)); });
  if (entry) {
    bool threads = false;
    {
      std::lock_guard<std::mutex> lock(schedule_mutex_);
      threads = !workers_.empty() && !stopping_;
    }
    if (threads) {
      MarkReady(entry, false);
    } else {
      while (future.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
        Service(entry);
      }
    }
  }
  return future.get();
}

void SessionManager::MarkReady(const std::shared_ptr<Entry>& entry, bool bulk) {
  std::lock_guard<std::mutex> lock(schedule_mutex_);
  bulk = bulk && bulk_lane_;
  if (entry->queued) {
    if (bulk || !entry->bulk) return;
    // A command for a session waiting for a bulk thread: the workers serve it now.
    auto it = std::find(bulk_ready_.begin(), bulk_ready_.end(), entry);
    if (it != bulk_ready_.end()) bulk_ready_.erase(it);
  }
  entry->queued = true;
  entry->bulk = bulk;
  if (bulk) {
    bulk_ready_.push_back(entry);
    bulk_cv_.notify_one();
  } else {
    ready_.push_back(entry);
    schedule_cv_.notify_one();
  }
}

StatusOr<std::shared_ptr<const mission::Mission>> SessionManager::LoadMission(
    const CommandRequest& r) {
  // The mission: inline text or a file of the server's mission folder.
  try {
    if (!r.mission_yaml.empty()) {
      const std::string origin = (r.mission_name.empty() ? "inline" : r.mission_name) + ".yaml";
      // A client's text: its tables may only be files of the server's own folders.
      mission::FileAccess access;
      access.allowed_folders.push_back(options_.missions_dir);
      access.allowed_folders.insert(access.allowed_folders.end(), options_.table_dirs.begin(),
                                    options_.table_dirs.end());
      return std::make_shared<const mission::Mission>(
          mission::LoadMissionFromString(r.mission_yaml, origin, options_.missions_dir, access));
    }
    if (r.mission_name.empty()) {
      return InvalidArgumentError("CREATE needs mission_name or mission_yaml");
    }
    if (Status s = ValidateChunk(r.mission_name, "mission name"); !s.ok()) return s;
    namespace fs = std::filesystem;
    const fs::path path = fs::path(options_.missions_dir) / (r.mission_name + ".yaml");
    if (!fs::exists(path)) {
      std::string known;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(options_.missions_dir, ec)) {
        if (e.path().extension() == ".yaml" &&
            e.path().filename().string().find(".calibration.") == std::string::npos) {
          known += (known.empty() ? "" : ", ") + e.path().stem().string();
        }
      }
      return NotFoundError("no mission '" + r.mission_name + "' in the server's " +
                           "mission folder; known: " + (known.empty() ? "none" : known));
    }
    return std::make_shared<const mission::Mission>(mission::LoadMission(path.string()));
  } catch (const InputError& e) {
    return InvalidArgumentError(std::string("bad mission: ") + e.what());
  }
}

void SessionManager::BuildSession(Entry& entry, const CommandRequest& r, CommandResult* result) {
  result->session_id = entry.id;
  StatusOr<std::shared_ptr<const mission::Mission>> mission = LoadMission(r);
  if (mission.ok()) {
    if (Status bounds = CheckMissionBounds(**mission); !bounds.ok()) mission = bounds;
  }
  if (!mission.ok()) {
    result->status = mission.status();
    return;
  }
  SessionSettings settings;
  settings.clock_mode = r.clock_mode;
  settings.model = r.model.empty() ? "sm1" : r.model;
  settings.time_scale = r.time_scale == 0 ? 1.0 : r.time_scale;
  settings.stream_rate_hz =
      r.stream_rate_hz == 0 ? options_.default_stream_rate_hz : r.stream_rate_hz;
  entry.created_wall_ns = WallNow();
  StatusOr<std::unique_ptr<Session>> session =
      Session::Create(entry.id, std::move(mission).value(), settings, options_.limits,
                      entry.sink.get(), SteadyNow(), &runs_);
  if (!session.ok()) {
    result->status = session.status();
    return;
  }
  entry.session = std::move(session).value();
  entry.sink->ReportPending();
  entry.session->set_record_lateness(record_lateness_);
  RefreshInfo(entry);
  FillState(entry, result, /*publish=*/false);  // the new run's first sample is streamed
  result->sessions.push_back(InfoOf(entry));
}

SessionInfoView SessionManager::CampaignInfoOf(const Entry& entry) const {
  const CampaignSession& c = *entry.campaign;
  SessionInfoView v;
  v.session_id = entry.id;
  v.run = c.run_number();
  v.seq = c.info_seq();
  v.sim_time_s = 0;
  v.mission_name = c.prepared().mission_name;
  v.model = c.model();
  v.clock_mode = ClockMode::kAsFastAsPossible;
  v.time_scale = 1;
  v.status = c.status();
  v.fault_reason = c.fault_reason();
  v.stream_rate_hz = 0;  // no state stream
  v.created_wall_time_ns = entry.created_wall_ns;
  return v;
}

void SessionManager::PublishCampaignProgress(Entry& entry) {
  if (!sink_) return;
  entry.campaign->NextProgressSeq();
  sink_->OnCampaignProgress(entry.campaign->Progress(std::chrono::steady_clock::now()), WallNow());
}

void SessionManager::PublishCampaignStatus(Entry& entry, SessionStatus before) {
  CampaignSession& c = *entry.campaign;
  c.NextInfoSeq();
  const SessionInfoView info = CampaignInfoOf(entry);
  {
    std::lock_guard<std::mutex> lock(entry.inbox_mutex);
    entry.info = info;
  }
  if (sink_) {
    if (before != c.status()) sink_->OnEvent(info, c.StatusEvent(before), WallNow());
    sink_->OnInfo(info, WallNow());
  }
  PublishCampaignProgress(entry);
}

void SessionManager::BuildCampaign(Entry& entry, const CommandRequest& r, CommandResult* result) {
  result->session_id = entry.id;
  // A client's text: its base mission, wind profiles and tables may only be files of the
  // server's own folders, as an inline mission's tables.
  mission::FileAccess access;
  access.allowed_folders.push_back(options_.missions_dir);
  access.allowed_folders.insert(access.allowed_folders.end(), options_.table_dirs.begin(),
                                options_.table_dirs.end());
  const std::string origin = (r.mission_name.empty() ? "campaign" : r.mission_name) + ".yaml";
  StatusOr<std::unique_ptr<CampaignSession>> campaign = CampaignSession::Create(
      entry.id, r.campaign_yaml, origin, options_.missions_dir, access, r.model, runs_.Next());
  if (!campaign.ok()) {
    result->status = campaign.status();
    return;
  }
  entry.created_wall_ns = WallNow();
  entry.campaign = std::move(campaign).value();
  std::string recording_failure;
  if (!options_.data_dir.empty()) {
    if (Status s = entry.campaign->OpenRecording(options_.data_dir, r.campaign_yaml, WallNow());
        !s.ok()) {
      (void)entry.campaign->CloseRecording();
      recording_failure = "campaign '" + entry.id + "' run " +
                          std::to_string(entry.campaign->run_number()) +
                          " is not recorded (its runs go on): " + s.message();
      spdlog::warn("{}", recording_failure);
    }
  }
  PublishCampaignStatus(entry, entry.campaign->status());
  if (!recording_failure.empty() && sink_) {
    sink_->OnEvent(
        CampaignInfoOf(entry),
        entry.campaign->MakeEvent("recording_failed", EventKind::kSessionFault, recording_failure),
        WallNow());
  }
  result->sessions.push_back(CampaignInfoOf(entry));
}

bool SessionManager::ServiceCampaign(Entry& entry, Replies* replies,
                                     std::chrono::steady_clock::time_point slice_end) {
  CampaignSession& c = *entry.campaign;
  const auto now = std::chrono::steady_clock::now();
  for (auto it = entry.pending.begin(); it != entry.pending.end();) {
    const CommandRequest& r = it->request;
    if (r.kind == CommandKind::kDelete) {
      // Cancels the campaign: the run in progress is dropped, runs.csv keeps the finished ones.
      replies->emplace_back(std::move(it->done), ResultOf(OkStatus(), entry.id));
      entry.pending.erase(it);
      DeleteLocked(entry);
      for (Pending& p : entry.pending) {
        replies->emplace_back(
            std::move(p.done),
            ResultOf(NotFoundError("session '" + entry.id + "' was deleted"), entry.id));
      }
      entry.pending.clear();
      return false;
    }
    const SessionStatus before = c.status();
    Status status;
    switch (r.kind) {
      case CommandKind::kStart:
        status = c.Start(now);
        break;
      case CommandKind::kPause:
        status = c.Pause(now);
        break;
      case CommandKind::kResume:
        status = c.Resume(now);
        break;
      case CommandKind::kGet:
        break;
      case CommandKind::kRestore:
        status = Status(StatusCode::kAlreadyExists,
                        "session '" + entry.id +
                            "' exists; RESTORE makes a new session: give another session_id");
        break;
      default:
        status = FailedPreconditionError(
            "session '" + entry.id + "' is a campaign (" +
            std::to_string(c.prepared().campaign.runs) + " runs of mission '" +
            c.prepared().mission_name + "'): it takes START, PAUSE, RESUME, GET and DELETE; " +
            protocol::IdlName(r.kind) + " is for a simulation session");
        break;
    }
    if (c.status() != before) PublishCampaignStatus(entry, before);
    CommandResult result = ResultOf(status, entry.id);
    result.sessions.push_back(CampaignInfoOf(entry));
    replies->emplace_back(std::move(it->done), std::move(result));
    it = entry.pending.erase(it);
  }
  if (!c.wants_slice()) return false;
  std::vector<campaign::RunOutcome> finished;
  const Status written = c.Continue(slice_end, &finished);
  if (sink_ && !finished.empty()) {
    const SessionInfoView info = CampaignInfoOf(entry);
    for (const campaign::RunOutcome& outcome : finished) {
      sink_->OnEvent(info, c.RunFinishedEvent(outcome), WallNow());
    }
  }
  if (!written.ok()) {
    const std::string message =
        "campaign '" + entry.id + "' run " + std::to_string(c.run_number()) +
        ": runs.csv is not written from here on (the runs go on): " + written.message();
    spdlog::warn("{}", message);
    if (sink_) {
      sink_->OnEvent(CampaignInfoOf(entry),
                     c.MakeEvent("recording_failed", EventKind::kSessionFault, message), WallNow());
    }
  }
  if (c.status() != SessionStatus::kRunning) {
    if (Status s = c.CloseRecording(); !s.ok())
      spdlog::warn("campaign '{}': {}", entry.id, s.message());
    PublishCampaignStatus(entry, SessionStatus::kRunning);  // FINISHED
  } else if (!finished.empty()) {
    PublishCampaignProgress(entry);
  }
  return true;  // bulk work: the next slice on a bulk thread
}

Status SessionManager::CheckMissionBounds(const mission::Mission& mission) {
  Status bounds = CheckWireBound(mission.name, 64, "the mission's name");
  for (const mission::Parachute& p : mission.parachutes) {
    if (bounds.ok()) bounds = CheckWireBound(p.name, 32, "parachute name '" + p.name + "'");
  }
  return bounds;
}

void SessionManager::BuildRestored(Entry& entry, const CommandRequest& r, CommandResult* result) {
  namespace fs = std::filesystem;
  result->session_id = entry.id;
  auto fail = [&](const Status& s) { result->status = s; };
  RecordedRun recorded;
  std::string blob;
  if (entry.offer) {
    recorded = entry.offer->recorded;
    blob = entry.offer->checkpoint;
  } else {
    if (options_.data_dir.empty()) {
      return fail(FailedPreconditionError(
          "this server has no data directory (data_dir), so no checkpoint to restore"));
    }
    StatusOr<RecordedRun> found = FindRecordedRun(options_.data_dir, r.restore_run);
    if (!found.ok()) return fail(found.status());
    recorded = std::move(found).value();
    if (r.own_sessions_only && (r.principal.empty() || r.principal != recorded.owner)) {
      return fail(Status(StatusCode::kPermissionDenied,
                         "run " + std::to_string(recorded.run) + " of session '" +
                             recorded.session_id +
                             "' was recorded for another identity; a client in this role may "
                             "RESTORE only the runs of sessions it created (docs/security.md)"));
    }
    const fs::path path = fs::path(recorded.folder) / "checkpoint.txt";
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      return fail(NotFoundError("run " + std::to_string(recorded.run) + " of session '" +
                                recorded.session_id +
                                "' has no checkpoint (CHECKPOINT takes one; so does the "
                                "server's checkpoint_interval_s)"));
    }
    blob.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // The mission: the one the request names, else the run's own file, by its name in the
  // server's mission folder. Either way the checkpoint's fingerprint must be the mission's.
  CommandRequest by_name = r;
  if (r.mission_name.empty() && r.mission_yaml.empty()) {
    by_name.mission_name = fs::path(recorded.mission_file).stem().string();
  }
  StatusOr<std::shared_ptr<const mission::Mission>> mission = LoadMission(by_name);
  if (!mission.ok()) {
    if (r.mission_name.empty() && r.mission_yaml.empty()) {
      return fail(Status(mission.status().code(),
                         "run " + std::to_string(recorded.run) + "'s mission '" +
                             recorded.mission_name + "' (" + recorded.mission_file +
                             "): " + mission.status().message() +
                             "; give the mission with RESTORE (mission_name or mission_yaml)"));
    }
    return fail(mission.status());
  }
  if (Status bounds = CheckMissionBounds(**mission); !bounds.ok()) return fail(bounds);
  SessionSettings settings;
  settings.clock_mode = recorded.clock_mode;
  settings.model = recorded.model;
  settings.time_scale = recorded.time_scale;
  settings.stream_rate_hz = recorded.stream_rate_hz;
  entry.created_wall_ns = WallNow();
  StatusOr<std::unique_ptr<Session>> session =
      Session::Restore(entry.id, std::move(mission).value(), settings, options_.limits,
                       entry.sink.get(), SteadyNow(), &runs_, blob, recorded.run);
  if (!session.ok()) return fail(session.status());
  entry.offer.reset();
  entry.session = std::move(session).value();
  entry.sink->ReportPending();
  entry.session->set_record_lateness(record_lateness_);
  RefreshInfo(entry);
  FillState(entry, result, /*publish=*/false);
  result->sessions.push_back(InfoOf(entry));
}

double SpreadPhase(uint64_t k) {
  // The golden-ratio sequence frac(k / phi): however many sessions start, their phases stay
  // spread over the period (each new one falls in one of the widest gaps; the three-gap
  // theorem), so a burst of STARTs does not make every session due at the same instant.
  constexpr double kInverseGoldenRatio = 0.6180339887498949;
  const double phase = static_cast<double>(k) * kInverseGoldenRatio;
  return phase - std::floor(phase);
}

double SessionManager::NextPhase() {
  return SpreadPhase(phases_given_.fetch_add(1, std::memory_order_relaxed));
}

CommandResult SessionManager::RunQuick(Entry& entry, const CommandRequest& r) {
  CommandResult result;
  result.session_id = entry.id;
  Session& s = *entry.session;
  const int64_t now = SteadyNow();
  Status status;
  bool with_state = true;
  switch (r.kind) {
    case CommandKind::kStart:
      status = s.Start(now, NextPhase());
      with_state = false;
      break;
    case CommandKind::kPause:
      // Cancelling a STEP of a session already PAUSED is all a PAUSE has to do then.
      status = s.status() == SessionStatus::kPaused ? OkStatus() : s.Pause(now);
      break;
    case CommandKind::kResume:
      status = s.Resume(now, NextPhase());
      with_state = false;
      break;
    case CommandKind::kDeploy:
      status = s.Deploy(r.parachute, now);
      break;
    case CommandKind::kDisreef:
      status = s.Disreef(r.parachute, now);
      break;
    case CommandKind::kRelease:
      status = s.Release(r.parachute, now);
      break;
    case CommandKind::kCutBridle:
      status = s.CutBridles(r.parachute, r.bridle_count, now);
      break;
    case CommandKind::kFire:
      status = s.Fire(r.pyro_channel, now);
      break;
    case CommandKind::kSet:
      status = s.Set(r.set_key, r.set_value, now);
      with_state = false;
      break;
    case CommandKind::kReset:
      status = s.Reset(now);
      break;
    case CommandKind::kGet:
      break;
    case CommandKind::kCheckpoint: {
      if (options_.data_dir.empty() || !entry.recorder.is_open()) {
        status = FailedPreconditionError(
            options_.data_dir.empty()
                ? "this server has no data directory (data_dir): a checkpoint has nowhere to go"
                : "session '" + entry.id + "' run " + std::to_string(s.run_number()) +
                      " is not recorded (see its recording_failed event): nowhere to write its "
                      "checkpoint");
        break;
      }
      std::string blob;
      status = s.CheckpointNow(&blob, now);
      if (status.ok()) status = entry.recorder.WriteCheckpoint(blob);
      break;
    }
    case CommandKind::kRestore:
      status = Status(StatusCode::kAlreadyExists, "session '" + entry.id +
                                                      "' exists; RESTORE makes a new session: give "
                                                      "another session_id (or none)");
      break;
    default:
      status = Status(StatusCode::kInternal, std::string("command ") + protocol::IdlName(r.kind) +
                                                 " reached a session's quick path");
      break;
  }
  result.status = status;
  // What a command did to the simulation is on the stream before its reply: the reply then
  // carries that sample. GET and a refused command only read the stream's latest.
  if (with_state) FillState(entry, &result, status.ok() && r.kind != CommandKind::kGet);
  result.sessions.push_back(InfoOf(entry));
  return result;
}

void SessionManager::StartLong(Entry& entry, Pending pending, Replies* replies) {
  const CommandRequest& r = pending.request;
  const int64_t now = SteadyNow();
  StatusOr<LongCommand> command =
      r.kind == CommandKind::kStep
          ? entry.session->BeginStep(r.step_samples, r.step_duration_s, now)
          : entry.session->BeginRunUntil(r.until, now);
  if (!command.ok()) {
    CommandResult result = ResultOf(command.status(), entry.id);
    FillState(entry, &result, /*publish=*/false);
    result.sessions.push_back(InfoOf(entry));
    replies->emplace_back(std::move(pending.done), std::move(result));
    return;
  }
  entry.running = Entry::Running{std::move(command).value(), std::move(pending)};
}

void SessionManager::FinishLong(Entry& entry, const Status& status, Replies* replies,
                                bool publish) {
  CommandResult result = ResultOf(status, entry.id);
  FillState(entry, &result, publish);  // where it stopped, cancelled or faulted too
  result.sessions.push_back(InfoOf(entry));
  replies->emplace_back(std::move(entry.running->pending.done), std::move(result));
  entry.running.reset();
}

void SessionManager::CancelLong(Entry& entry, const std::string& why, Replies* replies) {
  if (!entry.running) return;
  std::ostringstream os;
  os << protocol::IdlName(entry.running->pending.request.kind) << " cancelled by " << why
     << " at sim time " << entry.session->current().time_s << " s";
  FinishLong(entry, Status(StatusCode::kCancelled, os.str()), replies);
}

void SessionManager::DeleteLocked(Entry& entry) {
  {
    std::lock_guard<std::mutex> map_lock(map_mutex_);
    auto it = sessions_.find(entry.id);
    if (it != sessions_.end() && it->second.get() == &entry) sessions_.erase(it);
  }
  entry.deleted = true;
  if (entry.session) EndRun(entry, "deleted");
  entry.recorder.Close();
  if (entry.campaign) {
    if (Status s = entry.campaign->CloseRecording(); !s.ok()) {
      spdlog::warn("campaign '{}': {}", entry.id, s.message());
    }
  }
  ++entry.generation;  // drops its ticks
  if (sink_ && (entry.session || entry.campaign)) sink_->OnDeleted(entry.id, WallNow());
}

void SessionManager::Service(const std::shared_ptr<Entry>& entry) {
  Replies replies;
  bool bulk = false;
  {
    std::lock_guard<std::mutex> lock(entry->mutex);
    bulk = ServiceLocked(*entry, &replies);
  }
  bool more = false;
  {
    std::lock_guard<std::mutex> lock(entry->inbox_mutex);
    entry->depth -= std::min(entry->depth, replies.size());
    more = !entry->inbox.empty();
  }
  {
    std::lock_guard<std::mutex> lock(entry->mutex);
    more = more || !entry->pending.empty() || entry->running.has_value() ||
           (entry->campaign && entry->campaign->wants_slice());
    if (entry->deleted) more = false;
  }
  commands_done_ += replies.size();
  for (auto& [done, result] : replies) done(std::move(result));
  if (more) {
    MarkReady(entry, bulk);
  } else {
    ScheduleTick(entry, bulk);
  }
}

bool SessionManager::ServiceLocked(Entry& entry, Replies* replies) {
  bool bulk = false;
  {
    std::lock_guard<std::mutex> lock(entry.inbox_mutex);
    while (!entry.inbox.empty()) {
      entry.pending.push_back(std::move(entry.inbox.front()));
      entry.inbox.pop_front();
    }
  }
  auto gone = [&](Pending& p) {
    replies->emplace_back(
        std::move(p.done),
        ResultOf(NotFoundError("session '" + entry.id + "' was deleted"), entry.id));
  };
  if (entry.deleted) {
    for (Pending& p : entry.pending) gone(p);
    entry.pending.clear();
    return bulk;
  }
  const auto slice_end = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(options_.slice_wall_s));
  try {
    // A canceller anywhere in the queue cuts the running command and the queued long ones ahead
    // of it short; quick commands ahead of it still run, in order.
    auto canceller = std::find_if(entry.pending.begin(), entry.pending.end(),
                                  [](const Pending& p) { return Cancels(p.request.kind); });
    if (canceller != entry.pending.end() && entry.session) {
      const std::string why = protocol::IdlName(canceller->request.kind);
      CancelLong(entry, why, replies);
      for (auto it = entry.pending.begin(); it != canceller;) {
        if (IsLong(it->request.kind)) {
          CommandResult r = ResultOf(
              Status(StatusCode::kCancelled, std::string(protocol::IdlName(it->request.kind)) +
                                                 " cancelled by " + why + " before it started"),
              entry.id);
          replies->emplace_back(std::move(it->done), std::move(r));
          it = entry.pending.erase(it);
        } else {
          ++it;
        }
      }
    }
    // Quick commands run now; a long one starts when none runs; GET answers between slices.
    for (auto it = entry.pending.begin(); it != entry.pending.end();) {
      const CommandRequest& r = it->request;
      if (r.kind == CommandKind::kCreate || (r.kind == CommandKind::kRestore && !entry.session)) {
        CommandResult result;
        if (entry.session || entry.campaign) {
          result = ResultOf(Status(StatusCode::kAlreadyExists, "session exists"), entry.id);
        } else {
          if (r.kind == CommandKind::kCreate && !r.campaign_yaml.empty()) {
            BuildCampaign(entry, r, &result);
          } else if (r.kind == CommandKind::kCreate) {
            BuildSession(entry, r, &result);
          } else {
            BuildRestored(entry, r, &result);
          }
          if (!result.status.ok()) {
            replies->emplace_back(std::move(it->done), std::move(result));
            entry.pending.erase(it);
            DeleteLocked(entry);
            if (entry.offer) {
              // Still on offer: the operator may RESTORE it with the right mission, or DELETE it.
              std::lock_guard<std::mutex> map_lock(map_mutex_);
              if (!sessions_.count(entry.id)) offers_.emplace(entry.id, std::move(*entry.offer));
              entry.offer.reset();
            }
            for (Pending& p : entry.pending) gone(p);
            entry.pending.clear();
            return bulk;
          }
        }
        replies->emplace_back(std::move(it->done), std::move(result));
        it = entry.pending.erase(it);
        continue;
      }
      if (entry.campaign) break;        // ServiceCampaign serves its commands
      if (!entry.session) return bulk;  // not built yet (cannot happen: CREATE is first)
      if (r.kind == CommandKind::kDelete) {
        CommandResult result;
        result.session_id = entry.id;
        replies->emplace_back(std::move(it->done), std::move(result));
        entry.pending.erase(it);
        DeleteLocked(entry);
        for (Pending& p : entry.pending) gone(p);
        entry.pending.clear();
        return bulk;
      }
      if (IsLong(r.kind)) {
        if (entry.running) break;  // waits its turn; so do the commands behind it
        Pending p = std::move(*it);
        it = entry.pending.erase(it);
        StartLong(entry, std::move(p), replies);
        if (entry.running) break;
        continue;
      }
      if (entry.running && r.kind != CommandKind::kGet && !Cancels(r.kind)) {
        // Quick commands keep their order relative to the long one running.
        break;
      }
      replies->emplace_back(std::move(it->done), RunQuick(entry, r));
      it = entry.pending.erase(it);
    }
    if (entry.campaign) {
      bulk = ServiceCampaign(entry, replies, slice_end);
    } else if (entry.running) {
      StatusOr<bool> done = entry.session->Continue(entry.running->command, slice_end, SteadyNow());
      if (!done.ok()) {
        FinishLong(entry, done.status(), replies);
      } else if (*done) {
        FinishLong(entry, OkStatus(), replies);
      } else {
        bulk = true;  // it used its whole slice and goes on
      }
    } else if (entry.tick_due.exchange(false)) {
      entry.session->Tick(SteadyNow());
      bulk = entry.session->settings().clock_mode == ClockMode::kAsFastAsPossible;
    }
    // The rows of a command are in the files before its reply goes out.
    if (!replies->empty() && entry.session) entry.sink->CommandDone();
    if (entry.pause_for_recording && entry.session) {
      entry.pause_for_recording = false;
      CancelLong(entry, "the recording's failure", replies);
      if (entry.session->status() == SessionStatus::kRunning) {
        (void)entry.session->Pause(SteadyNow());
      }
    }
  } catch (const std::exception& e) {
    // A session that throws is FAULTED with the reason; the server and the others run on.
    const std::string why = std::string("internal error: ") + e.what();
    if (entry.session) entry.session->ForceFault(why, SteadyNow());
    if (entry.campaign && !entry.deleted) {
      const SessionStatus before = entry.campaign->status();
      entry.campaign->ForceFault(why);
      PublishCampaignStatus(entry, before);
    }
    // Its state is not published once more for the reply: the sink may be what threw.
    if (entry.running) {
      FinishLong(entry, Status(StatusCode::kInternal, why), replies, /*publish=*/false);
    }
    for (Pending& p : entry.pending) {
      replies->emplace_back(std::move(p.done),
                            ResultOf(Status(StatusCode::kInternal, why), entry.id));
    }
    entry.pending.clear();
  }
  RefreshInfo(entry);
  return bulk;
}

void SessionManager::ScheduleTick(const std::shared_ptr<Entry>& entry, bool bulk) {
  std::optional<int64_t> due;
  {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->deleted || !entry->session) return;
    due = entry->session->NextDue();
  }
  if (!due) return;
  std::lock_guard<std::mutex> lock(schedule_mutex_);
  entry->bulk = bulk && bulk_lane_;
  const uint64_t generation = ++entry->generation;
  // A waiting worker sleeps until the earliest due time it saw, or until there is work if there
  // was none: only a new earliest one makes it look again. (Waking one for every tick, 25,000 a
  // second with 500 sessions at 50 Hz, woke the other worker to find nothing due.)
  const bool earliest = schedule_.empty() || *due < schedule_.top().steady_ns;
  schedule_.push(Due{*due, generation, entry});
  if (earliest) schedule_cv_.notify_one();
}

void SessionManager::StartScheduler() {
  if (sink_) {
    std::vector<SessionInfoView> offered;
    {
      std::lock_guard<std::mutex> lock(map_mutex_);
      for (const auto& [id, offer] : offers_) offered.push_back(InfoOf(offer));
    }
    for (const SessionInfoView& info : offered) sink_->OnInfo(info, WallNow());
  }
  std::lock_guard<std::mutex> lock(schedule_mutex_);
  if (!workers_.empty() || stopped_) return;
  stopping_ = false;
  for (int i = 0; i < std::max(1, options_.worker_threads); ++i) {
    workers_.emplace_back([this] { WorkerLoop(); });
  }
  if (options_.partition_while_bulk && options_.bulk_threads > 0 && !partition_) {
    // The CPUs of the thread that starts the scheduler (the server's main thread), before any
    // thread is moved.
    partition_ =
        std::make_unique<WhileBulkCpuPartition>(ThisThreadsCpus(), options_.bulk_spare_cpu);
    if (!partition_->usable()) {
      // Said at info: while_bulk is the server's default, and one CPU is no fault.
      spdlog::info("{}", partition_->why_not());
      partition_.reset();
    } else {
      spdlog::info(
          "cpu_partition while_bulk: while bulk work runs on at most {} session(s) and the "
          "other threads need less than {} of a CPU, the bulk threads on CPU {} and every other "
          "thread on CPU {}",
          partition_->bulk_cpus().size(), kSplitBelowCpus, fmt::join(partition_->bulk_cpus(), ","),
          partition_->interactive_cpu());
    }
  }
  for (int i = 0; i < std::max(0, options_.bulk_threads); ++i) {
    bulk_workers_.emplace_back([this] { BulkWorkerLoop(); });
  }
  bulk_lane_ = !bulk_workers_.empty();
}

void SessionManager::Stop() {
  stopped_ = true;
  {
    std::lock_guard<std::mutex> lock(schedule_mutex_);
    stopping_ = true;
    bulk_lane_ = false;
    schedule_cv_.notify_all();
    bulk_cv_.notify_all();
  }
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  for (std::thread& t : bulk_workers_) t.join();
  bulk_workers_.clear();
  std::deque<std::function<void()>> deferred;
  {
    std::lock_guard<std::mutex> lock(schedule_mutex_);
    deferred.swap(deferred_);
  }
  for (std::function<void()>& task : deferred) task();  // their replies are owed
  for (const std::shared_ptr<Entry>& entry : Entries()) {
    Replies replies;
    {
      std::lock_guard<std::mutex> lock(entry->mutex);
      if (entry->session) CancelLong(*entry, "the server's shutdown", &replies);
      {
        std::lock_guard<std::mutex> inbox_lock(entry->inbox_mutex);
        for (Pending& p : entry->inbox) entry->pending.push_back(std::move(p));
        entry->inbox.clear();
        entry->depth = 0;
      }
      for (Pending& p : entry->pending) {
        replies.emplace_back(
            std::move(p.done),
            ResultOf(Status(StatusCode::kUnavailable, "the server is stopping"), entry->id));
      }
      entry->pending.clear();
      entry->recorder.Close();
      if (entry->campaign) {
        // Cancelled: the rows of the runs finished are in runs.csv, the others are not.
        if (Status s = entry->campaign->CloseRecording(); !s.ok()) {
          spdlog::warn("campaign '{}': {}", entry->id, s.message());
        }
      }
    }
    for (auto& [done, result] : replies) done(std::move(result));
  }
}

void SessionManager::ServeFront(std::deque<std::shared_ptr<Entry>>& lane,
                                std::unique_lock<std::mutex>& lock) {
  std::shared_ptr<Entry> entry = std::move(lane.front());
  lane.pop_front();
  entry->queued = false;
  lock.unlock();
  Service(entry);
  lock.lock();
}

void SessionManager::IdleUnlocked(std::unique_lock<std::mutex>& lock, int64_t wait_ns) {
  if (!sink_) return;
  lock.unlock();
  sink_->OnIdle(wait_ns);
  lock.lock();
}

void SessionManager::WorkerLoop() {
  pthread_setname_np(pthread_self(), "parasim-worker");
  std::unique_lock<std::mutex> lock(schedule_mutex_);
  bool idle_reported = false;  // OnIdle told since the last session served
  while (!stopping_) {
    if (!deferred_.empty()) {
      std::function<void()> task = std::move(deferred_.front());
      deferred_.pop_front();
      lock.unlock();
      task();
      lock.lock();
      continue;
    }
    if (!ready_.empty()) {
      idle_reported = false;
      ServeFront(ready_, lock);
      continue;
    }
    if (schedule_.empty()) {
      IdleUnlocked(lock, -1);
      if (!ready_.empty() || !schedule_.empty() || !deferred_.empty() || stopping_) continue;
      schedule_cv_.wait(lock);
      continue;
    }
    const int64_t now = SteadyNow();
    const Due top = schedule_.top();
    if (top.steady_ns > now) {
      if (!idle_reported) {
        // Once per wait, not per spurious wake-up; then look again (time passed).
        idle_reported = true;
        IdleUnlocked(lock, top.steady_ns - now);
        continue;
      }
      schedule_cv_.wait_for(lock, std::chrono::nanoseconds(top.steady_ns - now));
      continue;
    }
    idle_reported = false;
    schedule_.pop();
    std::shared_ptr<Entry> entry = top.entry.lock();
    if (!entry || top.generation != entry->generation.load()) continue;  // stale
    entry->tick_due = true;
    if (!entry->queued) {
      entry->queued = true;
      if (entry->bulk) {
        bulk_ready_.push_back(entry);
        bulk_cv_.notify_one();
      } else {
        ready_.push_back(entry);
      }
    }
  }
}

void SessionManager::SetUpBulkThread() {
  // Said once for all the bulk threads, which meet the same conditions.
  auto warn = [this](const std::string& message) {
    std::lock_guard<std::mutex> lock(bulk_warnings_mutex_);
    if (bulk_warnings_.insert(message).second) spdlog::warn("bulk threads: {}", message);
  };
  // A name for top -H, perf and /proc/<pid>/task/*/comm (at most 15 characters).
  pthread_setname_np(pthread_self(), "parasim-bulk");
  if (partition_) {
    if (const std::string error = partition_->AddThisBulkThread(); !error.empty()) {
      warn(
          fmt::format("cannot run on CPUs {}: {}", fmt::join(partition_->bulk_cpus(), ","), error));
    }
  } else if (!options_.bulk_cpus.empty()) {
    if (const std::string error = PinThisThread(options_.bulk_cpus); !error.empty()) {
      warn(fmt::format("cannot run on CPUs {}: {}", fmt::join(options_.bulk_cpus, ","), error));
    }
  } else if (options_.bulk_spare_cpu) {
    const std::vector<int> allowed = ThisThreadsCpus();
    const std::vector<int> bulk = CpusSparingTheLowest(allowed);
    if (bulk.size() == allowed.size()) {
      warn(fmt::format("bulk_spare_cpu needs two or more CPUs, this process has {}",
                       allowed.size()));
    } else if (const std::string error = PinThisThread(bulk); !error.empty()) {
      warn(fmt::format("cannot keep off CPU {}: {}", allowed.front(), error));
    }
  }
  // Lower priority for this thread only (Linux: a policy and a nice value are per thread). A
  // server started with a real-time policy (e.g. chrt -r, for its interactive threads and Fast
  // DDS', which inherit it) leaves bulk work under a normal one either way: a real-time bulk
  // thread would hold its core against every interactive thread of its priority.
  if (options_.bulk_policy == BulkPolicy::kIdle) {
    sched_param idle{};  // SCHED_IDLE has no priority: 0; it replaces a real-time policy too
    if (const int rc = pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle); rc != 0) {
      warn(fmt::format("cannot take the idle scheduling policy: {}", std::strerror(rc)));
    }
    return;
  }
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) == 0 && policy != SCHED_OTHER &&
      policy != SCHED_BATCH && policy != SCHED_IDLE) {
    param.sched_priority = 0;
    if (pthread_setschedparam(pthread_self(), SCHED_OTHER, &param) != 0) {
      warn("cannot leave the real-time scheduling policy");
    }
  }
  // Raising a nice value needs no privilege. If it fails the thread runs at the workers'
  // priority, which is correct, only slower for interactive work.
  errno = 0;
  const int nice_now = getpriority(PRIO_PROCESS, 0);
  if (errno == 0 && options_.bulk_nice > nice_now &&
      setpriority(PRIO_PROCESS, 0, std::min(19, options_.bulk_nice)) != 0) {
    warn(fmt::format("cannot lower their priority to nice {}: {}", options_.bulk_nice,
                     std::strerror(errno)));
  }
}

void SessionManager::BulkWorkerLoop() {
  SetUpBulkThread();
  std::unique_lock<std::mutex> lock(schedule_mutex_);
  // Tells the partition (if any) whether bulk work runs, with schedule_mutex_ released: it may
  // move every other thread of the process. On the real monotonic clock, not SteadyNow()'s
  // (which tests may replace): its windows are divided into real CPU time.
  auto update_partition = [this, &lock] {
    // The sessions with bulk work: in a slice, or queued (a session in a slice may be queued
    // again already, for its next one).
    int bulk_jobs = static_cast<int>(bulk_in_slice_.size());
    for (const std::shared_ptr<Entry>& entry : bulk_ready_) {
      bulk_jobs += std::find(bulk_in_slice_.begin(), bulk_in_slice_.end(), entry.get()) ==
                   bulk_in_slice_.end();
    }
    lock.unlock();
    partition_->Update(bulk_jobs, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                      std::chrono::steady_clock::now().time_since_epoch())
                                      .count());
    lock.lock();
  };
  while (!stopping_) {
    if (bulk_ready_.empty()) {
      IdleUnlocked(lock, -1);
      if (!bulk_ready_.empty() || stopping_) continue;
      if (partition_) {
        update_partition();
        if (!bulk_ready_.empty() || stopping_) continue;
        if (partition_->split()) {
          // To end the split once the bulk work has ended (WhileBulkCpuPartition::kHold_ns).
          bulk_cv_.wait_for(lock, std::chrono::nanoseconds(WhileBulkCpuPartition::kHold_ns));
          continue;
        }
      }
      bulk_cv_.wait(lock);
      continue;
    }
    if (partition_) {
      update_partition();
      if (bulk_ready_.empty() || stopping_) continue;
    }
    const Entry* serving = bulk_ready_.front().get();
    bulk_in_slice_.push_back(serving);
    ServeFront(bulk_ready_, lock);
    bulk_in_slice_.erase(std::find(bulk_in_slice_.begin(), bulk_in_slice_.end(), serving));
  }
}

ManagerHealth SessionManager::Health() {
  ManagerHealth h;
  std::vector<double> lateness;
  // The most recent samples of each session: a second or so of a 50 Hz stream.
  constexpr size_t kRecentPerSession = 64;
  for (const std::shared_ptr<Entry>& entry : Entries()) {
    ++h.sessions;
    std::lock_guard<std::mutex> lock(entry->mutex);  // then the inbox: the lock order
    {
      std::lock_guard<std::mutex> inbox_lock(entry->inbox_mutex);
      h.queued_commands += entry->depth;
      h.deepest_queue = std::max(h.deepest_queue, entry->depth);
    }
    if (!entry->session) continue;
    const std::deque<double>& l = entry->session->lateness_s();
    lateness.insert(lateness.end(),
                    l.end() - static_cast<std::ptrdiff_t>(std::min(l.size(), kRecentPerSession)),
                    l.end());
  }
  h.commands_done = commands_done_;
  h.commands_refused = commands_refused_;
  if (!lateness.empty()) {
    h.lateness_max_s = *std::max_element(lateness.begin(), lateness.end());
    h.lateness_p99_s = Percentile(lateness, 0.99);
    h.lateness_p50_s = Percentile(lateness, 0.50);
  }
  return h;
}

void SessionManager::ClearLateness() {
  for (const auto& entry : Entries()) {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->session) entry->session->clear_lateness();
  }
}

std::vector<double> SessionManager::CollectLateness() {
  std::vector<double> out;
  for (const auto& entry : Entries()) {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->session) {
      const auto& l = entry->session->lateness_s();
      out.insert(out.end(), l.begin(), l.end());
    }
  }
  return out;
}

}  // namespace parasim::session
