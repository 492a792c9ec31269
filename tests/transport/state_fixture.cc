#include "state_fixture.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <sstream>

namespace parasim::transport::testing {
namespace {

namespace idl = parasim::idl;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A number in [0, 1) that depends on the text, so that sessions get different values.
double Salt(const std::string& text) {
  return static_cast<double>(std::hash<std::string>{}(text) % 100000) / 100000.0;
}

template <typename T>
void Compare(std::vector<std::string>& out, const std::string& name, const T& a, const T& b) {
  if (a == b) return;
  std::ostringstream s;
  s.precision(17);
  s << name << ": " << a << " != " << b;
  out.push_back(s.str());
}

void CompareDouble(std::vector<std::string>& out, const std::string& name, double a, double b) {
  if (SameBits(a, b)) return;
  std::ostringstream s;
  s.precision(17);
  s << name << ": " << a << " != " << b;
  out.push_back(s.str());
}

}  // namespace

idl::State MakeState(const std::string& server_id, const std::string& session_id,
                     unsigned long long seq) {
  const double k = Salt(server_id + "/" + session_id) + static_cast<double>(seq) * 1e-3;
  idl::State s;
  s.server_id(server_id);
  s.session_id(session_id);
  s.run(static_cast<uint32_t>(3 + seq % 5));
  s.seq(seq);
  s.sim_time_s(12.5 + k);
  s.wall_time_ns(INT64_C(1700000000123456789) + static_cast<std::int64_t>(seq));
  s.north_m(-1234.25 - k);
  s.east_m(567.125 + k);
  s.altitude_m(3048.0 - k);
  s.v_north_m_s(-3.5 - k);
  s.v_east_m_s(1.75 + k);
  s.v_down_m_s(62.0 + k);
  s.airspeed_m_s(63.5 + k);
  s.e0(0.9238795325112867 - k * 1e-3);
  s.e1(0.1 + k * 1e-3);
  s.e2(-0.2 - k * 1e-3);
  s.e3(0.3 + k * 1e-3);
  s.roll_deg(-5.0 - k);
  s.pitch_deg(-80.0 + k);
  s.yaw_deg(179.0 - k);
  s.p_deg_s(1.0 + k);
  s.q_deg_s(-2.0 - k);
  s.r_deg_s(3.0 + k);
  s.alpha_deg(4.0 + k);
  s.beta_deg(-0.5 - k);
  s.flight_path_deg(-88.0 + k);
  s.load_factor_g(2.75 + k);
  const std::size_t count = 1 + (std::hash<std::string>{}(session_id) + seq) % 8;
  for (std::size_t i = 0; i < count; ++i) {
    idl::ParachuteState p;
    p.name("chute_" + std::to_string(i) + "_" + session_id);
    p.stage(static_cast<short>(i) - 1);
    p.status(static_cast<idl::ParachuteStatus>(i % 4));
    p.drag_area_m2(10.0 * static_cast<double>(i + 1) + k);
    p.drag_N(1000.0 * static_cast<double>(i + 1) + k);
    p.riser_force_N(900.0 * static_cast<double>(i + 1) + k);
    p.canopy_alpha_deg(2.5 * static_cast<double>(i + 1) + k);
    p.canopy_roll_deg(-1.5 * static_cast<double>(i + 1) - k);
    p.canopy_pitch_deg(-70.0 + static_cast<double>(i) + k);
    p.canopy_yaw_deg(170.0 - static_cast<double>(i) - k);
    p.bridle_force_N(800.0 * static_cast<double>(i + 1) + k);
    s.parachutes().push_back(p);
  }
  return s;
}

std::vector<std::string> StateDifferences(const idl::State& a, const idl::State& b) {
  std::vector<std::string> out;
  Compare(out, "server_id", a.server_id().to_string(), b.server_id().to_string());
  Compare(out, "session_id", a.session_id().to_string(), b.session_id().to_string());
  Compare(out, "run", a.run(), b.run());
  Compare(out, "seq", a.seq(), b.seq());
  CompareDouble(out, "sim_time_s", a.sim_time_s(), b.sim_time_s());
  Compare(out, "wall_time_ns", a.wall_time_ns(), b.wall_time_ns());
  CompareDouble(out, "north_m", a.north_m(), b.north_m());
  CompareDouble(out, "east_m", a.east_m(), b.east_m());
  CompareDouble(out, "altitude_m", a.altitude_m(), b.altitude_m());
  CompareDouble(out, "v_north_m_s", a.v_north_m_s(), b.v_north_m_s());
  CompareDouble(out, "v_east_m_s", a.v_east_m_s(), b.v_east_m_s());
  CompareDouble(out, "v_down_m_s", a.v_down_m_s(), b.v_down_m_s());
  CompareDouble(out, "airspeed_m_s", a.airspeed_m_s(), b.airspeed_m_s());
  CompareDouble(out, "e0", a.e0(), b.e0());
  CompareDouble(out, "e1", a.e1(), b.e1());
  CompareDouble(out, "e2", a.e2(), b.e2());
  CompareDouble(out, "e3", a.e3(), b.e3());
  CompareDouble(out, "roll_deg", a.roll_deg(), b.roll_deg());
  CompareDouble(out, "pitch_deg", a.pitch_deg(), b.pitch_deg());
  CompareDouble(out, "yaw_deg", a.yaw_deg(), b.yaw_deg());
  CompareDouble(out, "p_deg_s", a.p_deg_s(), b.p_deg_s());
  CompareDouble(out, "q_deg_s", a.q_deg_s(), b.q_deg_s());
  CompareDouble(out, "r_deg_s", a.r_deg_s(), b.r_deg_s());
  CompareDouble(out, "alpha_deg", a.alpha_deg(), b.alpha_deg());
  CompareDouble(out, "beta_deg", a.beta_deg(), b.beta_deg());
  CompareDouble(out, "flight_path_deg", a.flight_path_deg(), b.flight_path_deg());
  CompareDouble(out, "load_factor_g", a.load_factor_g(), b.load_factor_g());
  Compare(out, "parachutes.size", a.parachutes().size(), b.parachutes().size());
  const std::size_t n = std::min(a.parachutes().size(), b.parachutes().size());
  for (std::size_t i = 0; i < n; ++i) {
    const idl::ParachuteState& pa = a.parachutes()[i];
    const idl::ParachuteState& pb = b.parachutes()[i];
    const std::string at = "parachutes[" + std::to_string(i) + "].";
    Compare(out, at + "name", pa.name().to_string(), pb.name().to_string());
    Compare(out, at + "stage", pa.stage(), pb.stage());
    Compare(out, at + "status", static_cast<int>(pa.status()), static_cast<int>(pb.status()));
    CompareDouble(out, at + "drag_area_m2", pa.drag_area_m2(), pb.drag_area_m2());
    CompareDouble(out, at + "drag_N", pa.drag_N(), pb.drag_N());
    CompareDouble(out, at + "riser_force_N", pa.riser_force_N(), pb.riser_force_N());
    CompareDouble(out, at + "canopy_alpha_deg", pa.canopy_alpha_deg(), pb.canopy_alpha_deg());
    CompareDouble(out, at + "canopy_roll_deg", pa.canopy_roll_deg(), pb.canopy_roll_deg());
    CompareDouble(out, at + "canopy_pitch_deg", pa.canopy_pitch_deg(), pb.canopy_pitch_deg());
    CompareDouble(out, at + "canopy_yaw_deg", pa.canopy_yaw_deg(), pb.canopy_yaw_deg());
    CompareDouble(out, at + "bridle_force_N", pa.bridle_force_N(), pb.bridle_force_N());
  }
  return out;
}

}  // namespace parasim::transport::testing
