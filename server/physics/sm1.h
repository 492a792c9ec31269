// SM1: a 6-DOF payload, parachutes on the payload's flight path, elastic risers
// (MODEL.md, "SM1"; Guglieri 2012, section 3).
//
// The model is a const object (parameters); the mode (mass properties and each parachute's
// discrete state) changes only at events; the state y, y' lives in the integrator. The residual
// F(t, y, y') = 0 is assembled in named stages, each computing a part of Sm1Quantities:
//   1. kinematics      y -> attitude matrix, air-relative velocity, V, alpha, beta, gamma
//   2. environment     altitude -> air properties, wind, gravity
//   3. aerodynamics    -> payload aero force and moment about the current CG (tables at the
//                         reference CG, lateral plane by symmetry)
//   4. suspension      -> per parachute drag area, drag, added mass, riser force; the risers'
//                         force and moment on the payload
//   5. dynamics        y, y', quantities -> residual rows
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "physics/aero_table.h"
#include "physics/aero_table_2d.h"
#include "physics/angles.h"
#include "physics/atmosphere.h"
#include "physics/earth.h"
#include "physics/parachute.h"
#include "physics/sm1_state.h"
#include "physics/wind.h"

namespace parasim::physics {

struct PayloadMass {
  double mass_kg = 1;
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Identity();  ///< about the CG, body axes
  Eigen::Vector3d cg_B_m = Eigen::Vector3d::Zero();             ///< from the body origin
};

/// Where SM1 measures the riser's stretch (MODEL.md, "Riser").
enum class RiserStretchReference {
  /// Between the attachment point P and the parachute: P's motion from the capsule's rotation
  /// (omega x r_P) stretches the spring and works the damper, so the riser's torque has an energy
  /// account. The default.
  kAttachmentPoint,
  /// Between the CG and the parachute (delta' = V_c - V_p), as in Guglieri 2012, eq. 1: kept to
  /// reproduce the paper's figures. Its torque on the capsule is a follower torque that does work
  /// no spring stores; under the mains it drives a large pitch limit cycle.
  kCentreOfGravity,
};

/// The direction the SM1 riser pulls along (MODEL.md, "Riser"; physics/README.md).
enum class RiserDirection {
  /// The chord from the parachute to the attachment point P. The parachute moves along its
  /// riser, so the chord turns only as P moves across it: e_R' = (I - e_R e_R^T) v_P / d. The
  /// capsule's swing therefore turns the riser by about l theta / d, as a real riser of length d
  /// turns. The default.
  kTrailing,
  /// Along the payload's air-relative velocity at every instant, as in Guglieri 2012 ("the
  /// parachute trajectory in the SM1 model is aligned instantly with the velocity vector"):
  /// kept to reproduce the paper. The riser then turns with every wobble of the flight path, so
  /// its restoring torque acts on the angle of attack, and a blunt capsule's negative lift slope
  /// feeds its swing (docs/ard-reference.md).
  kFlightPath,
};

struct Sm1ParachuteParameters {
  int canopy_count = 1;
  double full_drag_area_m2 = 0;  ///< (C_D S)_0 of the cluster incl. cluster efficiency
  double wake_efficiency = 1;
  double porosity = 0;
  double inflated_radius_m = 0;
  double inflated_height_m = 0;
  double mass_kg = 0;  ///< m_P
  bool added_mass_follows_inflation = false;
  bool keep_added_mass_rate = true;
  double unstretched_length_m = 0;  ///< l_0
  Eigen::Vector3d attachment_B_m = Eigen::Vector3d::Zero();
  RiserStretchReference stretch_reference = RiserStretchReference::kAttachmentPoint;
  RiserDirection direction = RiserDirection::kTrailing;
};

/// A payload mass change spread linearly over a descending altitude range; inertia scales with
/// mass (MODEL.md, "Events and the mission table").
struct MassRamp {
  double start_altitude_m = 0;
  double end_altitude_m = 0;
  double delta_mass_kg = 0;
};

/// What the axisymmetric pitch-plane table cannot say about a body (MODEL.md, "SM1: Payload";
/// the NASA check cases' brick and sphere, NASA/TM-2015-218675). Every default leaves the
/// table's aerodynamics exactly as they were.
struct PayloadAeroOptions {
  double area_m2 = 0;  ///< S; 0: pi d^2 / 4
  double span_m = 0;   ///< b, for the roll and yaw moments and the p, r rates; 0: d
  double chord_m = 0;  ///< c, for the pitching moment and the q rate; 0: d
  /// Rates as p b / 2V, q c / 2V, r b / 2V (aircraft practice) instead of p d / V (the paper's).
  bool half_length_rates = false;
  /// Drag along the air-relative velocity, F = -1/2 rho V S C_D v_air (a sphere's): independent
  /// of attitude, so no sideslip can inflate it.
  double cd = 0;
  /// Yaw damping C_nr of its own (else C_Mq of the lateral plane, by symmetry).
  std::optional<double> cnr;
  /// Sideslip derivatives per radian of beta = asin(v / V) (else 0).
  double cy_beta = 0, cl_beta = 0, cn_beta = 0;

