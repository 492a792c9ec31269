// SM2: the 6-DOF payload, each open parachute a 6-DOF rigid body in Kirchhoff form with an
// added-mass tensor, and a distributed suspension (riser, massless joint, n bridles)
// (MODEL.md, "SM2"; Guglieri 2012, section 3, describes it in outline).
//
// Same structure as SM1 (sm1.h): a const model, a mode that changes only at events, the state in
// the integrator, and the residual assembled in named stages:
//   1. payload kinematics and environment (as SM1; the wind includes the turbulence)
//   2. payload aerodynamics in total angle of attack and aerodynamic roll (no plane decoupling)
//   3. per parachute: canopy kinematics, drag-area schedule, added-mass tensor, canopy
//      aerodynamics; the suspension geometry; the joint velocity from the joint's force balance;
//      element tensions; their forces and moments on canopy and payload
//   4. dynamics: the residual rows.
//
// Simplifications, each a documented choice (docs/sm1-vs-sm2.md):
//   - the canopy's mass, its added mass and its aerodynamic reference point are at one point,
//     the centre of the inflated canopy (origin of C); the suspension lines are rigid and part of
//     the canopy body, from that point to the confluence point along +x_C; the riser element
//     carries the compliance of riser and lines;
//   - the fluid is at rest relative to the local wind; the wind's own acceleration along the path
//     (shear, gusts) adds no added-mass force;
//   - a cluster is one equivalent canopy, as in SM1.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <vector>

#include "physics/added_mass.h"
#include "physics/canopy_aero.h"
#include "physics/gust_field.h"
#include "physics/sm1.h"
#include "physics/sm2_state.h"

