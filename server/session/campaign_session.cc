#include "session/campaign_session.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "common/error.h"
#include "common/number_format.h"
#include "common/wire_bound.h"
#include "session/recorder.h"

namespace parasim::session {
namespace {

namespace fs = std::filesystem;

std::string Number(double v) {
  if (!std::isfinite(v)) return "nan";
  char text[kShortestDoubleRoom];
  return std::string(text, FormatShortest(text, v));
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

void RunningMoments::Add(double x, double y) {
  ++count;
  const double n = static_cast<double>(count);
  const double dx = x - mean_x, dy = y - mean_y;
  mean_x += dx / n;
  mean_y += dy / n;
  m2_x += dx * (x - mean_x);
  m2_y += dy * (y - mean_y);
  c_xy += dx * (y - mean_y);
}

double RunningMoments::SigmaX() const {
  return count > 1 ? std::sqrt(m2_x / static_cast<double>(count - 1)) : 0.0;
}
double RunningMoments::SigmaY() const {
  return count > 1 ? std::sqrt(m2_y / static_cast<double>(count - 1)) : 0.0;
}

StatusOr<std::unique_ptr<CampaignSession>> CampaignSession::Create(
    std::string id, const std::string& text, const std::string& origin,
    const std::string& missions_dir, const mission::FileAccess& access, const std::string& model,
    uint32_t run_number) {
  try {
    campaign::PreparedCampaign prepared = campaign::PrepareCampaign(
        campaign::ParseCampaign(text, origin, missions_dir, access), model, access);
    if (Status s = CheckWireBound(prepared.mission_name, 64, "the mission's name"); !s.ok()) {
      return s;
    }
    return std::unique_ptr<CampaignSession>(
        new CampaignSession(std::move(id), std::move(prepared), run_number));
  } catch (const InputError& e) {
    return InvalidArgumentError(std::string("bad campaign: ") + e.what());
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(std::string("bad campaign: ") + origin + ": " + e.what());
  }
}

CampaignSession::CampaignSession(std::string id, campaign::PreparedCampaign prepared,
                                 uint32_t run_number)
    : id_(std::move(id)), prepared_(std::move(prepared)), run_number_(run_number) {}

CampaignSession::~CampaignSession() { (void)CloseRecording(); }

Status CampaignSession::OpenRecording(const std::string& data_dir, const std::string& text,
                                      int64_t wall_time_ns) {
  StatusOr<std::string> folder = MakeRunFolder(data_dir, id_, run_number_, wall_time_ns);
  if (!folder.ok()) return folder.status();
  folder_ = *folder;
  const fs::path path(folder_);
  auto failed = [&](const char* file) {
    return InternalError(std::string("cannot write ") + (path / file).string() + ": " +
                         std::strerror(errno));
  };
  std::FILE* copy = std::fopen((path / "campaign.yaml").c_str(), "wx");
  if (!copy) return failed("campaign.yaml");
  const bool copied = std::fwrite(text.data(), 1, text.size(), copy) == text.size();
  if (std::fclose(copy) != 0 || !copied) return failed("campaign.yaml");
  rows_ = std::fopen((path / "runs.csv").c_str(), "wx");
  if (!rows_) return failed("runs.csv");
  const std::string header = campaign::HeaderOf(prepared_.campaign, prepared_.columns) + "\n";
  if (std::fputs(header.c_str(), rows_) < 0 || std::fflush(rows_) != 0) {
    rows_failed_ = true;
    return failed("runs.csv");
  }
  return OkStatus();
}

Status CampaignSession::CloseRecording() {
  if (!rows_) return OkStatus();
  const bool failed = std::fflush(rows_) != 0 || rows_failed_;
  const int closed = std::fclose(rows_);
  rows_ = nullptr;
  if (failed || closed != 0) {
    return InternalError("cannot write " + (fs::path(folder_) / "runs.csv").string());
  }
  return OkStatus();
}

Status CampaignSession::Start(std::chrono::steady_clock::time_point now) {
  if (status_ != SessionStatus::kCreated) {
    return FailedPreconditionError("campaign '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; START needs CREATED");
  }
  status_ = SessionStatus::kRunning;
  running_since_ = now;
  return OkStatus();
}

Status CampaignSession::Pause(std::chrono::steady_clock::time_point now) {
  if (status_ != SessionStatus::kRunning) {
    return FailedPreconditionError("campaign '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; PAUSE needs RUNNING");
  }
  status_ = SessionStatus::kPaused;
  elapsed_ += now - running_since_;
  return OkStatus();
}

Status CampaignSession::Resume(std::chrono::steady_clock::time_point now) {
  if (status_ != SessionStatus::kPaused) {
    return FailedPreconditionError("campaign '" + id_ + "' is " + SessionStatusName(status_) +
                                   "; RESUME needs PAUSED");
  }
  status_ = SessionStatus::kRunning;
  running_since_ = now;
  return OkStatus();
}

void CampaignSession::ForceFault(const std::string& why) {
  status_ = SessionStatus::kFaulted;
  fault_reason_ = why;
  current_.reset();
}

void CampaignSession::Accumulate(const campaign::RunOutcome& r) {
  ++runs_done_;
  if (r.status != "ok") ++runs_not_ok_;
  const std::vector<double>& o = r.outcomes;
  const double north = o[campaign::kGroundNorthColumn], east = o[campaign::kGroundEastColumn];
  if (std::isfinite(north) && std::isfinite(east)) {
    landing_.Add(north, east);
    touchdown_.Add(o[campaign::kTouchdownAirspeedColumn], o[campaign::kTouchdownVDownColumn]);
  }
}

Status CampaignSession::Continue(std::chrono::steady_clock::time_point deadline,
                                 std::vector<campaign::RunOutcome>* finished) {
  Status written;
  const long runs = prepared_.campaign.runs;
  while (status_ == SessionStatus::kRunning) {
    if (!current_) {
      if (next_run_ >= runs) {
        elapsed_ += std::chrono::steady_clock::now() - running_since_;
        status_ = SessionStatus::kFinished;
        break;
      }
      current_ = std::make_unique<campaign::CampaignRun>(prepared_, next_run_++);
    }
    if (!current_->Continue(deadline)) break;  // the slice is used up: the run goes on later
    const campaign::RunOutcome& outcome = current_->outcome();
    Accumulate(outcome);
    if (rows_ && !rows_failed_) {
      const std::string row = campaign::RowOf(prepared_.campaign, outcome);
      // Flushed row by row: runs end a few times a second at most per session, and a row
      // written out survives the server's kill.
      if (std::fputs(row.c_str(), rows_) < 0 || std::fflush(rows_) != 0) {
        rows_failed_ = true;
        written = InternalError("cannot write " + (fs::path(folder_) / "runs.csv").string() + ": " +
                                std::strerror(errno));
      }
    }
    finished->push_back(outcome);
    current_.reset();
    if (std::chrono::steady_clock::now() >= deadline) break;
  }
  return written;
}

SessionEvent CampaignSession::RunFinishedEvent(const campaign::RunOutcome& r) {
  const std::vector<double>& o = r.outcomes;
  double riser_force_N = std::nan("");
  for (std::size_t p = 0; p < prepared_.columns.parachutes.size(); ++p) {
    const double f = o[campaign::kFirstParachuteColumn + 2 * p];
    if (std::isfinite(f) && !(riser_force_N >= f)) riser_force_N = f;
  }
  SessionEvent e;
  e.run = run_number_;
  e.seq = ++event_seq_;
  e.name = "run_" + std::to_string(r.run);
  e.kind = EventKind::kRunFinished;
  e.sim_time_s = o[campaign::kGroundTimeColumn];
  e.altitude_m = std::nan("");
  e.airspeed_m_s = o[campaign::kTouchdownAirspeedColumn];
  e.load_factor_g = o[campaign::kPeakLoadFactorColumn];
  e.riser_force_N = riser_force_N;
  // Machine-readable: key=value pairs, the status (free text) last.
  std::string m = "run=" + std::to_string(r.run) +
                  " ground_north_m=" + Number(o[campaign::kGroundNorthColumn]) +
                  " ground_east_m=" + Number(o[campaign::kGroundEastColumn]) +
                  " touchdown_v_down_m_s=" + Number(o[campaign::kTouchdownVDownColumn]) +
                  " anomalies=" + std::to_string(r.anomalies) + " status=" + r.status;
  if (m.size() > 256) m.resize(256);  // the wire's bound (Event.message)
  e.message = std::move(m);
  return e;
}

SessionEvent CampaignSession::MakeEvent(const std::string& name, EventKind kind,
                                        const std::string& message) {
  SessionEvent e;
  e.run = run_number_;
  e.seq = ++event_seq_;
  e.name = name;
  e.kind = kind;
  e.message = message.size() > 256 ? message.substr(0, 256) : message;
  return e;
}

SessionEvent CampaignSession::StatusEvent(SessionStatus before) {
  SessionEvent e;
  e.run = run_number_;
  e.seq = ++event_seq_;
  e.name = "status_" + std::string(SessionStatusName(status_));
  e.kind = EventKind::kSessionStatusChanged;
  e.message = std::string(SessionStatusName(before)) + " -> " + SessionStatusName(status_);
  if (status_ == SessionStatus::kFaulted) e.message += ": " + fault_reason_;
  if (e.message.size() > 256) e.message.resize(256);
  return e;
}

CampaignProgressView CampaignSession::Progress(std::chrono::steady_clock::time_point now) const {
  CampaignProgressView v;
  v.session_id = id_;
  v.run = run_number_;
  v.seq = progress_seq_;
  v.status = status_;
  v.fault_reason = fault_reason_;
  v.mission_name = prepared_.mission_name;
  v.runs_total = static_cast<uint32_t>(prepared_.campaign.runs);
  v.runs_done = static_cast<uint32_t>(runs_done_);
  v.runs_not_ok = static_cast<uint32_t>(runs_not_ok_);
  v.runs_on_ground = static_cast<uint32_t>(landing_.count);
  v.current_run = current_ ? current_->outcome().run : -1;
  v.ground_north_mean_m = landing_.mean_x;
  v.ground_north_sigma_m = landing_.SigmaX();
  v.ground_east_mean_m = landing_.mean_y;
  v.ground_east_sigma_m = landing_.SigmaY();
  v.touchdown_airspeed_mean_m_s = touchdown_.mean_x;
  v.touchdown_airspeed_sigma_m_s = touchdown_.SigmaX();
  v.touchdown_v_down_mean_m_s = touchdown_.mean_y;
  v.touchdown_v_down_sigma_m_s = touchdown_.SigmaY();
  if (landing_.count > 1) {
    // As campaign::DispersionEllipse, from the running covariance.
    const double d = static_cast<double>(landing_.count - 1);
    const double snn = landing_.m2_x / d, see = landing_.m2_y / d, sne = landing_.c_xy / d;
    const double mean = 0.5 * (snn + see);
    const double radius = std::sqrt(0.25 * (snn - see) * (snn - see) + sne * sne);
    double angle = 0.5 * std::atan2(2 * sne, snn - see) * 180 / M_PI;
    if (angle < 0) angle += 180;
    v.ellipse_semi_major_m = 3 * std::sqrt(mean + radius);
    v.ellipse_semi_minor_m = 3 * std::sqrt(std::max(0.0, mean - radius));
    v.ellipse_orientation_deg = angle;
  }
  v.elapsed_wall_s = Seconds(elapsed_ + (status_ == SessionStatus::kRunning
                                             ? now - running_since_
                                             : std::chrono::steady_clock::duration{}));
  return v;
}

}  // namespace parasim::session
