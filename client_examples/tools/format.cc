#include "tools/format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace parasim::tools {

using client::ToString;

// ----------------------------------------------------------------------------------- Json

void Json::Separate() {
  if (first_.empty()) return;
  if (!first_.back()) out_ += ',';
  first_.back() = false;
}

Json& Json::Begin() {
  Separate();
  out_ += '{';
  first_.push_back(true);
  return *this;
}

Json& Json::End() {
  out_ += '}';
  first_.pop_back();
  return *this;
}

Json& Json::Key(std::string_view key) {
  Separate();
  out_ += Quote(key);
  out_ += ':';
  return *this;
}

Json& Json::BeginObject(std::string_view key) {
  Key(key);
  out_ += '{';
  first_.push_back(true);
  return *this;
}

Json& Json::BeginArray(std::string_view key) {
  Key(key);
  out_ += '[';
  first_.push_back(true);
  return *this;
}

Json& Json::BeginArray() {
  Separate();
  out_ += '[';
  first_.push_back(true);
  return *this;
}

Json& Json::EndArray() {
  out_ += ']';
  first_.pop_back();
  return *this;
}

Json& Json::Str(std::string_view key, std::string_view value) {
  Key(key);
  out_ += Quote(value);
  return *this;
}

Json& Json::Num(std::string_view key, double value) {
  Key(key);
  out_ += Number(value);
  return *this;
}

Json& Json::Int(std::string_view key, std::int64_t value) {
  Key(key);
  out_ += std::to_string(value);
  return *this;
}

Json& Json::Uint(std::string_view key, std::uint64_t value) {
  Key(key);
  out_ += std::to_string(value);
  return *this;
}

Json& Json::Bool(std::string_view key, bool value) {
  Key(key);
  out_ += value ? "true" : "false";
  return *this;
}

Json& Json::Raw(std::string_view key, std::string_view json) {
  Key(key);
  out_ += json;
  return *this;
}

Json& Json::RawElement(std::string_view json) {
  Separate();
  out_ += json;
  return *this;
}

std::string Json::Quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::string Json::Number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec != std::errc()) return "null";
  return std::string(buffer, end);
}

// ------------------------------------------------------------------------------- samples

