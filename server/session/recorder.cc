#include "session/recorder.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace parasim::session {

namespace {

const char* EventKindName(EventKind kind) {
  switch (kind) {
    case EventKind::kTimelineEvent:
      return "timeline";
    case EventKind::kParachuteDeployed:
      return "parachute_deployed";
    case EventKind::kParachuteLineStretch:
      return "parachute_line_stretch";
    case EventKind::kParachuteInflated:
      return "parachute_inflated";
    case EventKind::kParachuteDisreefed:
      return "parachute_disreefed";
    case EventKind::kParachuteReleased:
      return "parachute_released";
    case EventKind::kBridleCut:
      return "bridle_cut";
    case EventKind::kPeakLoad:
      return "peak_load";
    case EventKind::kTouchdown:
      return "touchdown";
    case EventKind::kSessionStatusChanged:
      return "status";
    case EventKind::kSessionFault:
      return "fault";
    case EventKind::kCommandApplied:
      return "command";
    default:
      break;
  }
  const char* name = protocol::IdlName(kind);
  return name ? name : "?";
}

// CSV field: quoted, with quotes doubled, so that messages with commas stay one field.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n') ? ' ' : c;
  }
  return out + "\"";
}

}  // namespace

Recorder::~Recorder() { Close(); }

Status Recorder::Open(const std::string& data_dir, const Session& session, int run) {
  Close();
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(data_dir) / session.id() / ("run-" + std::to_string(run));
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) {
    return Status(StatusCode::kInternal,
                  "cannot create the recording folder " + folder.string() + ": " + ec.message());
  }
  folder_ = folder.string();
  state_ = std::fopen((folder / "state.csv").c_str(), "w");
  events_ = std::fopen((folder / "events.csv").c_str(), "w");
  std::FILE* info = std::fopen((folder / "session.yaml").c_str(), "w");
  if (!state_ || !events_ || !info) {
    const std::string why = std::strerror(errno);
    if (info) std::fclose(info);
    Close();
    return Status(StatusCode::kInternal, "cannot write in " + folder.string() + ": " + why);
  }
  std::fprintf(info,
               "session_id: %s\nrun: %d\nmission: %s\nmission_file: %s\nmodel: %s\n"
               "clock_mode: %s\ntime_scale: %.17g\nstream_rate_hz: %.17g\n"
               "created_wall_time_ns: %lld\n",
               session.id().c_str(), run, session.mission().name.c_str(),
               session.mission().source_path.c_str(), session.settings().model.c_str(),
               ClockModeName(session.settings().clock_mode), session.settings().time_scale,
               session.settings().stream_rate_hz,
               static_cast<long long>(session.created_wall_time_ns()));
  std::fclose(info);
  writer_ = std::make_unique<sim::CsvWriter>(state_, session.parachute_names(),
                                             session.model_kind() == sim::ModelKind::kSm2);
  std::fputs(
      "seq,sim_time_s,wall_time_ns,name,kind,parachute,altitude_m,airspeed_m_s,load_factor_g,"
      "riser_force_N,message\n",
      events_);
  return OkStatus();
}

void Recorder::WriteSample(const sim::Sample& sample) {
  if (writer_) writer_->Write(sample);
}

void Recorder::WriteEvent(const SessionEvent& e, int64_t wall_time_ns) {
  if (!events_) return;
  std::fprintf(events_, "%llu,%.6f,%lld,%s,%s,%s,%.9g,%.9g,%.9g,%.9g,%s\n",
               static_cast<unsigned long long>(e.seq), e.sim_time_s,
               static_cast<long long>(wall_time_ns), Quoted(e.name).c_str(), EventKindName(e.kind),
               Quoted(e.parachute_name).c_str(), e.altitude_m, e.airspeed_m_s, e.load_factor_g,
               e.riser_force_N, Quoted(e.message).c_str());
  Flush();
}

void Recorder::Flush() {
  if (state_) std::fflush(state_);
  if (events_) std::fflush(events_);
}

void Recorder::Close() {
  writer_.reset();
  if (state_) std::fclose(state_);
  if (events_) std::fclose(events_);
  state_ = events_ = nullptr;
}

}  // namespace parasim::session