  bool any_extra() const { return cd != 0 || cy_beta != 0 || cl_beta != 0 || cn_beta != 0; }
};

struct Sm1Parameters {
  double reference_diameter_m = 1;
  PayloadAeroOptions aero_options;
  std::vector<MassRamp> mass_ramps;
  AeroTable aero;
  /// If set, the coupled coefficients at (alpha, beta) replace `aero` and its two-plane symmetry
  /// rule (and the sideslip and drag options, which a 2-D table states itself).
  std::shared_ptr<const AeroTable2D> aero_2d;
  Eigen::Vector3d aero_reference_cg_B_m = Eigen::Vector3d::Zero();
  std::shared_ptr<const Atmosphere> atmosphere;
  WindProfile wind;
  double gravity_m_s2 = 9.80665;
  bool inverse_square_gravity = false;
  double earth_radius_m = 6356766.0;
  /// false: flat Earth, NED inertial, position in NED, the quaternion NED to body (every
  /// existing result). true: position in ECEF (state slots x, y, z), the quaternion ECEF to
  /// body, the velocity and rates inertial, gravity and rotation from `earth` (physics/README.md,
  /// "Round Earth").
  bool round_earth = false;
  RoundEarth earth;
  double quaternion_norm_gain_1_s = 1.0;
  std::vector<Sm1ParachuteParameters> parachutes;
};

enum class CanopyStatus { kStowed, kInflating, kOpen, kReleased };

/// Discrete state of one parachute; changes only at events.
struct ParachuteMode {
  CanopyStatus status = CanopyStatus::kStowed;
  int stage = -1;  ///< index of the reefing stage in progress (-1: none)
  StageFill fill;  ///< the stage in progress
  bool taut = false;
  double stiffness_N_m = 0;  ///< k of the load path (eq. 2) with the bridles left
  double damping_N_s_m = 0;  ///< c (eq. 3 or given)
  int bridles_left = 0;
  /// SM2: bit e is set while suspension element e is taut (0 the riser, 1 + i bridle i).
  std::uint32_t taut_elements = 0;