namespace parasim::physics {

/// Suspension of one parachute: a riser from the confluence point to the joint, then one bridle
/// per payload attachment point. Each element is a tension-only spring-damper.
struct Sm2SuspensionParameters {
  double lines_length_m = 0;  ///< canopy reference point to confluence point (rigid)
  double riser_length_m = 0;  ///< unstretched
  double riser_stiffness_N_m = 0;
  double riser_damping_N_s_m = 0;
  std::vector<Eigen::Vector3d> bridle_attachments_B_m;  ///< from the body origin
  std::vector<double> bridle_lengths_m;                 ///< unstretched, one per attachment
  double bridle_stiffness_N_m = 0;                      ///< each
  double bridle_damping_N_s_m = 0;                      ///< each
  /// Torsion about the riser axis between canopy and payload (suspension_torsion.h): stiffness
  /// k_t = torsional_stiffness + T_riser r_g^2 / riser_length (a constant part, and the part the
  /// riser's tension gives a strap of radius of gyration r_g), damping c_t. All zero: the
  /// payload's roll relative to the canopy is free (a frictionless swivel).
  double torsional_stiffness_N_m_rad = 0;
  double torsion_radius_of_gyration_m = 0;
  double torsional_damping_N_m_s_rad = 0;
  /// Weak damper from the joint to the bridles' mean attachment point: keeps the joint's force
  /// balance regular when every element is slack (MODEL.md, "SM2", item 5).
  double joint_regularisation_N_s_m = 1;
};

struct Sm2ParachuteParameters {
  Sm1ParachuteParameters common;  ///< drag area, efficiencies, SM1 added-mass geometry, mass
  CanopyAeroTable aero;           ///< shape of C_T, C_N, C_m, C_mq versus alpha (canopy_aero.h)
  double reference_length_m = 1;  ///< D of the moment coefficients (cluster: equivalent)
  double normal_added_mass_ratio = 0.5;                     ///< a_n / a_x
  double rotational_added_inertia_m2 = 1;                   ///< i_n / a_x
  Eigen::Vector3d inertia_kg_m2 = Eigen::Vector3d::Ones();  ///< (axial, transverse, transverse)
  double trim_offset_rad = 0;  ///< aerodynamic axis tilted about y_C by this (asymmetry)
  /// C_lp of the spin about the canopy's axis, M_x = q_dyn S D C_lp (p D / V) with the reference
  /// area and length of the canopy table (canopy_aero.h has no spin moment; a cluster's canopies
  /// spread about the axis resist its rotation as they resist a cross-flow). 0: free spin.
  double spin_damping_coefficient = 0;
  Sm2SuspensionParameters suspension;
};

struct Sm2Parameters {
  Sm1Parameters payload;  ///< payload, environment, integrator gains; its `parachutes` unused
  std::vector<Sm2ParachuteParameters> parachutes;
  /// Turbulence added to the wind (null: none). Extended as the run goes; deterministic for a
  /// given run (gust_field.h).
  std::shared_ptr<GustField> gusts;
};

/// The element index of a suspension: 0 the riser, 1 + i bridle i.
inline constexpr int kRiserElement = 0;
inline constexpr int BridleElement(int bridle) { return 1 + bridle; }

struct Sm2ElementQuantities {
  double elongation_m = 0;
  double elongation_rate_m_s = 0;
  double tension_N = 0;
  double switch_value = 0;  ///< min(delta, k delta + c delta'), the slack/taut root function
};

struct Sm2CanopyQuantities {
  Eigen::Matrix3d C_CE = Eigen::Matrix3d::Identity();  ///< Earth to canopy
  Eigen::Vector3d v_C_m_s = Eigen::Vector3d::Zero();   ///< inertial velocity, canopy axes
  Eigen::Vector3d w_C_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_air_C_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind_C_m_s = Eigen::Vector3d::Zero();
  double airspeed_m_s = 0;
  double altitude_m = 0;
  double density_kg_m3 = 0;
  AirAtLastAltitude air_at_last_altitude;  ///< the air at the canopy
  AxisymmetricAddedMass added;             ///< at the current density (and inflation, if asked)
  AxisymmetricAddedMass added_rate;        ///< its time derivative
  Eigen::Vector3d aero_force_C_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d aero_moment_C_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d suspension_force_C_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d suspension_moment_C_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d joint_velocity_E_m_s = Eigen::Vector3d::Zero();  ///< from the force balance
  double sin_twist = 0;         ///< of the suspension about the riser axis (canopy from payload)
  double twist_rate_rad_s = 0;  ///< its rate
  double twist_moment_Nm = 0;   ///< torsion moment on the canopy about the riser axis
  std::vector<Sm2ElementQuantities> elements;  ///< riser, then bridles
  bool cleared = false;                        ///< zeroed by ClearCanopy and not computed since
};

struct Sm2Quantities {
  Sm1Quantities payload;  ///< payload kinematics, environment, aero; riser_* = bridle loads
  std::vector<Sm2CanopyQuantities> canopies;
};

/// Sm2Model::ColumnResidual's state: the unperturbed point's quantities and a working copy.
struct Sm2Columns {
  Sm2Quantities base;
  Sm2Quantities work;
  bool payload_changed = false;      ///< work's stages 1-2 are not base's
  std::vector<bool> canopy_changed;  ///< work's canopy i own quantities are not base's
};

class Sm2Model {
 public:
  explicit Sm2Model(Sm2Parameters parameters);

  const Sm2Parameters& parameters() const { return parameters_; }
  Sm2StateLayout layout() const { return layout_; }