namespace {

void Parachutes(Json& j, const std::vector<client::ParachuteState>& chutes) {
  j.BeginArray("parachutes");
  for (const client::ParachuteState& p : chutes) {
    j.Begin()
        .Str("name", p.name)
        .Int("stage", p.stage)
        .Str("status", ToString(p.status))
        .Num("drag_area_m2", p.drag_area_m2)
        .Num("drag_N", p.drag_N)
        .Num("riser_force_N", p.riser_force_N)
        .Num("canopy_alpha_deg", p.canopy_alpha_deg)
        .Num("canopy_roll_deg", p.canopy_roll_deg)
        .Num("canopy_pitch_deg", p.canopy_pitch_deg)
        .Num("canopy_yaw_deg", p.canopy_yaw_deg)
        .Num("bridle_force_N", p.bridle_force_N)
        .End();
  }
  j.EndArray();
}

// SM2 fills the canopy fields of a deployed parachute; SM1 leaves them all exactly 0. They mean
// something only while the canopy flies (INFLATING or OPEN; idl/parasim.idl).
bool HasCanopyAttitude(const client::ParachuteState& p) {
  const bool flying =
      p.status == client::ParachuteStatus::kInflating || p.status == client::ParachuteStatus::kOpen;
  return flying && (p.canopy_alpha_deg != 0 || p.canopy_roll_deg != 0 || p.canopy_pitch_deg != 0 ||
                    p.canopy_yaw_deg != 0 || p.bridle_force_N != 0);
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// The fields a session's state, event and info samples open with, in this order (the JSON
// lines of `parasim-ctl sub --json`).
template <typename SessionSample>
Json& BeginSessionSample(Json& j, const SessionSample& s, std::string_view stream) {
  return j.Begin()
      .Str("key", s.key_expr())
      .Str("stream", stream)
      .Str("server_id", s.server_id)
      .Str("session_id", s.session_id)
      .Uint("run", s.run)
      .Uint("seq", s.seq)
      .Num("sim_time_s", s.sim_time_s)
      .Int("wall_time_ns", s.wall_time_ns);
}

}  // namespace

std::string ToJson(const client::StateSample& s) {
  Json j;
  BeginSessionSample(j, s, "state")
      .Num("north_m", s.north_m)
      .Num("east_m", s.east_m)
      .Num("altitude_m", s.altitude_m)
      .Num("v_north_m_s", s.v_north_m_s)
      .Num("v_east_m_s", s.v_east_m_s)
      .Num("v_down_m_s", s.v_down_m_s)
      .Num("airspeed_m_s", s.airspeed_m_s)
      .Num("e0", s.e0)
      .Num("e1", s.e1)
      .Num("e2", s.e2)
      .Num("e3", s.e3)
      .Num("roll_deg", s.roll_deg)
      .Num("pitch_deg", s.pitch_deg)
      .Num("yaw_deg", s.yaw_deg)
      .Num("p_deg_s", s.p_deg_s)
      .Num("q_deg_s", s.q_deg_s)
      .Num("r_deg_s", s.r_deg_s)
      .Num("alpha_deg", s.alpha_deg)
      .Num("beta_deg", s.beta_deg)
      .Num("flight_path_deg", s.flight_path_deg)
      .Num("load_factor_g", s.load_factor_g);
  Parachutes(j, s.parachutes);
  j.End();
  return j.str();
}

std::string ToJson(const client::EventSample& s) {
  Json j;
  BeginSessionSample(j, s, "events")
      .Str("name", s.name)
      .Str("kind", ToString(s.kind))
      .Str("parachute_name", s.parachute_name)
      .Num("altitude_m", s.altitude_m)
      .Num("airspeed_m_s", s.airspeed_m_s)
      .Num("load_factor_g", s.load_factor_g)
      .Num("riser_force_N", s.riser_force_N)
      .Str("message", s.message)
      .End();
  return j.str();
}

std::string ToJson(const client::SessionInfoSample& s) {
  Json j;
  BeginSessionSample(j, s, "info")
      .Str("mission_name", s.mission_name)
      .Str("model", s.model)
      .Str("clock_mode", ToString(s.clock_mode))
      .Num("time_scale", s.time_scale)
      .Str("status", ToString(s.status))
      .Str("fault_reason", s.fault_reason)
      .Num("stream_rate_hz", s.stream_rate_hz)
      .Int("created_wall_time_ns", s.created_wall_time_ns)
      .Str("key_expr_prefix", s.key_expr_prefix)
      .End();
  return j.str();
}

std::string ToJson(const client::ServerInfoSample& s) {
  Json j;
  j.Begin()
      .Str("key", s.key_expr())
      .Str("stream", "server")
      .Str("server_id", s.server_id)
      .Uint("seq", s.seq)
      .Int("wall_time_ns", s.wall_time_ns)
      .Str("version", s.version)
      .Int("start_wall_time_ns", s.start_wall_time_ns)
      .Uint("session_count", s.session_count)
      .Uint("max_sessions", s.max_sessions)
      .Num("max_stream_rate_hz", s.max_stream_rate_hz)
      .Num("max_time_scale", s.max_time_scale)
      .Uint("max_mission_yaml_bytes", s.max_mission_yaml_bytes)
      .Str("key_expr_prefix", s.key_expr_prefix)
      .End();
  return j.str();
}

std::string ToJson(const client::ReplyResult& r) {
  Json j;
  j.Begin()
      .Bool("ok", r.ok())
      .Str("code", StatusCodeName(r.code))
      .Str("message", r.message)
      .Str("request_id", r.request_id)
      .Str("server_id", r.server_id)
      .Str("session_id", r.session_id)
      .Num("round_trip_us", std::chrono::duration<double, std::micro>(r.round_trip).count());
  if (r.result_state) j.Raw("state", ToJson(*r.result_state));
  j.BeginArray("sessions");
  for (const client::SessionInfoSample& s : r.sessions) j.RawElement(ToJson(s));
  j.EndArray().End();
  return j.str();
}

std::string ToJson(const Status& status) {
  Json j;
  j.Begin()
      .Bool("ok", status.ok())
      .Str("code", StatusCodeName(status.code()))
      .Str("message", status.message())
      .Bool("client_error", true)
      .End();
  return j.str();
}

std::string ParachuteSummary(const std::vector<client::ParachuteState>& chutes) {
  std::string out;
  for (const client::ParachuteState& p : chutes) {
    if (!out.empty()) out += ' ';
    out += p.name + " " + ToString(p.status) + "/" + std::to_string(p.stage);
    if (HasCanopyAttitude(p)) {
      out += " alpha=" + Fixed(p.canopy_alpha_deg, 1) +
             "deg pitch=" + Fixed(p.canopy_pitch_deg, 1) + "deg";
    }
  }
  return out.empty() ? "-" : out;
}

std::string ToLine(const client::StateSample& s) {
  return s.key_expr() + " seq=" + std::to_string(s.seq) + " t=" + Fixed(s.sim_time_s, 3) +
         "s alt=" + Fixed(s.altitude_m, 1) + "m airspeed=" + Fixed(s.airspeed_m_s, 2) +
         "m/s v_down=" + Fixed(s.v_down_m_s, 2) + "m/s load=" + Fixed(s.load_factor_g, 2) +
         "g chutes=" + ParachuteSummary(s.parachutes);
}

std::string ToLine(const client::EventSample& s) {
  std::string line = s.key_expr() + " seq=" + std::to_string(s.seq) +
                     " t=" + Fixed(s.sim_time_s, 3) + "s " + ToString(s.kind) + " " + s.name;
  if (!s.parachute_name.empty()) line += " parachute=" + s.parachute_name;
  line += " alt=" + Fixed(s.altitude_m, 1) + "m load=" + Fixed(s.load_factor_g, 2) + "g";
  if (!s.message.empty()) line += " \"" + s.message + "\"";
  return line;
}

std::string ToLine(const client::SessionInfoSample& s) {
  std::string line = s.key_expr() + " seq=" + std::to_string(s.seq) +
                     " t=" + Fixed(s.sim_time_s, 3) + "s status=" + ToString(s.status) +
                     " clock=" + ToString(s.clock_mode) + " mission=" + s.mission_name +
                     " model=" + s.model + " rate=" + Fixed(s.stream_rate_hz, 1) +
                     "Hz time_scale=" + Fixed(s.time_scale, 2);
  if (!s.fault_reason.empty()) line += " fault=\"" + s.fault_reason + "\"";
  return line;
}

std::string ToLine(const client::ServerInfoSample& s) {
  return s.key_expr() + " seq=" + std::to_string(s.seq) + " version=" + s.version +
         " sessions=" + std::to_string(s.session_count) + "/" + std::to_string(s.max_sessions) +
         " max_rate=" + Fixed(s.max_stream_rate_hz, 0) + "Hz";
}

std::string ToLine(const client::CampaignProgressSample& s) {
  std::string line = s.key_expr() + " seq=" + std::to_string(s.seq) +
                     " status=" + ToString(s.status) + " runs=" + std::to_string(s.runs_done) +
                     "/" + std::to_string(s.runs_total) +
                     " not_ok=" + std::to_string(s.runs_not_ok);
  if (s.runs_on_ground > 0) {
    line += " landing north=" + Fixed(s.ground_north_mean_m, 1) + "+-" +
            Fixed(s.ground_north_sigma_m, 1) + "m east=" + Fixed(s.ground_east_mean_m, 1) + "+-" +
            Fixed(s.ground_east_sigma_m, 1) +
            "m touchdown=" + Fixed(s.touchdown_airspeed_mean_m_s, 2) + "+-" +
            Fixed(s.touchdown_airspeed_sigma_m_s, 2) + "m/s";
  }
  line += " elapsed=" + Fixed(s.elapsed_wall_s, 1) + "s";
  if (!s.fault_reason.empty()) line += " fault=\"" + s.fault_reason + "\"";
  return line;
}

std::string ToJson(const client::CampaignProgressSample& s) {
  Json j;
  j.Begin()
      .Str("key", s.key_expr())
      .Str("stream", "progress")
      .Str("server_id", s.server_id)
      .Str("session_id", s.session_id)
      .Uint("run", s.run)
      .Uint("seq", s.seq)
      .Int("wall_time_ns", s.wall_time_ns)
      .Str("status", ToString(s.status))
      .Str("fault_reason", s.fault_reason)
      .Str("mission_name", s.mission_name)
      .Uint("runs_total", s.runs_total)
      .Uint("runs_done", s.runs_done)
      .Uint("runs_not_ok", s.runs_not_ok)
      .Uint("runs_on_ground", s.runs_on_ground)
      .Int("current_run", s.current_run)
      .Num("ground_north_mean_m", s.ground_north_mean_m)
      .Num("ground_north_sigma_m", s.ground_north_sigma_m)
      .Num("ground_east_mean_m", s.ground_east_mean_m)
      .Num("ground_east_sigma_m", s.ground_east_sigma_m)
      .Num("touchdown_airspeed_mean_m_s", s.touchdown_airspeed_mean_m_s)
      .Num("touchdown_airspeed_sigma_m_s", s.touchdown_airspeed_sigma_m_s)
      .Num("touchdown_v_down_mean_m_s", s.touchdown_v_down_mean_m_s)
      .Num("touchdown_v_down_sigma_m_s", s.touchdown_v_down_sigma_m_s)
      .Num("ellipse_semi_major_m", s.ellipse_semi_major_m)
      .Num("ellipse_semi_minor_m", s.ellipse_semi_minor_m)
      .Num("ellipse_orientation_deg", s.ellipse_orientation_deg)
      .Num("elapsed_wall_s", s.elapsed_wall_s)
      .End();
  return j.str();
}

int ExitCodeFor(const Status& client_error) {
  if (client_error.ok()) return kExitOk;
  if (client_error.code() == StatusCode::kInvalidArgument) return kExitUsage;
  return kExitNoServer;
}

std::string ClearingLineEnds(const std::string& view) {
  std::string out;
  out.reserve(view.size() + view.size() / 16 + 4);
  for (char c : view) {
    if (c == '\n') out += "\x1b[K";
    out.push_back(c);
  }
  if (!view.empty() && view.back() != '\n') out += "\x1b[K";
  return out;
}

SecurityFiles SecurityFilesForTool(const std::string& security_dir_flag) {
  std::string dir = security_dir_flag;
  if (dir.empty()) {
    if (const char* env = std::getenv("PARASIM_SECURITY_DIR")) dir = env;
  }
  return dir.empty() ? SecurityFiles() : SecurityFilesInDir(dir);
}

}  // namespace parasim::tools
