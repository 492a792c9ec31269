#include "transport/conversion.h"

#include "transport/idl_enums.h"

#include <algorithm>
#include <cmath>

namespace parasim::transport {

namespace {

idl::ParachuteStatus ToIdlParachuteStatus(physics::CanopyStatus status) {
  switch (status) {
    case physics::CanopyStatus::kStowed:
      return idl::STOWED;
    case physics::CanopyStatus::kInflating:
      return idl::INFLATING;
    case physics::CanopyStatus::kOpen:
      return idl::OPEN;
    case physics::CanopyStatus::kReleased:
      return idl::RELEASED;
  }
  return idl::STOWED;
}

// Bounded IDL strings would truncate silently: cut explicitly, keeping valid text.
std::string Bounded(const std::string& text, size_t max) {
  return text.size() <= max ? text : text.substr(0, max);
}

}  // namespace

idl::ReplyCode ToIdlCode(StatusCode code) { return ToIdl(code); }

idl::ClockMode ToIdlClockMode(session::ClockMode mode) { return ToIdl(mode); }

idl::SessionStatus ToIdlSessionStatus(session::SessionStatus status) { return ToIdl(status); }

void FillIdlState(const std::string& server_id, const std::string& session_id, uint32_t run,
                  const std::vector<std::string>& parachute_names, const sim::Sample& s,
                  uint64_t seq, int64_t wall_time_ns, idl::State* out_ptr) {
  idl::State& out = *out_ptr;
  out.server_id(server_id);
  out.session_id(session_id);
  out.run(run);
  out.seq(seq);
  out.sim_time_s(s.time_s);
  out.wall_time_ns(wall_time_ns);
  out.north_m(s.north_m);
  out.east_m(s.east_m);
  out.altitude_m(s.altitude_m);
  out.v_north_m_s(s.v_north_m_s);
  out.v_east_m_s(s.v_east_m_s);
  out.v_down_m_s(s.v_down_m_s);
  out.airspeed_m_s(s.airspeed_m_s);
  out.e0(s.e0);
  out.e1(s.e1);
  out.e2(s.e2);
  out.e3(s.e3);
  out.roll_deg(s.roll_deg);
  out.pitch_deg(s.pitch_deg);
  out.yaw_deg(s.yaw_deg);
  out.p_deg_s(s.p_deg_s);
  out.q_deg_s(s.q_deg_s);
  out.r_deg_s(s.r_deg_s);
  out.alpha_deg(s.alpha_deg);
  out.beta_deg(s.beta_deg);
  out.flight_path_deg(s.flight_path_deg);
  out.load_factor_g(s.load_factor_g);
  std::vector<idl::ParachuteState>& chutes = out.parachutes();
  chutes.resize(std::min<size_t>(s.parachutes.size(), 8));  // constructs only when it grows
  for (size_t i = 0; i < chutes.size(); ++i) {
    const sim::ParachuteSample& p = s.parachutes[i];
    idl::ParachuteState& c = chutes[i];
    c.name(Bounded(i < parachute_names.size() ? parachute_names[i] : "", 32));
    // IDL: 0 = first stage, -1 before deployment; internally 1-based, 0 before.
    c.stage(static_cast<int16_t>(p.stage - 1));
    c.status(ToIdlParachuteStatus(p.status));
    c.drag_area_m2(p.drag_area_m2);
    c.drag_N(p.canopy_force_N);
    c.riser_force_N(p.riser_force_N);
    // SM2 only; SM1 samples leave them 0 (has_canopy_attitude false), as the IDL documents.
    const bool attitude = p.has_canopy_attitude;
    c.canopy_alpha_deg(attitude ? p.canopy_alpha_deg : 0.0);
    c.canopy_roll_deg(attitude ? p.canopy_roll_deg : 0.0);
    c.canopy_pitch_deg(attitude ? p.canopy_pitch_deg : 0.0);
    c.canopy_yaw_deg(attitude ? p.canopy_yaw_deg : 0.0);
    c.bridle_force_N(attitude ? p.bridle_force_N : 0.0);
  }
}

idl::State ToIdlState(const std::string& server_id, const std::string& session_id, uint32_t run,
                      const std::vector<std::string>& parachute_names, const sim::Sample& s,
                      uint64_t seq, int64_t wall_time_ns) {
  idl::State out;
  FillIdlState(server_id, session_id, run, parachute_names, s, seq, wall_time_ns, &out);
  return out;
}

idl::Event ToIdlEvent(const std::string& server_id, const session::SessionInfoView& info,
                      const session::SessionEvent& e, int64_t wall_time_ns) {
  idl::Event out;
  out.server_id(server_id);
  out.session_id(info.session_id);
  out.run(e.run);
  out.seq(e.seq);
  out.sim_time_s(e.sim_time_s);
  out.wall_time_ns(wall_time_ns);
  out.name(Bounded(e.name, 64));
  out.kind(ToIdl(e.kind));
  out.parachute_name(Bounded(e.parachute_name, 32));
  out.altitude_m(e.altitude_m);
  out.airspeed_m_s(e.airspeed_m_s);
  out.load_factor_g(e.load_factor_g);
  out.riser_force_N(e.riser_force_N);
  out.message(Bounded(e.message, 256));
  return out;
}

idl::SessionInfo ToIdlSessionInfo(const std::string& server_id,
                                  const session::SessionInfoView& info, int64_t wall_time_ns) {
  idl::SessionInfo out;
  out.server_id(server_id);
  out.session_id(info.session_id);
  out.run(info.run);
  out.seq(info.seq);
  out.sim_time_s(info.sim_time_s);
  out.wall_time_ns(wall_time_ns);
  out.mission_name(Bounded(info.mission_name, 64));
  out.model(Bounded(info.model, 32));
  out.clock_mode(ToIdlClockMode(info.clock_mode));
  out.time_scale(info.time_scale);
  out.status(ToIdlSessionStatus(info.status));
  out.fault_reason(Bounded(info.fault_reason, 256));
  out.stream_rate_hz(info.stream_rate_hz);
  out.created_wall_time_ns(info.created_wall_time_ns);
  out.key_expr_prefix("parasim/" + server_id + "/" + info.session_id);
  return out;
}

void FillIdlReply(const std::string& server_id, const session::CommandResult& result,
                  int64_t wall_time_ns, idl::Reply* reply) {
  reply->code(ToIdlCode(result.status.code()));
  reply->message(result.status.message());  // OK: empty, or a note (a FIRE repeated)
  if (!result.session_id.empty()) reply->session_id(result.session_id);
  if (result.state) {
    const session::SessionInfoView* info =
        result.sessions.empty() ? nullptr : &result.sessions.front();
    // The stream's latest sample, with the wall time it was streamed with: the same sample a
    // subscriber has (docs/protocol.md, "Runs and sequence numbers").
    reply->result_state().push_back(ToIdlState(
        server_id, info ? info->session_id : result.session_id, result.state_run,
        result.parachute_names, *result.state, result.state_seq, result.state_wall_time_ns));
  }
  for (const session::SessionInfoView& info : result.sessions) {
    reply->sessions().push_back(ToIdlSessionInfo(server_id, info, wall_time_ns));
  }
}

idl::SensorSample ToIdlSensorSample(const std::string& server_id, const std::string& session_id,
                                    const session::SensorSample& sample, int64_t wall_time_ns) {
  idl::SensorSample out;
  out.server_id(server_id);
  out.session_id(session_id);
  out.sensor_name(Bounded(sample.sensor->name, 64));
  out.run(sample.run);
  out.seq(sample.seq);
  out.sim_time_s(sample.sim_time_s);
  out.wall_time_ns(wall_time_ns);
  out.kind(ToIdl(sample.sensor->kind));
  switch (sample.sensor->kind) {
    case protocol::SensorKind::kImu:
      out.specific_force_x_m_s2(sample.imu.specific_force_S_m_s2.x());
      out.specific_force_y_m_s2(sample.imu.specific_force_S_m_s2.y());
      out.specific_force_z_m_s2(sample.imu.specific_force_S_m_s2.z());
      out.angular_rate_x_rad_s(sample.imu.angular_rate_S_rad_s.x());
      out.angular_rate_y_rad_s(sample.imu.angular_rate_S_rad_s.y());
      out.angular_rate_z_rad_s(sample.imu.angular_rate_S_rad_s.z());
      out.saturated(sample.imu.saturated);
      break;
    case protocol::SensorKind::kBarometer:
      out.pressure_Pa(sample.barometer.pressure_Pa);
      out.pressure_altitude_m(sample.barometer.pressure_altitude_m);
      break;
    case protocol::SensorKind::kGnss:
      out.fix_time_s(sample.gnss.fix_time_s);
      out.north_m(sample.gnss.north_m);
      out.east_m(sample.gnss.east_m);
      out.altitude_m(sample.gnss.altitude_m);
      out.v_north_m_s(sample.gnss.v_E_m_s.x());
      out.v_east_m_s(sample.gnss.v_E_m_s.y());
      out.v_down_m_s(sample.gnss.v_E_m_s.z());
      break;
  }
  return out;
}

StatusOr<session::CommandRequest> FromIdlCommand(const idl::Command& c) {
  session::CommandRequest r;
  if (std::optional<session::CommandKind> kind = FromIdl(c.kind())) {
    r.kind = *kind;
  } else {
    return InvalidArgumentError("unknown command kind " +
                                std::to_string(static_cast<uint32_t>(c.kind())));
  }
  r.session_id = c.session_id().to_string();
  r.mission_name = c.mission_name().to_string();
  r.mission_yaml = c.mission_yaml();
  r.model = c.model().to_string();
  if (std::optional<session::ClockMode> mode = FromIdl(c.clock_mode())) {
    r.clock_mode = *mode;
  } else {
    return InvalidArgumentError("unknown clock mode " +
                                std::to_string(static_cast<uint32_t>(c.clock_mode())));
  }
  r.time_scale = c.time_scale();
  r.stream_rate_hz = c.stream_rate_hz();
  if (!std::isfinite(r.time_scale) || !std::isfinite(r.stream_rate_hz) ||
      !std::isfinite(c.step_duration_s()) || !std::isfinite(c.until_sim_time_s()) ||
      !std::isfinite(c.until_altitude_m())) {
    return InvalidArgumentError("numbers in a command must be finite");
  }
  if (c.step_samples() > 10000000u) {
    return InvalidArgumentError("step_samples " + std::to_string(c.step_samples()) +
                                " is too large; allowed: up to 10000000");
  }
  r.step_samples = static_cast<int>(c.step_samples());
  r.step_duration_s = c.step_duration_s();
  if (std::optional<protocol::UntilKind> until = FromIdl(c.until_kind())) {
    r.until.kind = *until;
  } else {
    return InvalidArgumentError("unknown until_kind " +
                                std::to_string(static_cast<uint32_t>(c.until_kind())));
  }
  r.until.value =
      r.until.kind == protocol::UntilKind::kAltitude ? c.until_altitude_m() : c.until_sim_time_s();
  if (r.until.kind == protocol::UntilKind::kEvent) r.until.event = c.until_event().to_string();
  r.parachute = c.parachute_name().to_string();
  r.bridle_count = c.bridle_count();
  r.set_key = c.set_key().to_string();
  r.set_value = c.set_value().to_string();
  r.restore_run = c.restore_run();
  r.pyro_channel = c.pyro_channel().to_string();
  r.campaign_yaml = c.campaign_yaml();
  return r;
}

idl::CampaignProgress ToIdlCampaignProgress(const std::string& server_id,
                                            const session::CampaignProgressView& p,
                                            int64_t wall_time_ns) {
  idl::CampaignProgress out;
  out.server_id(server_id);
  out.session_id(p.session_id);
  out.run(p.run);
  out.seq(p.seq);
  out.wall_time_ns(wall_time_ns);
  out.status(ToIdlSessionStatus(p.status));
  out.fault_reason(Bounded(p.fault_reason, 256));
  out.mission_name(Bounded(p.mission_name, 64));
  out.runs_total(p.runs_total);
  out.runs_done(p.runs_done);
  out.runs_not_ok(p.runs_not_ok);
  out.runs_on_ground(p.runs_on_ground);
  out.current_run(p.current_run);
  out.ground_north_mean_m(p.ground_north_mean_m);
  out.ground_north_sigma_m(p.ground_north_sigma_m);
  out.ground_east_mean_m(p.ground_east_mean_m);
  out.ground_east_sigma_m(p.ground_east_sigma_m);
  out.touchdown_airspeed_mean_m_s(p.touchdown_airspeed_mean_m_s);
  out.touchdown_airspeed_sigma_m_s(p.touchdown_airspeed_sigma_m_s);
  out.touchdown_v_down_mean_m_s(p.touchdown_v_down_mean_m_s);
  out.touchdown_v_down_sigma_m_s(p.touchdown_v_down_sigma_m_s);
  out.ellipse_semi_major_m(p.ellipse_semi_major_m);
  out.ellipse_semi_minor_m(p.ellipse_semi_minor_m);
  out.ellipse_orientation_deg(p.ellipse_orientation_deg);
  out.elapsed_wall_s(p.elapsed_wall_s);
  return out;
}

}  // namespace parasim::transport