  /// Stages 1-3.
  void ComputeQuantities(double t_s, const double* y, const Sm1Mode& mode,
                         Sm2Quantities* quantities) const;
  /// Only what the slack/taut root functions need: the payload's kinematics (stage 1 without its
  /// environment) and, per active canopy, its kinematics and the suspension's elements of stage
  /// 3 (geometry, joint velocity, element elongations, tensions, switch values). Skips the air
  /// at the payload and the canopies, the aerodynamics, the added mass, the suspension's loads on
  /// the bodies and its torsion (the root functions run after every step: these were a third of
  /// their cost); the fields those give are left unspecified.
  void ComputeSuspension(double t_s, const double* y, const Sm1Mode& mode,
                         Sm2Quantities* quantities) const;
  /// Stage 4.
  void AssembleResidual(const double* y, const double* yp, const Sm1Mode& mode,
                        const Sm2Quantities& quantities, double* residual) const;
  void Residual(double t_s, const double* y, const double* yp, const Sm1Mode& mode,
                Sm2Quantities* scratch, double* residual) const;
  /// The columns of a difference-quotient Jacobian: BeginColumns at the unperturbed point,
  /// then ColumnResidual at points that differ from it in component j alone, the same bits as
  /// Residual there. The payload's quantities and each canopy's own (air, aerodynamics, added
  /// mass) are taken from the unperturbed point where they do not depend on y_j; the
  /// suspension is evaluated again. With a gust field, Residual.
  void BeginColumns(double t_s, const double* y, const Sm1Mode& mode, Sm2Columns* columns) const;
  void ColumnResidual(double t_s, const double* y, const double* yp, const Sm1Mode& mode, int j,
                      Sm2Columns* columns, double* residual) const;

  /// Places parachute `index` at line stretch behind the payload along its air-relative
  /// velocity: every element at its rest length shortened by `slack_m` (0: exactly at rest),
  /// the canopy's axis along the air-relative velocity, its velocity the payload's minus
  /// `velocity_deficit_m_s` along the path, no rotation. Writes that block of y.
  void InitializeAtLineStretch(double* y, const Sm1Mode& mode, int index,
                               double velocity_deficit_m_s, double slack_m) const;

  /// Number of suspension elements of parachute i (riser plus bridles).
  int ElementCount(int parachute) const;
  /// Whether element e of a parachute is intact (bridles are cut from the last one).
  static bool ElementIntact(const ParachuteMode& mode, int element);
  static bool ElementTaut(const ParachuteMode& mode, int element);
  static void SetElementTaut(ParachuteMode* mode, int element, bool taut);

 private:
  /// Stages 1-2: the payload's kinematics, environment and aerodynamics.
  void ComputePayload(const double* y, const Sm1Mode& mode, Sm2Quantities* out) const;
  /// What ComputeCanopy computes of an active parachute.
  enum class CanopyPart {
    kAll,         ///< air, aerodynamics, added mass, the suspension and its loads
    kSuspension,  ///< the suspension and its loads (an iteration matrix's column of another block)
    kElements,    ///< the suspension's elements alone (ComputeSuspension)
  };
  /// Stage 3 for every parachute, the loads on the payload summed in their order.
  void ComputeCanopies(double t_s, const double* y, const Sm1Mode& mode, CanopyPart part,
                       Sm2Quantities* out) const;
  /// Stage 3 for a parachute that is not active (stowed or released): its quantities and its
  /// elements' are zero.
  void ClearCanopy(int index, Sm2Quantities* out) const;
  /// Stage 3 for one active parachute, the part asked for.
  void ComputeCanopy(double t_s, const double* y, const Sm1Mode& mode, int index, CanopyPart part,
                     Sm2Quantities* Q) const;

  // What the residual needs of a parachute's parameters that does not change during a run,
  // computed once by the constructor.
  struct ParachuteConstants {
    double ct0 = 1;                                      ///< max(C_T(0), 1e-6)
    Eigen::Matrix3d R_AC = Eigen::Matrix3d::Identity();  ///< canopy to aerodynamic axes
    bool has_trim_offset = false;                        ///< R_AC is not the identity
    double added_mass_per_density_m3 = 0;                ///< m_a / rho (eq. 10, full canopy)
    Vector6d body_mass_diagonal = Vector6d::Zero();      ///< M_b (diagonal: mass at the origin)
  };

  Sm2Parameters parameters_;
  Sm1Model payload_model_;  ///< the payload alone: SM1's kinematics and payload rows
  Sm2StateLayout layout_;
  double reference_area_m2_;
  std::vector<ParachuteConstants> constants_;  ///< one per parachute
};

}  // namespace parasim::physics
