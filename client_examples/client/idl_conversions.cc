#include "client/idl_conversions.h"

#include <string_view>

#include "common/key_expr.h"
#include "common/wire_bound.h"
#include "transport/idl_enums.h"

namespace parasim::client::detail {
namespace {

// A number a newer peer may send that this build does not know reads as `fallback`.
template <typename IdlEnum, typename Enum>
Enum FromWire(IdlEnum value, Enum fallback) {
  return transport::FromIdl(value).value_or(fallback);
}

// The fields every session stream's sample opens with (State, Event and SessionInfo in
// idl/parasim.idl), in both directions.
template <typename IdlSample, typename Sample>
void SessionFieldsFromIdl(const IdlSample& in, Sample* out) {
  out->server_id = in.server_id().to_string();
  out->session_id = in.session_id().to_string();
  out->run = in.run();
  out->seq = in.seq();
  out->sim_time_s = in.sim_time_s();
  out->wall_time_ns = in.wall_time_ns();
}

template <typename Sample, typename IdlSample>
void SessionFieldsToIdl(const Sample& in, IdlSample* out) {
  out->server_id(in.server_id);
  out->session_id(in.session_id);
  out->run(in.run);
  out->seq(in.seq);
  out->sim_time_s(in.sim_time_s);
  out->wall_time_ns(in.wall_time_ns);
}

ParachuteState FromIdl(const idl::ParachuteState& in) {
  ParachuteState out;
  out.name = in.name().to_string();
  out.stage = in.stage();
  out.status = FromWire(in.status(), ParachuteStatus::kReleased);
  out.drag_area_m2 = in.drag_area_m2();
  out.drag_N = in.drag_N();
  out.riser_force_N = in.riser_force_N();
  out.canopy_alpha_deg = in.canopy_alpha_deg();
  out.canopy_roll_deg = in.canopy_roll_deg();
  out.canopy_pitch_deg = in.canopy_pitch_deg();
  out.canopy_yaw_deg = in.canopy_yaw_deg();
  out.bridle_force_N = in.bridle_force_N();
  return out;
}

idl::ParachuteState ToIdl(const ParachuteState& in) {
  idl::ParachuteState out;
  out.name(in.name);
  out.stage(static_cast<std::int16_t>(in.stage));
  out.status(transport::ToIdl(in.status));
  out.drag_area_m2(in.drag_area_m2);
  out.drag_N(in.drag_N);
  out.riser_force_N(in.riser_force_N);
  out.canopy_alpha_deg(in.canopy_alpha_deg);
  out.canopy_roll_deg(in.canopy_roll_deg);
  out.canopy_pitch_deg(in.canopy_pitch_deg);
  out.canopy_yaw_deg(in.canopy_yaw_deg);
  out.bridle_force_N(in.bridle_force_N);
  return out;
}

}  // namespace

StatusCode FromIdl(idl::ReplyCode code) { return FromWire(code, StatusCode::kInternal); }

idl::ReplyCode ToIdl(StatusCode code) { return transport::ToIdl(code); }

StateSample FromIdl(const idl::State& in) {
  StateSample out;
  SessionFieldsFromIdl(in, &out);
  out.north_m = in.north_m();
  out.east_m = in.east_m();
  out.altitude_m = in.altitude_m();
  out.v_north_m_s = in.v_north_m_s();
  out.v_east_m_s = in.v_east_m_s();
  out.v_down_m_s = in.v_down_m_s();
  out.airspeed_m_s = in.airspeed_m_s();
  out.e0 = in.e0();
  out.e1 = in.e1();
  out.e2 = in.e2();
  out.e3 = in.e3();
  out.roll_deg = in.roll_deg();
  out.pitch_deg = in.pitch_deg();
  out.yaw_deg = in.yaw_deg();
  out.p_deg_s = in.p_deg_s();
  out.q_deg_s = in.q_deg_s();
  out.r_deg_s = in.r_deg_s();
  out.alpha_deg = in.alpha_deg();
  out.beta_deg = in.beta_deg();
  out.flight_path_deg = in.flight_path_deg();
  out.load_factor_g = in.load_factor_g();
  out.parachutes.reserve(in.parachutes().size());
  for (const idl::ParachuteState& p : in.parachutes()) out.parachutes.push_back(FromIdl(p));
  return out;
}

idl::State ToIdl(const StateSample& in) {
  idl::State out;
  SessionFieldsToIdl(in, &out);
  out.north_m(in.north_m);
  out.east_m(in.east_m);
  out.altitude_m(in.altitude_m);
  out.v_north_m_s(in.v_north_m_s);
  out.v_east_m_s(in.v_east_m_s);
  out.v_down_m_s(in.v_down_m_s);
  out.airspeed_m_s(in.airspeed_m_s);
  out.e0(in.e0);
  out.e1(in.e1);
  out.e2(in.e2);
  out.e3(in.e3);
  out.roll_deg(in.roll_deg);
  out.pitch_deg(in.pitch_deg);
  out.yaw_deg(in.yaw_deg);
  out.p_deg_s(in.p_deg_s);
  out.q_deg_s(in.q_deg_s);
  out.r_deg_s(in.r_deg_s);
  out.alpha_deg(in.alpha_deg);
  out.beta_deg(in.beta_deg);
  out.flight_path_deg(in.flight_path_deg);
  out.load_factor_g(in.load_factor_g);
  for (const ParachuteState& p : in.parachutes) out.parachutes().push_back(ToIdl(p));
  return out;
}

EventSample FromIdl(const idl::Event& in) {
  EventSample out;
  SessionFieldsFromIdl(in, &out);
  out.name = in.name().to_string();
  out.kind = FromWire(in.kind(), EventKind::kCommandApplied);
  out.parachute_name = in.parachute_name().to_string();
  out.altitude_m = in.altitude_m();
  out.airspeed_m_s = in.airspeed_m_s();
  out.load_factor_g = in.load_factor_g();
  out.riser_force_N = in.riser_force_N();
  out.message = in.message().to_string();
  return out;
}

idl::Event ToIdl(const EventSample& in) {
  idl::Event out;
  SessionFieldsToIdl(in, &out);
  out.name(in.name);
  out.kind(transport::ToIdl(in.kind));
  out.parachute_name(in.parachute_name);
  out.altitude_m(in.altitude_m);
  out.airspeed_m_s(in.airspeed_m_s);
  out.load_factor_g(in.load_factor_g);
  out.riser_force_N(in.riser_force_N);
  out.message(in.message);
  return out;
}

SessionInfoSample FromIdl(const idl::SessionInfo& in) {
  SessionInfoSample out;
  SessionFieldsFromIdl(in, &out);
  out.mission_name = in.mission_name().to_string();
  out.model = in.model().to_string();
  out.clock_mode = FromWire(in.clock_mode(), ClockMode::kLockstep);
  out.time_scale = in.time_scale();
  out.status = FromWire(in.status(), SessionStatus::kFaulted);
  out.fault_reason = in.fault_reason().to_string();
  out.stream_rate_hz = in.stream_rate_hz();
  out.created_wall_time_ns = in.created_wall_time_ns();
  out.key_expr_prefix = in.key_expr_prefix().to_string();
  return out;
}

idl::SessionInfo ToIdl(const SessionInfoSample& in) {
  idl::SessionInfo out;
  SessionFieldsToIdl(in, &out);
  out.mission_name(in.mission_name);
  out.model(in.model);
  out.clock_mode(transport::ToIdl(in.clock_mode));
  out.time_scale(in.time_scale);
  out.status(transport::ToIdl(in.status));
  out.fault_reason(in.fault_reason);
  out.stream_rate_hz(in.stream_rate_hz);
  out.created_wall_time_ns(in.created_wall_time_ns);
  out.key_expr_prefix(in.key_expr_prefix);
  return out;
}

ServerInfoSample FromIdl(const idl::ServerInfo& in) {
  ServerInfoSample out;
  out.server_id = in.server_id().to_string();
  out.seq = in.seq();
  out.wall_time_ns = in.wall_time_ns();
  out.version = in.version().to_string();
  out.start_wall_time_ns = in.start_wall_time_ns();
  out.session_count = in.session_count();
  out.max_sessions = in.max_sessions();
  out.max_stream_rate_hz = in.max_stream_rate_hz();
  out.max_time_scale = in.max_time_scale();
  out.max_mission_yaml_bytes = in.max_mission_yaml_bytes();
  out.key_expr_prefix = in.key_expr_prefix().to_string();
  return out;
}

idl::ServerInfo ToIdl(const ServerInfoSample& in) {
  idl::ServerInfo out;
  out.server_id(in.server_id);
  out.seq(in.seq);
  out.wall_time_ns(in.wall_time_ns);
  out.version(in.version);
  out.start_wall_time_ns(in.start_wall_time_ns);
  out.session_count(in.session_count);
  out.max_sessions(in.max_sessions);
  out.max_stream_rate_hz(in.max_stream_rate_hz);
  out.max_time_scale(in.max_time_scale);
  out.max_mission_yaml_bytes(in.max_mission_yaml_bytes);
  out.key_expr_prefix(in.key_expr_prefix);
  return out;
}

ReplyResult FromIdl(const idl::Reply& in) {
  ReplyResult out;
  out.request_id = in.request_id().to_string();
  out.client_id = in.client_id().to_string();
  out.server_id = in.server_id().to_string();
  out.session_id = in.session_id().to_string();
  out.wall_time_ns = in.wall_time_ns();
  out.code = FromIdl(in.code());
  out.message = in.message();
  if (!in.result_state().empty()) out.result_state = FromIdl(in.result_state().front());
  out.sessions.reserve(in.sessions().size());
  for (const idl::SessionInfo& s : in.sessions()) out.sessions.push_back(FromIdl(s));
  return out;
}

idl::Reply ToIdl(const ReplyResult& in) {
  idl::Reply out;
  out.request_id(in.request_id);
  out.client_id(in.client_id);
  out.server_id(in.server_id);
  out.session_id(in.session_id);
  out.wall_time_ns(in.wall_time_ns);
  out.code(ToIdl(in.code));
  out.message(in.message);
  if (in.result_state) out.result_state().push_back(ToIdl(*in.result_state));
  for (const SessionInfoSample& s : in.sessions) out.sessions().push_back(ToIdl(s));
  return out;
}

StatusOr<idl::Command> ToIdlCommand(const CommandRequest& request, const std::string& request_id,
                                    const std::string& client_id, const std::string& server_id,
                                    std::int64_t wall_time_ns) {
  struct Field {
    const std::string* value;
    const char* name;
    std::size_t bound;  // 0: an identifier, one key level
  };
  const Field fields[] = {
      {&request_id, "request id", 0},
      {&client_id, "client id", 0},
      {&server_id, "server id", 0},
      {&request.session_id, "session id", 0},
      {&request.mission_name, "mission_name", 64},
      {&request.model, "model", 32},
      {&request.until_event, "until_event", 64},
      {&request.parachute_name, "parachute_name", 32},
      {&request.set_key, "set_key", 128},
      {&request.set_value, "set_value", 256},
      {&request.pyro_channel, "pyro_channel", 64},
  };
  for (const Field& f : fields) {
    if (f.bound == 0) {
      // session_id may be empty: CREATE lets the server choose, LIST concerns no session.
      if (f.value == &request.session_id && f.value->empty()) continue;
      if (Status s = ValidateChunk(*f.value, f.name); !s.ok()) return s;
    } else if (Status s = CheckWireBound(*f.value, f.bound, f.name); !s.ok()) {
      return s;
    }
  }

  idl::Command out;
  out.request_id(request_id);
  out.client_id(client_id);
  out.server_id(server_id);
  out.session_id(request.session_id);
  out.wall_time_ns(wall_time_ns);
  out.kind(transport::ToIdl(request.kind));
  out.mission_name(request.mission_name);
  out.mission_yaml(request.mission_yaml);
  out.model(request.model);
  out.clock_mode(transport::ToIdl(request.clock_mode));
  out.time_scale(request.time_scale);
  out.stream_rate_hz(request.stream_rate_hz);
  out.step_samples(request.step_samples);
  out.step_duration_s(request.step_duration_s);
  out.until_kind(transport::ToIdl(request.until_kind));
  out.until_sim_time_s(request.until_sim_time_s);
  out.until_altitude_m(request.until_altitude_m);
  out.until_event(request.until_event);
  out.parachute_name(request.parachute_name);
  out.bridle_count(request.bridle_count);
  out.set_key(request.set_key);
  out.set_value(request.set_value);
  out.restore_run(request.restore_run);
  out.pyro_channel(request.pyro_channel);
  out.campaign_yaml(request.campaign_yaml);
  return out;
}

CommandRequest FromIdlCommand(const idl::Command& in) {
  CommandRequest out;
  out.kind = FromWire(in.kind(), CommandKind::kGet);
  out.session_id = in.session_id().to_string();
  out.mission_name = in.mission_name().to_string();
  out.mission_yaml = in.mission_yaml();
  out.model = in.model().to_string();
  out.clock_mode = FromWire(in.clock_mode(), ClockMode::kLockstep);
  out.time_scale = in.time_scale();
  out.stream_rate_hz = in.stream_rate_hz();
  out.step_samples = in.step_samples();
  out.step_duration_s = in.step_duration_s();
  out.until_kind = FromWire(in.until_kind(), UntilKind::kEvent);
  out.until_sim_time_s = in.until_sim_time_s();
  out.until_altitude_m = in.until_altitude_m();
  out.until_event = in.until_event().to_string();
  out.parachute_name = in.parachute_name().to_string();
  out.bridle_count = in.bridle_count();
  out.set_key = in.set_key().to_string();
  out.set_value = in.set_value().to_string();
  out.restore_run = in.restore_run();
  out.pyro_channel = in.pyro_channel().to_string();
  out.campaign_yaml = in.campaign_yaml();
  return out;
}

}  // namespace parasim::client::detail
