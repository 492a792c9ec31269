// The validated, immutable description of one mission: what a mission file says, in SI units,
// body-frame positions in metres from the body reference point (the heat-shield nose on the axis).
// Made by LoadMission (mission_loader.h); shared read-only by every simulation of the mission.
// Field-by-field documentation for users: docs/mission-format.md.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/protocol.h"
#include "physics/aero_table.h"
#include "physics/aero_table_2d.h"
#include "physics/atmosphere.h"
#include "physics/canopy_aero.h"
#include "physics/dryden.h"
#include "physics/wind.h"
#include "sensors/sensors.h"

namespace parasim::mission {

enum class AtmosphereModel { kUsStandard1976, kCubicFit, kTable };
enum class GravityModel { kConstant, kInverseSquare };

/// The Earth the vehicle flies over (physics/earth.h). Flat: NED is inertial and gravity is
/// the `gravity` map's. Round (sphere or WGS-84): the state is Earth-fixed position with the
/// Earth's rotation in the kinematics; gravity is GM / r^2 with J2 if asked.
enum class EarthModel { kFlat, kSphere, kWgs84 };

struct EarthSettings {
  EarthModel model = EarthModel::kFlat;
  bool rotating = true;            ///< round Earth only
  bool j2 = true;                  ///< round Earth only: J2 term of the gravitation
  double radius_m = 6371007.1809;  ///< sphere only (mean radius of WGS-84)
};

struct Environment {
  EarthSettings earth;
  AtmosphereModel atmosphere_model = AtmosphereModel::kUsStandard1976;
  std::string atmosphere_table_path;                      ///< resolved path, kTable only
  std::shared_ptr<const physics::Atmosphere> atmosphere;  ///< built by the loader, never null
  /// Where the atmosphere model is defined (m): U.S. 1976 -5 to 86 km (its first layer extended
  /// below sea level), the cubic fits -5 to 20 km, a table its first to its last row. The
  /// start and the ground must lie inside; outside, the air is held at the nearest end.
  double atmosphere_min_altitude_m = -5000;
  double atmosphere_max_altitude_m = 86000;
  physics::WindProfile wind;
  GravityModel gravity_model = GravityModel::kConstant;
  double gravity_m_s2 = 9.80665;      ///< at sea level
  double earth_radius_m = 6356766.0;  ///< for the inverse-square model
};

/// Mass, inertia and CG of the payload. Inertia about the CG in body axes, the full tensor
/// [Ixx -Ixy -Ixz; -Ixy Iyy -Iyz; -Ixz -Iyz Izz] (products of inertia with the usual sign).
struct MassProperties {
  double mass_kg = 0;
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d cg_B_m = Eigen::Vector3d::Zero();
};

/// A partial change of mass properties made by an event: fields not given keep their value.
struct MassChange {
  std::optional<double> mass_kg;
  std::optional<Eigen::Matrix3d> inertia_kg_m2;
  std::optional<Eigen::Vector3d> cg_B_m;
};

/// A mass change spread linearly over an altitude range (bags emptying, ablation): the mass moves
/// by delta_mass_kg while the altitude goes from start_altitude_m down to end_altitude_m; inertia
/// scales with mass.
struct AltitudeMassRamp {
  double start_altitude_m = 0;
  double end_altitude_m = 0;
  double delta_mass_kg = 0;
};

struct Aerodynamics {
  double reference_diameter_m = 0;  ///< d; S = pi d^2 / 4 unless reference_area_m2 is given
  double reference_area_m2 = 0;     ///< S given (0: pi d^2 / 4)
  double span_m = 0;                ///< b (0: d)
  double chord_m = 0;               ///< c (0: d)
  bool half_length_rates = false;   ///< p b / 2V, q c / 2V, r b / 2V instead of p d / V
  double cd = 0;                    ///< drag along the air velocity (constant coefficients)
  std::optional<double> cnr;        ///< yaw damping of its own (constant coefficients)
  double cy_beta = 0, cl_beta = 0, cn_beta = 0;  ///< per radian of sideslip
  std::string table_path;    ///< resolved path of `table` or `table_2d`; empty when constants
  physics::AeroTable table;  ///< loaded table (or constant coefficients)
  /// `table_2d`: coefficients over (alpha, beta), replacing `table` in SM1 (null otherwise).
  std::shared_ptr<const physics::AeroTable2D> table_2d;
  Eigen::Vector3d reference_cg_B_m = Eigen::Vector3d::Zero();  ///< where the table's moments are
};

struct Vehicle {
  std::string name;
  MassProperties mass;
  std::vector<AltitudeMassRamp> mass_ramps;
  Aerodynamics aero;
};

/// One reefing stage (eq. 14): adds `fraction` of the full drag area over its fill time with
/// growth exponent `exponent`.
struct ReefingStage {
  double fraction = 1;
  std::optional<double> fill_time_s;  ///< empty: Knacke's rule t_f = 8 D / V^0.9
  double exponent = 2;
};

/// The load path from the canopy to the payload: riser in series with n_b parallel bridles.
struct Suspension {
  double unstretched_length_m = 0;      ///< l_0, riser plus lines
  double riser_stiffness_N_m = 0;       ///< k_r
  double bridle_stiffness_N_m = 0;      ///< k_b, one bridle
  int bridle_count = 1;                 ///< n_b
  std::optional<double> damping_ratio;  ///< zeta of eq. 3 ...
  std::optional<double> damping_N_s_m;  ///< ... or c given directly (exactly one of the two)
  Eigen::Vector3d attachment_B_m = Eigen::Vector3d::Zero();  ///< r_P, riser attachment point
  /// SM1: the riser's stretch measured from the CG (the paper's eq. 1, for reproducing its
  /// figures) instead of from the attachment point (the energy-consistent default).
  bool stretch_measured_at_cg = false;
  /// SM1: the riser along the payload's air-relative velocity at every instant (the paper's,
  /// for reproducing its figures) instead of along the chord from a parachute trailing on its
  /// riser (the default; MODEL.md, "Riser").
  bool riser_along_flight_path = false;
};

/// SM2-only description of one parachute (the `sm2` map of a parachute entry; SM1 ignores it).
/// Defaults, each an estimate, in docs/mission-format.md.
struct Sm2Parachute {
  bool given = false;             ///< the entry has an `sm2` map
  std::string aero_table_path;    ///< resolved; empty: none given (SM2 then refuses to run)
  physics::CanopyAeroTable aero;  ///< C_T, C_N, C_m, C_mq versus the canopy's angle of attack
  double lines_length_m = 0;      ///< canopy centre to confluence point (rigid)
  double bridle_length_m = 0;     ///< unstretched, before the per-bridle offsets
  std::vector<Eigen::Vector3d> bridle_attachments_B_m;  ///< one per bridle
  std::vector<double> bridle_length_offsets_m;          ///< one per bridle (unequal bridles)
  std::optional<double> normal_added_mass_ratio;        ///< a_n / a_x; empty: Lamb's spheroid
  std::optional<double> rotational_added_inertia_m2;    ///< i_n / a_x; empty: Lamb's spheroid
  std::optional<Eigen::Vector2d> inertia_kg_m2;         ///< (axial, transverse); empty: shell
  double trim_offset_deg = 0;                           ///< canopy aerodynamic axis tilt
  double spin_damping_coefficient = 0;                  ///< C_lp of the canopy's spin (<= 0)
  /// Torsion of the suspension about the riser axis (the `torsion` map; all zero: a free
  /// swivel): a constant stiffness, the width of a flat riser strap (its tension gives it the
  /// stiffness T b^2 / (12 l)), and a damping.
  double torsional_stiffness_N_m_rad = 0;
  double riser_width_m = 0;
  double torsional_damping_N_m_s_rad = 0;
};

struct Parachute {
  std::string name;
  int canopy_count = 1;           ///< n_P, canopies in the cluster
  double nominal_diameter_m = 0;  ///< D_0 of one canopy
  double drag_area_m2 = 0;        ///< (C_D S)_0 of one canopy, fully open
  double cluster_efficiency = 1;  ///< applied to the cluster's drag area
  double wake_efficiency = 1;     ///< eta (0.70-0.75 for a drogue in the payload wake)
  double porosity = 0;            ///< p of the added-mass coefficient k_a(p)
  double inflated_radius_m = 0;   ///< R of one inflated canopy
  double inflated_height_m = 0;   ///< h_c of one inflated canopy
  double mass_kg = 0;             ///< m_P of the whole cluster (canopies, lines, riser)
  bool added_mass_follows_inflation = false;
  bool keep_added_mass_rate = true;  ///< keep the V_p dm_a/dt term
  double deployment_velocity_deficit_m_s = 0;
  std::vector<ReefingStage> stages;  ///< fractions sum to 1
  Suspension suspension;
  Sm2Parachute sm2;
};

enum class TriggerKind { kTime, kAltitude, kAfterEvent };

struct Trigger {
  TriggerKind kind = TriggerKind::kTime;
  double time_s = 0;        ///< kTime: time since the start of the run (t = 0)
  double altitude_m = 0;    ///< kAltitude: fires when descending through it
  std::string after_event;  ///< kAfterEvent: name of the other event ...
  double delay_s = 0;       ///< ... plus this delay
};

enum class ActionKind {
  kMark,        ///< nothing happens but the record (e.g. mortar fire, cover separation)
  kSnatch,      ///< line stretch of `parachute`: its state starts, stage 1 begins filling
  kDisreef,     ///< `parachute` starts its next reefing stage
  kRelease,     ///< `parachute` is released (riser cut): it leaves the simulation
  kBridleCut,   ///< `count` bridles of `parachute` are cut; with none left it is released
  kMassChange,  ///< payload mass properties change (mass_change)
};

struct Action {
  ActionKind kind = ActionKind::kMark;
  std::string parachute;   ///< for snatch, disreef, release, bridle cut
  int count = 1;           ///< bridles cut
  MassChange mass_change;  ///< kMassChange
};

struct Event {
  std::string name;
  Trigger trigger;
  std::vector<Action> actions;
};

struct InitialState {
  bool trim = false;               ///< compute (V, alpha, theta) by KINSOL trim
  double altitude_m = 0;           ///< above the ground plane (flat) or geodetic (round Earth)
  double north_m = 0, east_m = 0;  ///< flat Earth
  double latitude_deg = 0, longitude_deg = 0;  ///< round Earth (geodetic)
  // Given state (trim == false):
  double airspeed_m_s = 0;             ///< trim: initial guess (0: none)
  double flight_path_angle_deg = -90;  ///< positive climbing; trim: used when gamma is fixed
  bool trim_fix_flight_path = false;   ///< trim: hold gamma at flight_path_angle_deg
  double heading_deg = 0;              ///< of the velocity, from north towards east
  Eigen::Vector3d euler_deg = Eigen::Vector3d::Zero();         ///< (roll, pitch, yaw), 3-2-1
  Eigen::Vector3d body_rates_rad_s = Eigen::Vector3d::Zero();  ///< (p, q, r)
};

/// Allowed integrator tolerances (relative and absolute): [kMinTolerance, kMaxTolerance]. The
/// floor is about 50 machine epsilons, below which IDA's steps collapse in round-off; above the
/// ceiling the error control means nothing.
constexpr double kMinTolerance = 1e-14;
constexpr double kMaxTolerance = 0.1;
/// Most output samples (max_time_s / output_interval_s) and steps of max_step_s in one run.
constexpr double kMaxOutputSamples = 1e8;

struct Integrator {
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-7;
  double output_interval_s = 0.01;
  double max_time_s = 3600;  ///< safety stop
  double max_step_s = 0;     ///< 0: no limit
  /// IDA's first step after each start and restart (an event, a command), at order 1; 0: IDA's
  /// own estimate (solver::IdaSettings::restart_step_s).
  double restart_step_s = 0;
  double ground_altitude_m = 0;  ///< the run ends there
};

/// SM2-only settings of the whole mission (the top-level `sm2` map).
struct Sm2Settings {
  std::optional<physics::DrydenParameters> turbulence;  ///< empty: no turbulence
  double turbulence_spacing_m = 1.0;                    ///< grid of the frozen gust field
  /// SM2's own calibration (the `calibration` map): parameter names of mission_parameters.h and
  /// the values that replace the file's when the mission runs with SM2, in file order.
  std::vector<std::pair<std::string, double>> calibration;
};

/// A simulated sensor of the vehicle (the `sensors` list; docs/hil.md): sampled at its own rate
/// and published as parasim/<server>/<session>/sensors/<name>. The parameters of its kind are
/// used, the others ignored.
using SensorKind = protocol::SensorKind;

struct Sensor {
  std::string name;  ///< an identifier (one key-expression level)
  SensorKind kind = SensorKind::kImu;
  double rate_hz = 100;
  sensors::ImuParameters imu;
  sensors::BarometerParameters barometer;
  sensors::GnssParameters gnss;
};

/// A pyrotechnic or discrete output of the flight computer (the `pyros` list): firing it applies
/// its actions `delay_s` later (the device's function time: a mortar's to line stretch, a
/// reefing-line cutter's), as an operator's command would (it takes precedence over the
/// timeline). Actions: snatch, disreef, release, bridle_cut.
struct PyroChannel {
  std::string name;  ///< an identifier
  double delay_s = 0;
  std::vector<Action> actions;
};

struct Mission {
  std::string name;
  std::string source_path;  ///< the file it came from
  /// What the mission is, as bytes: the fingerprint (common/fingerprint.h) of its YAML text and
  /// of every table file it read, in order; SetParameter folds each change in. Set by the
  /// loader; empty for a mission built in code. A checkpoint names the mission it belongs to by
  /// it (sim/checkpoint.h).
  std::string fingerprint;
  Environment environment;
  Vehicle vehicle;
  std::vector<Parachute> parachutes;
  std::vector<Event> events;  ///< in file order
  InitialState initial;
  Integrator integrator;
  Sm2Settings sm2;
  std::vector<Sensor> sensors;     ///< in file order
  std::vector<PyroChannel> pyros;  ///< in file order
};

}  // namespace parasim::mission
