// Canopy (parachute) aerodynamics for SM2, where each parachute is a 6-DOF rigid body: static
// coefficients versus total angle of attack and the loads they give (docs/tables-format.md,
// "Aerodynamic table of a canopy").
//
// Canopy frame C: x along the canopy's axis of symmetry, pointing from the canopy apex towards the
// suspension-line confluence point, i.e. along the direction of travel in stable descent; y, z
// complete a right-handed frame (any roll orientation: the canopy is axisymmetric).
//
// With (u, v, w) the air-relative velocity of the canopy reference point (the centre of the
// inflated canopy) in C and V = |(u, v, w)|:
//   total angle of attack  alpha_t = acos(u / V) in [0, pi]   (0: stable descent, apex trailing)
//   aerodynamic roll       phi     = atan2(v, w)              (the plane of the cross-flow)
// The coefficients are referred to the canopy's nominal area S0 and nominal diameter D0, with
// q_dyn = rho V^2 / 2:
//   force in C              F = q_dyn S0 (-C_T, -C_N sin phi, -C_N cos phi)
//     C_T tangential (along the axis), positive opposing travel along +x (C_T(0) is the drag
//         coefficient C_D0 of the canopy);
//     C_N normal, positive when it opposes the cross-flow component (v, w);
//   static moment about the reference point
//                           M_s = q_dyn S0 D0 C_m (0, cos phi, -sin phi)
//     about the axis that turns x towards the velocity: a positive C_m increases alpha_t, so a
//     statically stable canopy has C_m(0) = 0 and dC_m/dalpha < 0 near alpha_t = 0;
//   damping moment          M_d = q_dyn S0 D0 C_mq (D0 / V) (0, q, r)
//     C_mq multiplies the non-dimensional rate omega D0 / V (not omega D0 / 2V); it acts on both
//     transverse body rates alike (an axisymmetric canopy damps pitching and yawing equally), so
//     its component along the static moment's axis is the pitch damping q_dyn S0 D0 C_mq q_perp
//     D0 / V with q_perp = q cos phi - r sin phi. The axial rate p (spin) has no aerodynamic
//     moment here.
// Sources of the shipped tables: T. W. Knacke, "Parachute Recovery Systems Design Manual",
// chapter 5; E. G. Ewing, H. W. Bixby, T. W. Knacke, "Recovery Systems Design Guide"
// (scripts/make_canopy_aero_tables.py says which numbers are published and which estimated).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "physics/grid_segment.h"

namespace parasim::physics {

struct CanopyCoefficients {
  double ct = 0;   ///< tangential force coefficient C_T, along -x_C when positive
  double cn = 0;   ///< normal force coefficient C_N, opposing the cross-flow when positive
  double cm = 0;   ///< static moment coefficient C_m, positive increases alpha_t
  double cmq = 0;  ///< damping derivative dC_m / d(omega D0 / V), negative damps
};

struct CanopyAeroRow {
  double alpha_deg = 0;  ///< total angle of attack, deg, in [0, 180]
  CanopyCoefficients c;
};

class CanopyAeroTable {
 public:
  /// The same coefficients at every angle.
  static CanopyAeroTable Constant(const CanopyCoefficients& c);
  /// rows: at least one, alpha_deg strictly increasing within [0, 180] (validated by the loader;
  /// a violation here aborts).
  explicit CanopyAeroTable(std::vector<CanopyAeroRow> rows);
  CanopyAeroTable() : CanopyAeroTable(Constant({})) {}

  /// Coefficients at total_alpha_rad, piecewise linear in the angle between rows; below the first
  /// and above the last row (also outside [0, pi]) the end row holds.
  CanopyCoefficients Evaluate(double total_alpha_rad) const;
  const std::vector<CanopyAeroRow>& rows() const { return rows_; }

 private:
  std::vector<CanopyAeroRow> rows_;
  GridSegment segment_;  ///< over the rows' alpha_deg
};

/// Aerodynamic loads on a canopy and the angles they were evaluated at.
struct CanopyAeroLoads {
  Eigen::Vector3d force_C_N = Eigen::Vector3d::Zero();    ///< at the reference point, frame C
  Eigen::Vector3d moment_C_Nm = Eigen::Vector3d::Zero();  ///< about the reference point, frame C
  double alpha_t_rad = 0;                                 ///< total angle of attack, [0, pi]
};

/// Loads of the header's equations for the air-relative velocity v_air_C_m_s of the reference
/// point and the body rates w_C_rad_s = (p, q, r) of the canopy, both in frame C;
/// reference_area_m2 = S0, reference_length_m = D0. At V = 0 every load is zero. On the axis
/// (alpha_t = 0 or pi, v = w = 0) phi is undefined and taken as atan2(0, 0) = 0; a table with
/// C_N = C_m = 0 there then gives no normal force and no static moment, and any table gives finite
/// loads. Never NaN for finite inputs.
CanopyAeroLoads CanopyAeroLoadsAt(const CanopyAeroTable& table, const Eigen::Vector3d& v_air_C_m_s,
                                  const Eigen::Vector3d& w_C_rad_s, double density_kg_m3,
                                  double reference_area_m2, double reference_length_m);

}  // namespace parasim::physics
