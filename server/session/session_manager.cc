#include "session/session_manager.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>

#include <spdlog/spdlog.h>

#include "common/error.h"
#include "mission/mission_loader.h"
#include "transport/key_expr.h"

namespace parasim::session {

struct SessionManager::Entry {
  std::mutex mutex;
  std::unique_ptr<Session> session;
  Recorder recorder;
  int recorded_run = 0;
  std::unique_ptr<EntrySink> sink;
  std::atomic<uint64_t> generation{0};
  bool deleted = false;
};

// Fans a session's output out to its recording and to the manager's sink.
class SessionManager::EntrySink : public SessionSink {
 public:
  EntrySink(SessionManager* manager, Entry* entry) : manager_(manager), entry_(entry) {}

  void OnState(const Session& session, const sim::Sample& sample, uint64_t seq,
               int64_t wall_time_ns) override {
    if (manager_->sink_) {
      manager_->sink_->OnState(session.id(), session.parachute_names(), sample, seq, wall_time_ns);
    }
  }
  void OnEvent(const Session& session, const SessionEvent& event, int64_t wall_time_ns) override {
    Recording(session);
    Recorded(entry_->recorder.WriteEvent(event, wall_time_ns), session);
    if (manager_->sink_) manager_->sink_->OnEvent(InfoOf(session), event, wall_time_ns);
    ReportRecordingFailure(wall_time_ns);
  }
  void OnInfo(const Session& session, int64_t wall_time_ns) override {
    Recording(session);
    if (manager_->sink_) manager_->sink_->OnInfo(InfoOf(session), wall_time_ns);
    ReportRecordingFailure(wall_time_ns);
  }
  void OnSample(const Session& session, const sim::Sample& sample) override {
    Recording(session);
    Recorded(entry_->recorder.WriteSample(sample), session);
    if (!failure_.empty()) ReportRecordingFailure(manager_->Now());
  }
  /// A command has run: its rows are flushed (a lockstep or paused session may write nothing more
  /// for a long time, and a row must not wait in a buffer for that).
  void CommandDone(int64_t wall_time_ns) {
    if (entry_->session) Recorded(entry_->recorder.Flush(), *entry_->session);
    ReportRecordingFailure(wall_time_ns);
  }
  /// Reports a failure found while Session::Create was building the session (there was no
  /// session to report through yet); the manager calls it once the entry holds the session.
  void ReportPending(int64_t wall_time_ns) { ReportRecordingFailure(wall_time_ns); }

 private:
  // Opens the recording of the session's current run on its first output.
  void Recording(const Session& session) {
    if (manager_->options_.data_dir.empty() || entry_->recorded_run == session.run_number()) {
      return;
    }
    entry_->recorded_run = session.run_number();
    Recorded(entry_->recorder.Open(manager_->options_.data_dir, session, session.run_number(),
                                   manager_->Now()),
             session);
  }

  // A recording that cannot be opened or written is closed, logged and reported once on the
  // session's event stream; the session keeps running, unrecorded until its next run (RESET)
  // tries again. It never stops the session or the server.
  void Recorded(const Status& s, const Session& session) {
    if (s.ok()) return;
    entry_->recorder.Close();
    failure_ = "session '" + session.id() + "' run " + std::to_string(session.run_number()) +
               " is not recorded from here on (the session keeps running): " + s.message();
    spdlog::warn("{}", failure_);
  }

  // After the callback has passed on its own output, so that event numbers stay in order.
  void ReportRecordingFailure(int64_t wall_time_ns) {
    if (failure_.empty() || !entry_->session) return;
    const std::string message = std::move(failure_);
    failure_.clear();
    entry_->session->Report("recording_failed", EventKind::kFault, message, wall_time_ns);
  }

