#include "sim/sm1_setup.h"

#include <cmath>

#include "physics/earth.h"
#include "physics/quaternion.h"
#include "physics/riser.h"

namespace parasim::sim {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

physics::PayloadMass MakePayloadMass(const mission::MassProperties& mass) {
  physics::PayloadMass m;
  m.mass_kg = mass.mass_kg;
  m.inertia_kg_m2 = mass.inertia_kg_m2;
  m.cg_B_m = mass.cg_B_m;
  return m;
}

physics::Sm1Parameters MakeSm1Parameters(const mission::Mission& mission) {
  physics::Sm1Parameters p;
  const mission::Vehicle& vehicle = mission.vehicle;
  p.reference_diameter_m = vehicle.aero.reference_diameter_m;
  p.aero = vehicle.aero.table;
  p.aero_2d = vehicle.aero.table_2d;
  p.aero_reference_cg_B_m = vehicle.aero.reference_cg_B_m;
  physics::PayloadAeroOptions& o = p.aero_options;
  o.area_m2 = vehicle.aero.reference_area_m2;
  o.span_m = vehicle.aero.span_m;
  o.chord_m = vehicle.aero.chord_m;
  o.half_length_rates = vehicle.aero.half_length_rates;
  o.cd = vehicle.aero.cd;
  o.cnr = vehicle.aero.cnr;
  o.cy_beta = vehicle.aero.cy_beta;
  o.cl_beta = vehicle.aero.cl_beta;
  o.cn_beta = vehicle.aero.cn_beta;
  for (const mission::AltitudeMassRamp& ramp : vehicle.mass_ramps) {
    p.mass_ramps.push_back({ramp.start_altitude_m, ramp.end_altitude_m, ramp.delta_mass_kg});
  }
  const mission::Environment& env = mission.environment;
  p.atmosphere = env.atmosphere;
  p.wind = env.wind;
  p.gravity_m_s2 = env.gravity_m_s2;
  p.inverse_square_gravity = env.gravity_model == mission::GravityModel::kInverseSquare;
  p.earth_radius_m = env.earth_radius_m;
  if (env.earth.model != mission::EarthModel::kFlat) {
    p.round_earth = true;
    if (env.earth.model == mission::EarthModel::kSphere) {
      p.earth.ellipsoid = physics::Ellipsoid{env.earth.radius_m, 0.0};
    }
    if (!env.earth.j2) p.earth.j2 = 0;
    if (!env.earth.rotating) p.earth.rotation_rad_s = 0;
  }
  for (const mission::Parachute& chute : mission.parachutes) {
    physics::Sm1ParachuteParameters c;
    c.canopy_count = chute.canopy_count;
    c.full_drag_area_m2 = chute.canopy_count * chute.drag_area_m2 * chute.cluster_efficiency;
    c.wake_efficiency = chute.wake_efficiency;
    c.porosity = chute.porosity;
    c.inflated_radius_m = chute.inflated_radius_m;
    c.inflated_height_m = chute.inflated_height_m;
    c.mass_kg = chute.mass_kg;
    c.added_mass_follows_inflation = chute.added_mass_follows_inflation;
    c.keep_added_mass_rate = chute.keep_added_mass_rate;
    c.unstretched_length_m = chute.suspension.unstretched_length_m;
    c.attachment_B_m = chute.suspension.attachment_B_m;
    c.stretch_reference = chute.suspension.stretch_measured_at_cg
                              ? physics::RiserStretchReference::kCentreOfGravity
                              : physics::RiserStretchReference::kAttachmentPoint;
    c.direction = chute.suspension.riser_along_flight_path ? physics::RiserDirection::kFlightPath
                                                           : physics::RiserDirection::kTrailing;
    p.parachutes.push_back(c);
  }
  return p;
}

physics::Sm1Mode MakeInitialMode(const mission::Mission& mission) {
  physics::Sm1Mode mode;
  mode.mass = MakePayloadMass(mission.vehicle.mass);
  for (const mission::Parachute& chute : mission.parachutes) {
    physics::ParachuteMode m;
    m.bridles_left = chute.suspension.bridle_count;
    mode.parachutes.push_back(m);
  }
  return mode;
}

std::vector<double> MakeGivenInitialState(const mission::Mission& mission,
                                          const physics::Sm1Model& model) {
  using L = physics::Sm1StateLayout;
  const mission::InitialState& init = mission.initial;
  std::vector<double> y(static_cast<size_t>(model.layout().size()), 0.0);
  const physics::Quaternion e = physics::QuaternionFromEuler(
      init.euler_deg[0] * kDegToRad, init.euler_deg[1] * kDegToRad, init.euler_deg[2] * kDegToRad);
  const double V = init.airspeed_m_s;
  const double gamma = init.flight_path_angle_deg * kDegToRad;
  const double psi = init.heading_deg * kDegToRad;
  const Eigen::Vector3d v_air_E(V * std::cos(gamma) * std::cos(psi),
                                V * std::cos(gamma) * std::sin(psi), -V * std::sin(gamma));
  const Eigen::Vector3d v_E = v_air_E + mission.environment.wind.VelocityE(init.altitude_m);
  const Eigen::Vector3d v_B = physics::EarthToBody(e) * v_E;
  for (int i = 0; i < 3; ++i) {
    y[L::kU + i] = v_B[i];
    y[L::kP + i] = init.body_rates_rad_s[i];
  }
  if (model.parameters().round_earth) {
    // Round Earth: position in ECEF, the attitude ECEF to body (C_BF = C_BN C_NF), the velocity
    // inertial, v = C_BN v_E + C_BF (omega x r); the body rates given are inertial.
    const physics::RoundEarth& earth = model.parameters().earth;
    const physics::Geodetic g{init.latitude_deg * kDegToRad, init.longitude_deg * kDegToRad,
                              init.altitude_m};
    const Eigen::Vector3d r_F = physics::GeodeticToEcef(g, earth.ellipsoid);
    const Eigen::Matrix3d C_NF = physics::EcefToNed(g.latitude_rad, g.longitude_rad);
    const Eigen::Matrix3d C_BF = physics::EarthToBody(e) * C_NF;
    const physics::Quaternion e_F = physics::QuaternionFromEarthToBody(C_BF);
    const Eigen::Vector3d v_inertial_B = v_B + C_BF * physics::EarthRateEcef(earth).cross(r_F);
    for (int i = 0; i < 3; ++i) {
      y[L::kU + i] = v_inertial_B[i];
      y[L::kNorth + i] = r_F[i];
    }
    for (int i = 0; i < 4; ++i) y[L::kE0 + i] = e_F[i];
    return y;
  }
  for (int i = 0; i < 4; ++i) y[L::kE0 + i] = e[i];
  y[L::kNorth] = init.north_m;
  y[L::kEast] = init.east_m;
  y[L::kDown] = -init.altitude_m;
  return y;
}

}  // namespace parasim::sim