  bool active() const {
    return status == CanopyStatus::kInflating || status == CanopyStatus::kOpen;
  }
};

struct Sm1Mode {
  PayloadMass mass;
  std::vector<ParachuteMode> parachutes;
};

struct ParachuteQuantities {
  double drag_area_m2 = 0;          ///< (C_D S)(t) eta-free, cluster
  double drag_N = 0;                ///< D_P
  double added_mass_kg = 0;         ///< m_a
  double added_mass_rate_kg_s = 0;  ///< m_a'
  /// delta = d - l_0, d the separation state (attachment point to parachute along the riser)
  double elongation_m = 0;
  /// delta' = V_P - V_p: V_P the attachment point's air-relative speed along the riser,
  /// e_R . (v_air + omega x (r_P - r_CG)) (e_R . v_air with the paper's CG reference)
  double elongation_rate_m_s = 0;
  /// e_R in body axes: the unit vector from the parachute to the attachment point (the way P
  /// runs away from it); the riser pulls the payload along -e_R.
  Eigen::Vector3d direction_B = Eigen::Vector3d(-1, 0, 0);
  /// e_R' in the state's Earth frame (0 unless the direction is kTrailing).
  Eigen::Vector3d direction_rate_F = Eigen::Vector3d::Zero();
  /// sin of the climb angle of the parachute's own motion, along e_R (the gravity term of eq. 9)
  double sin_path_angle = 0;
  double riser_force_N = 0;  ///< F_R >= 0
  double speed_m_s = 0;      ///< V_p
};

/// Everything the residual and the outputs need, computed from (t, y, mode) alone.
struct Sm1Quantities {
  // 1. kinematics
  Eigen::Matrix3d C_BE;         ///< Earth to body
  Eigen::Vector3d v_B_m_s;      ///< inertial velocity, body axes
  Eigen::Vector3d w_B_rad_s;    ///< body rates
  Eigen::Vector3d v_E_m_s;      ///< inertial velocity, NED
  Eigen::Vector3d v_air_B_m_s;  ///< air-relative velocity, body axes
  Eigen::Vector3d v_air_E_m_s;  ///< air-relative velocity, NED
  double airspeed_m_s = 0;      ///< V
  /// atan2(w, u) in [0, 2 pi) (PitchPlaneAlphaRad): set by SM1's ComputeQuantities, whose
  /// aerodynamics use it; for SM2, whose aerodynamics use the total angle of attack, an output
  /// angle that ComputeQuantities leaves alone.
  double alpha_rad = 0;
  double sin_air_flight_path = 0;  ///< sin(gamma) of the air-relative velocity (parachute eq.)
  /// The angle the payload's 1-D table was looked up at besides alpha_rad, for the table's range
  /// watch: SM1's lateral-plane angle (sm1.cc), SM2's total angle of attack (sm2.cc); 0 with a
  /// 2-D table.
  double table_alpha_rad = 0;
  // Angles for outputs only, filled by CompleteOutputAngles (the residual needs none of them,
  // and their inverse trigonometric functions were a tenth of an SM2 evaluation).
  double beta_rad = 0;         ///< asin(v / V)
  double flight_path_rad = 0;  ///< gamma of the inertial velocity, positive climbing
  // 2. environment
  double altitude_m = 0;
  AirProperties air;
  AirAtLastAltitude air_at_last_altitude;  ///< what `air` is computed with
  Eigen::Vector3d wind_E_m_s;
  double gravity_m_s2 = 0;
  double mass_kg = 0;             ///< payload mass with the altitude ramps applied
  Eigen::Matrix3d inertia_kg_m2;  ///< scaled with mass by the ramps
  // 3. aerodynamics, about the current CG
  Eigen::Vector3d aero_force_B_N;
  Eigen::Vector3d aero_moment_B_Nm;
  // 4. suspension
  std::vector<ParachuteQuantities> parachutes;
  Eigen::Vector3d riser_force_B_N;
  Eigen::Vector3d riser_moment_B_Nm;
  // derived
  double load_factor_g = 0;  ///< |aero + riser force| / (m g0)
  // Round Earth only (Sm1Parameters::round_earth): there C_BE is NED to body and v_E_m_s the
  // velocity relative to the Earth in NED; these hold the rest.
  Eigen::Matrix3d C_BF;                ///< ECEF to body (the state's quaternion)
  Eigen::Vector3d r_F_m;               ///< position, ECEF
  Geodetic geodetic;                   ///< of r_F_m
  Eigen::Vector3d gravity_N_m_s2;      ///< gravitation, NED
  Eigen::Vector3d earth_rate_B_rad_s;  ///< the Earth's rotation, body axes
  Eigen::Vector3d r_rate_F_m_s;        ///< dr_F/dt = C_FB v_B - omega x r_F
};

class Sm1Model {
 public:
  explicit Sm1Model(Sm1Parameters parameters);