  std::string failure_;  ///< not yet reported
  SessionManager* manager_;
  Entry* entry_;
};

SessionManager::SessionManager(ManagerOptions options, ManagerSink* sink)
    : options_(std::move(options)), sink_(sink) {}

SessionManager::~SessionManager() { Stop(); }

int64_t SessionManager::Now() const {
  if (options_.clock) return options_.clock();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

SessionInfoView SessionManager::InfoOf(const Session& session) {
  SessionInfoView v;
  v.session_id = session.id();
  v.seq = session.info_seq();
  v.sim_time_s = session.current().time_s;
  v.mission_name = session.mission().name;
  v.model = session.settings().model;
  v.clock_mode = session.settings().clock_mode;
  v.time_scale = session.settings().time_scale;
  v.status = session.status();
  v.fault_reason = session.fault_reason();
  v.stream_rate_hz = session.settings().stream_rate_hz;
  v.created_wall_time_ns = session.created_wall_time_ns();
  return v;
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

std::vector<SessionInfoView> SessionManager::List() const {
  std::vector<std::shared_ptr<Entry>> entries;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    for (const auto& [id, entry] : sessions_) entries.push_back(entry);
  }
  std::vector<SessionInfoView> out;
  for (const auto& entry : entries) {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (!entry->deleted && entry->session) out.push_back(InfoOf(*entry->session));
  }
  return out;
}

CommandResult SessionManager::Create(const CommandRequest& r) {
  CommandResult result;
  std::string id = r.session_id;
  if (!id.empty()) {
    if (Status s = transport::ValidateChunk(id, "session id"); !s.ok()) {
      result.status = s;
      return result;
    }
  }
  // The mission: inline text or a file of the server's mission folder.
  std::shared_ptr<const mission::Mission> mission;
  try {
    if (!r.mission_yaml.empty()) {
      if (r.mission_yaml.size() > options_.max_mission_yaml_bytes) {
        result.status = InvalidArgumentError(
            "mission_yaml is " + std::to_string(r.mission_yaml.size()) + " bytes; allowed: up to " +
            std::to_string(options_.max_mission_yaml_bytes));
        return result;
      }
      const std::string origin = (r.mission_name.empty() ? "inline" : r.mission_name) + ".yaml";
      // A client's text: its tables may only be files of the server's own folders.
      mission::FileAccess access;
      access.allowed_folders.push_back(options_.missions_dir);
      access.allowed_folders.insert(access.allowed_folders.end(), options_.table_dirs.begin(),
                                    options_.table_dirs.end());
      mission = std::make_shared<const mission::Mission>(
          mission::LoadMissionFromString(r.mission_yaml, origin, options_.missions_dir, access));
    } else {
      if (r.mission_name.empty()) {
        result.status = InvalidArgumentError("CREATE needs mission_name or mission_yaml");
        return result;
      }
      if (Status s = transport::ValidateChunk(r.mission_name, "mission name"); !s.ok()) {
        result.status = s;
        return result;
      }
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
        result.status = NotFoundError("no mission '" + r.mission_name + "' in the server's " +
                                      "mission folder; known: " + (known.empty() ? "none" : known));
        return result;
      }
      mission = std::make_shared<const mission::Mission>(mission::LoadMission(path.string()));
    }
  } catch (const InputError& e) {
    result.status = InvalidArgumentError(std::string("bad mission: ") + e.what());
    return result;
  }

  SessionSettings settings;
  settings.clock_mode = r.clock_mode;
  settings.model = r.model.empty() ? "sm1" : r.model;
  settings.time_scale = r.time_scale == 0 ? 1.0 : r.time_scale;
  settings.stream_rate_hz =
      r.stream_rate_hz == 0 ? options_.default_stream_rate_hz : r.stream_rate_hz;
  auto entry = std::make_shared<Entry>();
  entry->sink = std::make_unique<EntrySink>(this, entry.get());
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    if (id.empty()) {
      while (sessions_.count("s" + std::to_string(next_auto_id_))) ++next_auto_id_;
      id = "s" + std::to_string(next_auto_id_++);
    }
    if (sessions_.count(id)) {
      result.status = Status(StatusCode::kAlreadyExists, "session '" + id + "' exists already");
      return result;
    }
    if (sessions_.size() >= options_.max_sessions) {
      result.status =
          Status(StatusCode::kResourceExhausted, "the server holds its maximum of " +
                                                     std::to_string(options_.max_sessions) +
                                                     " sessions; DELETE one first");
      return result;
    }
    sessions_[id] = entry;  // reserved; built below without holding the map lock
  }
  std::lock_guard<std::mutex> lock(entry->mutex);
  StatusOr<std::unique_ptr<Session>> session =
      Session::Create(id, mission, settings, options_.limits, entry->sink.get(), Now());
  if (!session.ok()) {
    std::lock_guard<std::mutex> map_lock(map_mutex_);
    sessions_.erase(id);
    result.status = session.status();
    return result;
  }
  entry->session = std::move(session).value();
  entry->sink->ReportPending(Now());
  entry->session->set_record_lateness(record_lateness_);
  result.session_id = id;
  result.state = entry->session->current();
  result.state_seq = entry->session->state_seq();
  result.parachute_names = entry->session->parachute_names();
  result.sessions.push_back(InfoOf(*entry->session));
  return result;
}

