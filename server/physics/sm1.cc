#include "physics/sm1.h"

#include <algorithm>
#include <cmath>

#include "physics/earth.h"
#include "physics/inverse_trig.h"
#include "physics/quaternion.h"
#include "physics/riser.h"

namespace parasim::physics {

namespace {
constexpr double kStandardGravity_m_s2 = 9.80665;
using L = Sm1StateLayout;
}  // namespace

Sm1Model::Sm1Model(Sm1Parameters parameters)
    : parameters_(std::move(parameters)),
      reference_area_m2_(M_PI * parameters_.reference_diameter_m *
                         parameters_.reference_diameter_m / 4) {
  layout_.parachute_count = static_cast<int>(parameters_.parachutes.size());
  const PayloadAeroOptions& o = parameters_.aero_options;
  const double d = parameters_.reference_diameter_m;
  if (o.area_m2 > 0) reference_area_m2_ = o.area_m2;
  span_m_ = o.span_m > 0 ? o.span_m : d;
  chord_m_ = o.chord_m > 0 ? o.chord_m : d;
  // Defaults give b = c = d exactly: the products below are those of the paper's d / V form.
  rate_span_m_ = o.half_length_rates ? 0.5 * span_m_ : span_m_;
  rate_chord_m_ = o.half_length_rates ? 0.5 * chord_m_ : chord_m_;
}

void Sm1Model::ComputePayloadKinematics(const double* y, Sm1Quantities* out) {
  Sm1Quantities& Q = *out;
  // 1. Kinematics. The DCM is that of the normalised quaternion, so that a small norm drift
  // between restarts never scales forces.
  Q.C_BE = EarthToBodyNormalised(Eigen::Map<const Eigen::Vector4d>(y + L::kE0));
  Q.v_B_m_s = Eigen::Map<const Eigen::Vector3d>(y + L::kU);
  Q.w_B_rad_s = Eigen::Map<const Eigen::Vector3d>(y + L::kP);
  Q.v_E_m_s = Q.C_BE.transpose() * Q.v_B_m_s;
}

void Sm1Model::ComputePayloadState(const double* y, const Sm1Mode& mode,
                                   const Eigen::Vector3d& gust_E_m_s, Sm1Quantities* out) const {
  const Sm1Parameters& P = parameters_;
  Sm1Quantities& Q = *out;
  ComputePayloadKinematics(y, out);

  if (P.round_earth) {
    // Round Earth: the quaternion is ECEF to body; re-express everything in local NED so that
    // the stages below are those of the flat Earth (C_BE = C_BN, v_E Earth-relative in NED).
    Q.C_BF = Q.C_BE;
    Q.r_F_m = Eigen::Map<const Eigen::Vector3d>(y + L::kNorth);
    Q.geodetic = EcefToGeodetic(Q.r_F_m, P.earth.ellipsoid);
    const Eigen::Matrix3d C_NF = EcefToNed(Q.geodetic.latitude_rad, Q.geodetic.longitude_rad);
    const Eigen::Vector3d omega_F = EarthRateEcef(P.earth);
    Q.r_rate_F_m_s = Q.C_BF.transpose() * Q.v_B_m_s - omega_F.cross(Q.r_F_m);
    Q.earth_rate_B_rad_s = Q.C_BF * omega_F;
    Q.v_E_m_s = C_NF * Q.r_rate_F_m_s;
    Q.C_BE = Q.C_BF * C_NF.transpose();
    Q.gravity_N_m_s2 = C_NF * GravitationEcef(Q.r_F_m, P.earth);
  }

  // 2. Environment.
  Q.altitude_m = P.round_earth ? Q.geodetic.altitude_m : -y[L::kDown];
  Q.air = Q.air_at_last_altitude.At(*P.atmosphere, Q.altitude_m);
  Q.wind_E_m_s = P.wind.VelocityE(Q.altitude_m) + gust_E_m_s;
  Q.gravity_m_s2 = P.round_earth ? Q.gravity_N_m_s2.norm() : P.gravity_m_s2;
  if (P.inverse_square_gravity && !P.round_earth) {
    const double ratio = P.earth_radius_m / (P.earth_radius_m + Q.altitude_m);
    Q.gravity_m_s2 *= ratio * ratio;
  }
  double mass_kg = mode.mass.mass_kg;
  for (const MassRamp& ramp : P.mass_ramps) {
    const double span = ramp.start_altitude_m - ramp.end_altitude_m;
    const double done = std::clamp((ramp.start_altitude_m - Q.altitude_m) / span, 0.0, 1.0);
    mass_kg += done * ramp.delta_mass_kg;
  }
  Q.mass_kg = mass_kg;
  Q.inertia_kg_m2 = mode.mass.inertia_kg_m2 * (mass_kg / mode.mass.mass_kg);

  Q.v_air_E_m_s = Q.v_E_m_s - Q.wind_E_m_s;
  Q.v_air_B_m_s = Q.C_BE * Q.v_air_E_m_s;
  const double V = Q.v_air_B_m_s.norm();
  Q.airspeed_m_s = V;
  // sin(gamma_air) = -V_down / V (|v_air_E| = V: a rotation keeps the norm); 0 at rest, where
  // atan2(0, 0) = 0 would give the same.
  Q.sin_air_flight_path = V > 0 ? -Q.v_air_E_m_s[2] / V : 0.0;
}

void Sm1Model::CompleteOutputAngles(Sm1Quantities* out) {
  Sm1Quantities& Q = *out;
  const double V = Q.airspeed_m_s;
  // beta = asin(v / V) as atan2(v, sqrt(u^2 + w^2)): the same angle, accurate near +-90 deg.
  const Eigen::Vector3d& v_air = Q.v_air_B_m_s;
  Q.beta_rad =
      V > 0 ? FastAtan2(v_air[1], std::sqrt(v_air[0] * v_air[0] + v_air[2] * v_air[2])) : 0.0;
  Q.flight_path_rad = FastAtan2(
      -Q.v_E_m_s[2], std::sqrt(Q.v_E_m_s[0] * Q.v_E_m_s[0] + Q.v_E_m_s[1] * Q.v_E_m_s[1]));
}

double Sm1Model::PitchPlaneAlphaRad(const Eigen::Vector3d& v_air_B_m_s) {
  return WrapTwoPi(FastAtan2(v_air_B_m_s[2], v_air_B_m_s[0]));
}

double Sm1Model::AirFlightPathRad(const Sm1Quantities& Q) {
  return FastAtan2(-Q.v_air_E_m_s[2], std::hypot(Q.v_air_E_m_s[0], Q.v_air_E_m_s[1]));
}

void Sm1Model::ComputeQuantities(double t_s, const double* y, const Sm1Mode& mode,
                                 Sm1Quantities* out) const {
  const Sm1Parameters& P = parameters_;
  Sm1Quantities& Q = *out;
  ComputePayloadState(y, mode, Eigen::Vector3d::Zero(), out);
  Q.alpha_rad = PitchPlaneAlphaRad(Q.v_air_B_m_s);
  const double u = Q.v_air_B_m_s[0], v = Q.v_air_B_m_s[1], w = Q.v_air_B_m_s[2];
  const double V = Q.airspeed_m_s;

  // 3. Aerodynamics (MODEL.md, "SM1: Payload"). Forces 1/2 rho V S (V C + C_q q d), moments
  // times d. The lateral plane takes the longitudinal table by symmetry of the axisymmetric
  // body: rotating the pitch plane by -90 deg about x maps z to y, y to -z and q to -r, so at
  // the lateral plane's angle alpha_lat = atan2(v, sign(u) sqrt(u^2 + w^2)) (180 deg - beta for a
  // capsule flying heat shield first): C_Y = C_Z, C_Yr = -C_Zq, C_N = -C_M, C_Nr = C_Mq, C_l = 0.
  // Moments use b (roll, yaw) and c (pitch), rates p b_r / V, q c_r / V, r b_r / V with b_r, c_r
  // the lengths or their halves (PayloadAeroOptions); by default b = c = b_r = c_r = d.
  const PayloadAeroOptions& o = P.aero_options;
  const double b = span_m_, c = chord_m_, b_r = rate_span_m_, c_r = rate_chord_m_;
  const double qbar_S = 0.5 * Q.air.density_kg_m3 * V * reference_area_m2_;  // 1/2 rho V S
  const double p_rate = Q.w_B_rad_s[0], q_rate = Q.w_B_rad_s[1], r_rate = Q.w_B_rad_s[2];
  Eigen::Vector3d force_B, moment_ref_B;
  Q.table_alpha_rad = 0;
  if (P.aero_2d) {
    // A 2-D table (aero_table_2d.h): the coupled coefficients at the flight's (alpha, beta),
    // beta = asin(v / V), with the same normalisation as the symmetry rule below.
    const double beta = V > 0 ? FastAtan2(v, std::hypot(u, w)) : 0.0;
    const CoupledCoefficients k = P.aero_2d->Evaluate(Q.alpha_rad, beta);
    force_B = Eigen::Vector3d(qbar_S * (V * k.cx + k.cxq * q_rate * c_r),
                              qbar_S * (V * k.cy + k.cyr * r_rate * b_r),
                              qbar_S * (V * k.cz + k.czq * q_rate * c_r));
    moment_ref_B = Eigen::Vector3d(qbar_S * b * (V * k.cl + k.clp * p_rate * b_r),
                                   qbar_S * c * (V * k.cm + k.cmq * q_rate * c_r),
                                   qbar_S * b * (V * k.cn + k.cnr * r_rate * b_r));
  } else {
    const LongitudinalCoefficients lon = P.aero.Evaluate(Q.alpha_rad);
    const double alpha_lat = FastAtan2(v, std::copysign(std::hypot(u, w), u));
    Q.table_alpha_rad = alpha_lat;
    const LongitudinalCoefficients lat = P.aero.Evaluate(alpha_lat);
    // Lateral columns of the table (docs/tables-format.md) are functions of the pitch-plane
    // alpha, as an aircraft's C_nr(alpha); each replaces the symmetry rule or the constant.
    const LateralColumns& held = P.aero.lateral_columns();
    const LateralDerivatives tab =
        held.any() ? P.aero.EvaluateLateral(Q.alpha_rad) : LateralDerivatives{};
    const double cnr = held.cnr ? tab.cnr : o.cnr ? *o.cnr : lat.cmq;
    const double cd = held.cd ? tab.cd : o.cd;
    const double cy_beta = held.cy_beta ? tab.cy_beta : o.cy_beta;
    const double cl_beta = held.cl_beta ? tab.cl_beta : o.cl_beta;
    const double cn_beta = held.cn_beta ? tab.cn_beta : o.cn_beta;
    force_B = Eigen::Vector3d(qbar_S * (V * lon.cx + lon.cxq * q_rate * c_r),
                              qbar_S * (V * lat.cz - lat.czq * r_rate * b_r),
                              qbar_S * (V * lon.cz + lon.czq * q_rate * c_r));
    moment_ref_B = Eigen::Vector3d(qbar_S * b * (lon.clp * p_rate * b_r),
                                   qbar_S * c * (V * lon.cm + lon.cmq * q_rate * c_r),
                                   qbar_S * b * (-V * lat.cm + cnr * r_rate * b_r));
    if (cd != 0 || cy_beta != 0 || cl_beta != 0 || cn_beta != 0) {
      // Drag along the air velocity: 1/2 rho V S C_D (u, v, w), of magnitude 1/2 rho V^2 S C_D
      // at any attitude. Sideslip derivatives at beta = asin(v / V).
      const double beta = V > 0 ? FastAtan2(v, std::hypot(u, w)) : 0.0;
      force_B -= (qbar_S * cd) * Q.v_air_B_m_s;
      force_B[1] += qbar_S * V * cy_beta * beta;
      moment_ref_B[0] += qbar_S * V * b * cl_beta * beta;
      moment_ref_B[2] += qbar_S * V * b * cn_beta * beta;
    }
  }
  // Transfer from the reference CG to the current CG: M_cg = M_ref + (r_ref - r_cg) x F.
  Q.aero_force_B_N = force_B;
  Q.aero_moment_B_Nm = moment_ref_B + (P.aero_reference_cg_B_m - mode.mass.cg_B_m).cross(force_B);

  // 4. Suspension (MODEL.md, "Riser" and "Parachute (SM1)").
  Q.parachutes.resize(P.parachutes.size());
  Q.riser_force_B_N.setZero();
  Q.riser_moment_B_Nm.setZero();
  const Eigen::Matrix3d& C_B_state = P.round_earth ? Q.C_BF : Q.C_BE;
  const Eigen::Vector3d down_B = Q.C_BE.col(2);  // C_BE is NED to body over either Earth
  const double altitude_rate_m_s = -Q.v_E_m_s[2];
  const double density_rate = Q.air.density_gradient_kg_m4 * altitude_rate_m_s;
  for (size_t i = 0; i < P.parachutes.size(); ++i) {
    const Sm1ParachuteParameters& chute = P.parachutes[i];
    const ParachuteMode& m = mode.parachutes[i];
    ParachuteQuantities& pq = Q.parachutes[i];
    pq = ParachuteQuantities{};
    if (!m.active()) continue;
    const double separation = y[L::Separation(static_cast<int>(i))];
    const double Vp = y[L::ParachuteSpeed(static_cast<int>(i))];
    pq.speed_m_s = Vp;
    pq.elongation_m = separation - chute.unstretched_length_m;
    const int index = static_cast<int>(i);
    pq.direction_B = RiserDirectionB(index, y, C_B_state, Q.v_air_B_m_s, V);
    pq.elongation_rate_m_s =
        RiserEndSpeedM_s(index, pq.direction_B, Q.v_air_B_m_s, V, Q.w_B_rad_s, mode.mass) - Vp;
    pq.sin_path_angle = -pq.direction_B.dot(down_B);
    if (chute.direction == RiserDirection::kTrailing) {
      // MODEL.md, "Riser": the parachute moves along its riser, so the chord from it to P turns
      // only with P's motion across it, at P's transverse air-relative speed over the chord's
      // length (held above a hundredth of l_0: a parachute that overtakes its payload has no
      // direction worth the name).
      const Eigen::Vector3d v_P_B =
          AttachmentAirVelocityB(index, Q.v_air_B_m_s, Q.w_B_rad_s, mode.mass);
      const Eigen::Vector3d across_B = v_P_B - pq.direction_B.dot(v_P_B) * pq.direction_B;
      const double chord_m = std::max(separation, 1e-2 * chute.unstretched_length_m);
      pq.direction_rate_F = C_B_state.transpose() * across_B / chord_m;
    }
    const double fraction = DragAreaFraction(m.fill, t_s);
    pq.drag_area_m2 = chute.full_drag_area_m2 * fraction;
    pq.drag_N =
        0.5 * Q.air.density_kg_m3 * Vp * std::abs(Vp) * pq.drag_area_m2 * chute.wake_efficiency;
    // Added mass, eq. 10, per unit density (the canopy geometry is frozen) ...
    const double added_per_density = AddedMassKg(chute.canopy_count, chute.porosity, 1.0,
                                                 chute.inflated_radius_m, chute.inflated_height_m);
    if (chute.added_mass_follows_inflation) {
      // ... or, if asked, growing with the inflated volume, ~ (drag-area fraction)^(3/2).
      const double rate = DragAreaFractionRate(m.fill, t_s);
      const double f15 = fraction * std::sqrt(fraction);
      pq.added_mass_kg = added_per_density * Q.air.density_kg_m3 * f15;
      pq.added_mass_rate_kg_s =
          added_per_density *
          (density_rate * f15 + Q.air.density_kg_m3 * 1.5 * std::sqrt(fraction) * rate);
    } else {
      pq.added_mass_kg = added_per_density * Q.air.density_kg_m3;
      pq.added_mass_rate_kg_s = added_per_density * density_rate;
    }
    pq.riser_force_N = RiserForceN(m.taut, m.stiffness_N_m, m.damping_N_s_m, pq.elongation_m,
                                   pq.elongation_rate_m_s);
    // The riser pulls the payload towards the parachute, F_R,B = -F_R e_R, at the attachment
    // point; its moment is (r_P - r_CG) x F_R,B. With the stretch measured at P along e_R, the
    // power of this force on the payload, F_R,B . (v + omega x r), and of F_R on the parachute
    // moving along e_R at V_p, F_R V_p, add up to -F_R delta': the riser's work is exactly the
    // spring's and the damper's, however e_R turns.
    const Eigen::Vector3d riser_B = -pq.riser_force_N * pq.direction_B;
    Q.riser_force_B_N += riser_B;
    Q.riser_moment_B_Nm += (chute.attachment_B_m - mode.mass.cg_B_m).cross(riser_B);
  }

  Q.load_factor_g =
      (Q.aero_force_B_N + Q.riser_force_B_N).norm() / (Q.mass_kg * kStandardGravity_m_s2);
}

double Sm1Model::AltitudeM(const double* y) const {
  if (!parameters_.round_earth) return -y[L::kDown];
  return EcefToGeodetic(Eigen::Map<const Eigen::Vector3d>(y + L::kNorth),
                        parameters_.earth.ellipsoid)
      .altitude_m;
}

Eigen::Vector3d Sm1Model::AirVelocityB(const double* y) const {
  const Eigen::Map<const Eigen::Vector3d> v_B(y + L::kU);
  if (parameters_.round_earth) {
    const Eigen::Matrix3d C_BF =
        EarthToBodyNormalised(Eigen::Map<const Eigen::Vector4d>(y + L::kE0));
    const Eigen::Map<const Eigen::Vector3d> r_F(y + L::kNorth);
    const Geodetic g = EcefToGeodetic(r_F, parameters_.earth.ellipsoid);
    const Eigen::Matrix3d C_BN = C_BF * EcefToNed(g.latitude_rad, g.longitude_rad).transpose();
    return v_B - C_BF * EarthRateEcef(parameters_.earth).cross(r_F) -
           C_BN * parameters_.wind.VelocityE(g.altitude_m);
  }
  if (parameters_.wind.calm()) return v_B;
  const Eigen::Matrix3d C_BE = EarthToBodyNormalised(Eigen::Map<const Eigen::Vector4d>(y + L::kE0));
  return v_B - C_BE * parameters_.wind.VelocityE(-y[L::kDown]);
}

Eigen::Matrix3d Sm1Model::StateFrameToBody(const double* y) {
  return EarthToBodyNormalised(Eigen::Map<const Eigen::Vector4d>(y + L::kE0));
}

Eigen::Vector3d Sm1Model::RiserDirectionB(int index, const double* y,
                                          const Eigen::Matrix3d& C_B_state,
                                          const Eigen::Vector3d& v_air_B_m_s,
                                          double airspeed_m_s) const {
  const Sm1ParachuteParameters& chute = parameters_.parachutes[static_cast<size_t>(index)];
  if (chute.direction == RiserDirection::kTrailing) {
    const Eigen::Map<const Eigen::Vector3d> e_F(y + L::RiserDirection(index));
    const double norm = e_F.norm();
    // Normalised on use: e_R' keeps |e_R| = 1 only to the integrator's tolerance.
    if (norm > 0) return C_B_state * (e_F / norm);
  }
  return airspeed_m_s > 0 ? Eigen::Vector3d(v_air_B_m_s / airspeed_m_s) : Eigen::Vector3d(-1, 0, 0);
}

Eigen::Vector3d Sm1Model::AttachmentAirVelocityB(int index, const Eigen::Vector3d& v_air_B_m_s,
                                                 const Eigen::Vector3d& w_B_rad_s,
                                                 const PayloadMass& mass) const {
  const Sm1ParachuteParameters& chute = parameters_.parachutes[static_cast<size_t>(index)];
  return v_air_B_m_s + w_B_rad_s.cross(chute.attachment_B_m - mass.cg_B_m);
}

double Sm1Model::RiserEndSpeedM_s(int index, const Eigen::Vector3d& direction_B,
                                  const Eigen::Vector3d& v_air_B_m_s, double airspeed_m_s,
                                  const Eigen::Vector3d& w_B_rad_s, const PayloadMass& mass) const {
  const Sm1ParachuteParameters& chute = parameters_.parachutes[static_cast<size_t>(index)];
  if (chute.direction == RiserDirection::kFlightPath) {
    // The paper's direction, e_R = v_air / V: the CG's speed along it is V itself.
    if (chute.stretch_reference == RiserStretchReference::kCentreOfGravity || !(airspeed_m_s > 0)) {
      return airspeed_m_s;
    }
    const Eigen::Vector3d arm_B_m = chute.attachment_B_m - mass.cg_B_m;
    return airspeed_m_s + v_air_B_m_s.dot(w_B_rad_s.cross(arm_B_m)) / airspeed_m_s;
  }
  // MODEL.md, "Riser": the attachment point's air-relative velocity is v_air + omega x r_P, and
  // its component along e_R is the rate at which P runs away from the parachute. The riser force
  // acts along e_R at P, so its power on the two bodies is -F_R times exactly this rate, and the
  // energy account closes.
  if (chute.stretch_reference == RiserStretchReference::kCentreOfGravity) {
    return direction_B.dot(v_air_B_m_s);
  }
  return direction_B.dot(AttachmentAirVelocityB(index, v_air_B_m_s, w_B_rad_s, mass));
}

void Sm1Model::AssembleResidual(const double* y, const double* yp, const Sm1Mode& mode,
                                const Sm1Quantities& Q, double* residual) const {
  const Sm1Parameters& P = parameters_;
  Eigen::Map<const Eigen::Vector3d> v_dot(yp + L::kU);
  Eigen::Map<const Eigen::Vector3d> w_dot(yp + L::kP);
  const Eigen::Vector3d& v = Q.v_B_m_s;
  const Eigen::Vector3d& w = Q.w_B_rad_s;
  const double m = Q.mass_kg;

  // Newton in body axes: m (v' + w x v) = F_aero + F_riser + m g C_BE e_z (flat), or
  // + m C_BN g_N with the J2 gravitation (round: v, w inertial, so no apparent forces).
  if (P.round_earth) {
    Eigen::Map<Eigen::Vector3d>(residual + L::kU) = m * (v_dot + w.cross(v)) - Q.aero_force_B_N -
                                                    Q.riser_force_B_N -
                                                    m * (Q.C_BE * Q.gravity_N_m_s2);
  } else {
    Eigen::Map<Eigen::Vector3d>(residual + L::kU) = m * (v_dot + w.cross(v)) - Q.aero_force_B_N -
                                                    Q.riser_force_B_N -
                                                    m * Q.gravity_m_s2 * Q.C_BE.col(2);
  }
  // Euler: I w' + w x (I w) = M.
  Eigen::Map<Eigen::Vector3d>(residual + L::kP) = Q.inertia_kg_m2 * w_dot +
                                                  w.cross(Q.inertia_kg_m2 * w) -
                                                  Q.aero_moment_B_Nm - Q.riser_moment_B_Nm;
  // Quaternion kinematics with norm stabilisation; over a round Earth the quaternion is ECEF to
  // body and turns with the body's rate relative to the Earth, w - C_BF omega.
  const Eigen::Map<const Eigen::Vector4d> e(y + L::kE0);
  const Eigen::Vector3d w_rel = P.round_earth ? Eigen::Vector3d(w - Q.earth_rate_B_rad_s) : w;
  Eigen::Map<Eigen::Vector4d>(residual + L::kE0) =
      Eigen::Map<const Eigen::Vector4d>(yp + L::kE0) -
      QuaternionRate(e, w_rel, P.quaternion_norm_gain_1_s);
  // Position (NED, or ECEF with dr/dt = C_FB v - omega x r) and path length.
  Eigen::Map<Eigen::Vector3d>(residual + L::kNorth) =
      Eigen::Map<const Eigen::Vector3d>(yp + L::kNorth) -
      (P.round_earth ? Q.r_rate_F_m_s : Q.v_E_m_s);
  residual[L::kPath] = yp[L::kPath] - Q.airspeed_m_s;

  // Parachutes along their risers: separation rate, eq. 9 in momentum form,
  // (m_P + m_a) V_p' = F_R - D_P - m_P g sin(gamma_p) - V_p m_a' (gamma_p the climb angle of the
  // parachute's motion along e_R), and the riser's direction.
  for (size_t i = 0; i < P.parachutes.size(); ++i) {
    const int is = L::Separation(static_cast<int>(i));
    const int iv = L::ParachuteSpeed(static_cast<int>(i));
    const int id = L::RiserDirection(static_cast<int>(i));
    if (!mode.parachutes[i].active()) {
      residual[is] = yp[is];
      residual[iv] = yp[iv];
      for (int k = 0; k < 3; ++k) residual[id + k] = yp[id + k];
      continue;
    }
    const Sm1ParachuteParameters& chute = P.parachutes[i];
    const ParachuteQuantities& pq = Q.parachutes[i];
    residual[is] = yp[is] - pq.elongation_rate_m_s;
    for (int k = 0; k < 3; ++k) residual[id + k] = yp[id + k] - pq.direction_rate_F[k];
    const double rate_term =
        chute.keep_added_mass_rate ? pq.speed_m_s * pq.added_mass_rate_kg_s : 0.0;
    residual[iv] = (chute.mass_kg + pq.added_mass_kg) * yp[iv] -
                   (pq.riser_force_N - pq.drag_N -
                    chute.mass_kg * Q.gravity_m_s2 * pq.sin_path_angle - rate_term);
  }
}

void Sm1Model::Residual(double t_s, const double* y, const double* yp, const Sm1Mode& mode,
                        Sm1Quantities* scratch, double* residual) const {
  ComputeQuantities(t_s, y, mode, scratch);
  AssembleResidual(y, yp, mode, *scratch, residual);
}

}  // namespace parasim::physics