  const Sm1Parameters& parameters() const { return parameters_; }
  Sm1StateLayout layout() const { return layout_; }

  /// Stage 1 alone (payload kinematics: C_BE, v_B, w_B, v_E), what SM2's suspension needs.
  static void ComputePayloadKinematics(const double* y, Sm1Quantities* quantities);

  /// Stages 1-2 alone (payload kinematics, environment, mass), with a gust added to the
  /// mission's steady wind; SM2 builds on them.
  void ComputePayloadState(const double* y, const Sm1Mode& mode, const Eigen::Vector3d& gust_E_m_s,
                           Sm1Quantities* quantities) const;

  /// The output-only angles of quantities already computed (beta, flight-path angle).
  static void CompleteOutputAngles(Sm1Quantities* quantities);
  /// atan2(w, u) of an air-relative velocity in body axes, wrapped into [0, 2 pi).
  static double PitchPlaneAlphaRad(const Eigen::Vector3d& v_air_B_m_s);
  /// gamma of the air-relative velocity, positive climbing (trim reports it).
  static double AirFlightPathRad(const Sm1Quantities& quantities);

  /// Stages 1-4. quantities->parachutes must have one entry per parachute (resized if not).
  void ComputeQuantities(double t_s, const double* y, const Sm1Mode& mode,
                         Sm1Quantities* quantities) const;

  /// Stage 5: the residual rows F(t, y, y') from precomputed quantities.
  void AssembleResidual(const double* y, const double* yp, const Sm1Mode& mode,
                        const Sm1Quantities& quantities, double* residual) const;

  /// The payload's air-relative velocity in body axes alone (kinematics and wind, no atmosphere
  /// or aerodynamics): what the riser switching functions need, cheaply, at every step.
  Eigen::Vector3d AirVelocityB(const double* y) const;

  /// e_R of parachute `index` in body axes (unit; from the parachute to the attachment point):
  /// the state's direction through C_B_state (the quaternion's Earth frame to body), or the
  /// air-relative velocity's with the paper's kFlightPath (and while the state holds none).
  Eigen::Vector3d RiserDirectionB(int index, const double* y, const Eigen::Matrix3d& C_B_state,
                                  const Eigen::Vector3d& v_air_B_m_s, double airspeed_m_s) const;

  /// The air-relative speed along e_R (direction_B) of parachute `index`'s attachment point, or
  /// of the CG with the paper's stretch reference: the rate at which the payload end of the
  /// riser runs away from the parachute (MODEL.md, "Riser").
  double RiserEndSpeedM_s(int index, const Eigen::Vector3d& direction_B,
                          const Eigen::Vector3d& v_air_B_m_s, double airspeed_m_s,
                          const Eigen::Vector3d& w_B_rad_s, const PayloadMass& mass) const;

  /// The attachment point's air-relative velocity in body axes, v_air + omega x (r_P - r_CG).
  Eigen::Vector3d AttachmentAirVelocityB(int index, const Eigen::Vector3d& v_air_B_m_s,
                                         const Eigen::Vector3d& w_B_rad_s,
                                         const PayloadMass& mass) const;

  /// The quaternion's Earth frame (NED, or ECEF over a round Earth) to body, from y alone.
  static Eigen::Matrix3d StateFrameToBody(const double* y);

  /// The altitude of a state: -z over a flat Earth, geodetic over a round one.
  double AltitudeM(const double* y) const;

  /// Both, for the integrator. scratch is reused across calls (no allocation once sized).
  void Residual(double t_s, const double* y, const double* yp, const Sm1Mode& mode,
                Sm1Quantities* scratch, double* residual) const;

 private:
  Sm1Parameters parameters_;
  Sm1StateLayout layout_;
  double reference_area_m2_;
  double span_m_, chord_m_;            ///< b, c of the moments
  double rate_span_m_, rate_chord_m_;  ///< the lengths the rates are made non-dimensional with
};

}  // namespace parasim::physics