CommandResult SessionManager::Execute(const CommandRequest& r) {
  if (r.kind == CommandKind::kCreate) return Create(r);
  CommandResult result;
  if (r.kind == CommandKind::kList) {
    result.sessions = List();
    return result;
  }
  result.session_id = r.session_id;
  std::shared_ptr<Entry> entry = Find(r.session_id);
  if (!entry) {
    result.status =
        NotFoundError("no session '" + r.session_id + "' on this server (LIST shows them)");
    return result;
  }
  if (r.kind == CommandKind::kDelete) {
    {
      std::lock_guard<std::mutex> map_lock(map_mutex_);
      sessions_.erase(r.session_id);
    }
    std::lock_guard<std::mutex> lock(entry->mutex);
    entry->deleted = true;
    entry->recorder.Close();
    if (sink_) sink_->OnDeleted(r.session_id, Now());
    return result;
  }
  {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->deleted || !entry->session) {
      result.status = NotFoundError("session '" + r.session_id + "' was deleted");
      return result;
    }
    Session& s = *entry->session;
    const int64_t now = Now();
    Status status;
    bool with_state = true;
    switch (r.kind) {
      case CommandKind::kStart:
        status = s.Start(now);
        with_state = false;
        break;
      case CommandKind::kPause:
        status = s.Pause(now);
        break;
      case CommandKind::kResume:
        status = s.Resume(now);
        with_state = false;
        break;
      case CommandKind::kStep:
        status = s.Step(r.step_samples, r.step_duration_s, now);
        break;
      case CommandKind::kRunUntil:
        status = s.RunUntil(r.until, now);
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
      case CommandKind::kSet:
        status = s.Set(r.set_key, r.set_value, now);
        with_state = false;
        break;
      case CommandKind::kReset:
        status = s.Reset(now);
        break;
      case CommandKind::kGet:
        break;
      default:
        status = InvalidArgumentError("unknown command kind");
        break;
    }
    result.status = status;
    entry->sink->CommandDone(now);  // its rows are in the files when the client gets the reply
    if (with_state) {
      result.state = s.current();
      result.state_seq = s.state_seq();
      result.parachute_names = s.parachute_names();
    }
    result.sessions.push_back(InfoOf(s));
  }
  Reschedule(entry);
  return result;
}

void SessionManager::Reschedule(const std::shared_ptr<Entry>& entry) {
  std::optional<int64_t> due;
  {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->deleted || !entry->session) return;
    due = entry->session->NextDue();
  }
  if (!due) return;
  std::lock_guard<std::mutex> lock(schedule_mutex_);
  const uint64_t generation = ++entry->generation;
  schedule_.push(Due{*due, generation, entry});
  schedule_cv_.notify_one();
}

void SessionManager::StartScheduler() {
  std::lock_guard<std::mutex> lock(schedule_mutex_);
  if (!workers_.empty()) return;
  stopping_ = false;
  for (int i = 0; i < std::max(1, options_.worker_threads); ++i) {
    workers_.emplace_back([this] { WorkerLoop(); });
  }
}

void SessionManager::Stop() {
  {
    std::lock_guard<std::mutex> lock(schedule_mutex_);
    stopping_ = true;
    schedule_cv_.notify_all();
  }
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  std::lock_guard<std::mutex> lock(map_mutex_);
  for (auto& [id, entry] : sessions_) {
    std::lock_guard<std::mutex> entry_lock(entry->mutex);
    entry->recorder.Close();
  }
}

void SessionManager::WorkerLoop() {
  std::unique_lock<std::mutex> lock(schedule_mutex_);
  while (!stopping_) {
    if (schedule_.empty()) {
      schedule_cv_.wait(lock);
      continue;
    }
    const int64_t now = Now();
    const Due top = schedule_.top();
    if (top.wall_ns > now) {
      schedule_cv_.wait_for(lock, std::chrono::nanoseconds(top.wall_ns - now));
      continue;
    }
    schedule_.pop();
    std::shared_ptr<Entry> entry = top.entry.lock();
    if (!entry || top.generation != entry->generation.load()) continue;  // stale
    lock.unlock();
    std::optional<int64_t> next;
    {
      std::lock_guard<std::mutex> entry_lock(entry->mutex);
      if (!entry->deleted && entry->session) {
        // Tick never throws out of a session: a failing simulation faults its session only.
        try {
          next = entry->session->Tick(Now());
        } catch (const std::exception&) {
          next = std::nullopt;
        }
      }
    }
    lock.lock();
    if (next && top.generation == entry->generation.load()) {
      const uint64_t generation = ++entry->generation;
      schedule_.push(Due{*next, generation, entry});
    }
  }
}

void SessionManager::ClearLateness() {
  std::vector<std::shared_ptr<Entry>> entries;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    for (const auto& [id, entry] : sessions_) entries.push_back(entry);
  }
  for (const auto& entry : entries) {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->session) entry->session->clear_lateness();
  }
}

std::vector<double> SessionManager::CollectLateness() {
  std::vector<std::shared_ptr<Entry>> entries;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    for (const auto& [id, entry] : sessions_) entries.push_back(entry);
  }
  std::vector<double> out;
  for (const auto& entry : entries) {
    std::lock_guard<std::mutex> lock(entry->mutex);
    if (entry->session) {
      const auto& l = entry->session->lateness_s();
      out.insert(out.end(), l.begin(), l.end());
    }
  }
  return out;
}

}  // namespace parasim::session
