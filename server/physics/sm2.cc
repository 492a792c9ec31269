#include "physics/sm2.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>

#include "physics/inverse_trig.h"
#include "physics/parachute.h"
#include "physics/quaternion.h"
#include "physics/riser.h"
#include "physics/suspension_torsion.h"
#include "physics/symmetric3.h"

namespace parasim::physics {

namespace {

constexpr double kStandardGravity_m_s2 = 9.80665;
using L1 = Sm1StateLayout;
using L2 = Sm2StateLayout;

Eigen::Vector3d Vec(const double* p) { return Eigen::Map<const Eigen::Vector3d>(p); }

// The diagonal of AddedMassTensor(a) (added_mass.h), which is diagonal.
Vector6d AddedMassDiagonal(const AxisymmetricAddedMass& a) {
  Vector6d d;
  d << a.axial_kg, a.normal_kg, a.normal_kg, 0, a.rotational_kg_m2, a.rotational_kg_m2;
  return d;
}

// KirchhoffCoupling (added_mass.h) for a diagonal M, given by its diagonal.
Vector6d KirchhoffCouplingDiagonal(const Vector6d& M_diagonal, const Vector6d& nu) {
  return KirchhoffCouplingFromImpulse(M_diagonal.cwiseProduct(nu), nu);
}

// The payload parameters without parachutes: its SM1 model then assembles the payload rows only.
Sm1Parameters PayloadOnly(Sm1Parameters p) {
  p.parachutes.clear();
  return p;
}

// One tension-only element between the joint J and a far end X (MODEL.md, "Riser", in 3-D).
// Every field is set for each element in use before it is read (no initialisers: ComputeCanopy
// makes nine of these per call).
struct ElementGeometry {
  Eigen::Vector3d far_E_m;         ///< X
  Eigen::Vector3d far_rate_E_m_s;  ///< X'
  Eigen::Vector3d arm_E_m;         ///< X - payload CG, Earth axes (bridles)
  Eigen::Vector3d unit_E;          ///< (J - X) / |J - X|
  double elongation_m;             ///< |J - X| - l
  double stiffness_N_m;
  double damping_N_s_m;
  bool intact;
  bool taut;
};

}  // namespace

Sm2Model::Sm2Model(Sm2Parameters parameters)
    : parameters_(std::move(parameters)),
      payload_model_(PayloadOnly(parameters_.payload)),
      reference_area_m2_(M_PI * parameters_.payload.reference_diameter_m *
                         parameters_.payload.reference_diameter_m / 4) {
  layout_.parachute_count = static_cast<int>(parameters_.parachutes.size());
  if (parameters_.payload.aero_options.area_m2 > 0) {
    reference_area_m2_ = parameters_.payload.aero_options.area_m2;
  }
  for (const Sm2ParachuteParameters& chute : parameters_.parachutes) {
    ParachuteConstants c;
    c.ct0 = std::max(chute.aero.Evaluate(0.0).ct, 1e-6);
    c.has_trim_offset = chute.trim_offset_rad != 0;
    c.R_AC = Eigen::AngleAxisd(chute.trim_offset_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    c.added_mass_per_density_m3 =
        AddedMassKg(chute.common.canopy_count, chute.common.porosity, 1.0,
                    chute.common.inflated_radius_m, chute.common.inflated_height_m);
    // The canopy's mass and inertia are about its reference point (sm2.h): M_b is diagonal.
    const Matrix6d M_body =
        RigidBodyMassMatrix(chute.common.mass_kg, chute.inertia_kg_m2.asDiagonal().toDenseMatrix(),
                            Eigen::Vector3d::Zero());
    c.body_mass_diagonal = M_body.diagonal();
    constants_.push_back(c);
  }
}

int Sm2Model::ElementCount(int parachute) const {
  return 1 + static_cast<int>(parameters_.parachutes[static_cast<size_t>(parachute)]
                                  .suspension.bridle_attachments_B_m.size());
}

bool Sm2Model::ElementIntact(const ParachuteMode& mode, int element) {
  if (element == kRiserElement) return mode.active();
  return mode.active() && element - 1 < mode.bridles_left;
}

bool Sm2Model::ElementTaut(const ParachuteMode& mode, int element) {
  return ((mode.taut_elements >> element) & 1u) != 0;
}

void Sm2Model::SetElementTaut(ParachuteMode* mode, int element, bool taut) {
  const std::uint32_t bit = 1u << element;
  mode->taut_elements = taut ? (mode->taut_elements | bit) : (mode->taut_elements & ~bit);
}

void Sm2Model::ComputeQuantities(double t_s, const double* y, const Sm1Mode& mode,
                                 Sm2Quantities* out) const {
  ComputePayload(y, mode, out);
  ComputeCanopies(t_s, y, mode, CanopyPart::kAll, out);  // 3. Parachutes.
  Sm1Quantities& Q = out->payload;
  Q.load_factor_g =
      (Q.aero_force_B_N + Q.riser_force_B_N).norm() / (Q.mass_kg * kStandardGravity_m_s2);
}

void Sm2Model::BeginColumns(double t_s, const double* y, const Sm1Mode& mode,
                            Sm2Columns* columns) const {
  ComputeQuantities(t_s, y, mode, &columns->base);
  columns->work = columns->base;
  columns->payload_changed = false;
  columns->canopy_changed.assign(parameters_.parachutes.size(), false);
}

void Sm2Model::ColumnResidual(double t_s, const double* y, const double* yp, const Sm1Mode& mode,
                              int j, Sm2Columns* columns, double* residual) const {
  Sm2Quantities& work = columns->work;
  const size_t n_chutes = parameters_.parachutes.size();
  // With a gust field a canopy's air depends on the payload's place on the air path: every
  // part is evaluated (and work restored from base at the next column).
  bool whole = parameters_.gusts || j < 0 || j >= layout_.size() ||
               columns->canopy_changed.size() != n_chutes;
  int perturbed_canopy = -1;  // the canopy whose own state (not its joint's) y_j is part of
  if (!whole && j >= L2::kPayloadSize) {
    const int i = (j - L2::kPayloadSize) / L2::kParachuteSize;
    // A parachute that is not active is frozen and never has a column; evaluated whole if asked.
    whole = !mode.parachutes[static_cast<size_t>(i)].active();
    if ((j - L2::kPayloadSize) % L2::kParachuteSize < L2::kJointPosition) perturbed_canopy = i;
  }
  if (whole) {
    Residual(t_s, y, yp, mode, &work, residual);
    columns->payload_changed = true;
    columns->canopy_changed.assign(n_chutes, true);
    return;
  }
  // Stages 1-2 depend on the payload's state alone; each canopy's own quantities (stage 3: its
  // air, aerodynamics and added mass) on its own state alone; the suspension on the payload's,
  // the canopy's and the joint's. work holds base's values of what this column does not
  // recompute: those a column before changed are restored (the columns come block by block, so
  // that happens a few times per matrix). The loads on the payload are summed again in canopy
  // order, as ComputeQuantities sums them.
  if (j < L2::kPayloadSize) {
    ComputePayload(y, mode, &work);
    columns->payload_changed = true;
  } else if (columns->payload_changed) {
    work.payload = columns->base.payload;
    columns->payload_changed = false;
  }
  Sm1Quantities& Q = work.payload;
  Q.riser_force_B_N.setZero();
  Q.riser_moment_B_Nm.setZero();
  for (size_t i = 0; i < n_chutes; ++i) {
    if (!mode.parachutes[i].active()) continue;  // cleared in base
    const bool own = static_cast<int>(i) == perturbed_canopy;
    if (!own && columns->canopy_changed[i]) {
      work.canopies[i] = columns->base.canopies[i];
      columns->canopy_changed[i] = false;
    }
    ComputeCanopy(t_s, y, mode, static_cast<int>(i),
                  own ? CanopyPart::kAll : CanopyPart::kSuspension, &work);
    if (own) columns->canopy_changed[i] = true;
  }
  AssembleResidual(y, yp, mode, work, residual);
}

void Sm2Model::ComputePayload(const double* y, const Sm1Mode& mode, Sm2Quantities* out) const {
  const Sm1Parameters& P = parameters_.payload;
  Sm1Quantities& Q = out->payload;

  // 1. Payload kinematics and environment; the gust at the payload's place on its air path.
  const double altitude_m = -y[L1::kDown];
  const Eigen::Vector3d gust_E = parameters_.gusts
                                     ? parameters_.gusts->GustNed(y[L1::kPath], altitude_m)
                                     : Eigen::Vector3d::Zero();
  payload_model_.ComputePayloadState(y, mode, gust_E, &Q);

  // 2. Payload aerodynamics in total angle of attack alpha_t = acos(u / V) and aerodynamic roll
  // phi_a = atan2(v, w) (MODEL.md, "SM2", item 1). The table's pitch-plane coefficients at
  // alpha = alpha_t are those of the plane containing the axis and the velocity; rotating that
  // plane by phi_a about x puts the normal force along n = (0, sin phi_a, cos phi_a) and the
  // moment about m = (0, cos phi_a, -sin phi_a). Damping is isotropic across the axis.
  const double V = Q.airspeed_m_s;
  const double d = P.reference_diameter_m;
  const double u = Q.v_air_B_m_s[0], v = Q.v_air_B_m_s[1], w = Q.v_air_B_m_s[2];
  // alpha_t as atan2(cross-flow, u): the same angle, accurate near 0 and pi.
  const double cross = std::sqrt(v * v + w * w);
  const double alpha_t = V > 0 ? FastAtan2(cross, u) : M_PI;
  Q.table_alpha_rad = alpha_t;
  // sin and cos of phi_a = atan2(v, w) (phi_a = 0 without cross-flow).
  const double s_phi = cross > 0 ? v / cross : 0.0, c_phi = cross > 0 ? w / cross : 1.0;
  const Eigen::Vector3d normal_B(0, s_phi, c_phi);
  const Eigen::Vector3d moment_axis_B(0, c_phi, -s_phi);
  const LongitudinalCoefficients c = P.aero.Evaluate(alpha_t);
  const Eigen::Vector3d& rates = Q.w_B_rad_s;
  const double q_plane = rates.dot(moment_axis_B);
  const double qbar_S = 0.5 * Q.air.density_kg_m3 * V * reference_area_m2_;  // 1/2 rho V S
  Eigen::Vector3d force_B = qbar_S * (Eigen::Vector3d(V * c.cx + c.cxq * q_plane * d, 0, 0) +
                                      (V * c.cz + c.czq * q_plane * d) * normal_B);
  // Drag along the air velocity (PayloadAeroOptions::cd), as in SM1: a sphere is the same body
  // in both models.
  if (P.aero_options.cd != 0) force_B -= (qbar_S * P.aero_options.cd) * Q.v_air_B_m_s;
  const Eigen::Vector3d moment_ref_B =
      qbar_S * d *
      (Eigen::Vector3d(c.clp * rates[0] * d, 0, 0) + V * c.cm * moment_axis_B +
       c.cmq * d * Eigen::Vector3d(0, rates[1], rates[2]));
  Q.aero_force_B_N = force_B;
  Q.aero_moment_B_Nm = moment_ref_B + (P.aero_reference_cg_B_m - mode.mass.cg_B_m).cross(force_B);
}

void Sm2Model::ComputeSuspension(double t_s, const double* y, const Sm1Mode& mode,
                                 Sm2Quantities* out) const {
  Sm1Quantities& Q = out->payload;
  // The payload's kinematics (stage 1), then each canopy's kinematics and suspension (stage 3):
  // the elements' geometry and tensions need no air.
  Sm1Model::ComputePayloadKinematics(y, &Q);
  ComputeCanopies(t_s, y, mode, CanopyPart::kElements, out);
}

void Sm2Model::ComputeCanopies(double t_s, const double* y, const Sm1Mode& mode, CanopyPart part,
                               Sm2Quantities* out) const {
  Sm1Quantities& Q = out->payload;
  out->canopies.resize(parameters_.parachutes.size());
  Q.parachutes.resize(parameters_.parachutes.size());
  Q.riser_force_B_N.setZero();
  Q.riser_moment_B_Nm.setZero();
  for (size_t i = 0; i < parameters_.parachutes.size(); ++i) {
    if (!mode.parachutes[i].active()) {
      ClearCanopy(static_cast<int>(i), out);
      continue;
    }
    ComputeCanopy(t_s, y, mode, static_cast<int>(i), part, out);
  }
}

void Sm2Model::ClearCanopy(int index, Sm2Quantities* out) const {
  Sm2CanopyQuantities& C = out->canopies[static_cast<size_t>(index)];
  // Only ComputeCanopy writes these: a canopy that stays inactive is cleared once.
  if (C.cleared) return;
  out->payload.parachutes[static_cast<size_t>(index)] = ParachuteQuantities{};
  C.elements.resize(static_cast<size_t>(ElementCount(index)));
  std::fill(C.elements.begin(), C.elements.end(), Sm2ElementQuantities{});
  C.cleared = true;
}

void Sm2Model::ComputeCanopy(double t_s, const double* y, const Sm1Mode& mode, int index,
                             CanopyPart part, Sm2Quantities* out) const {
  const Sm1Parameters& P = parameters_.payload;
  const Sm2ParachuteParameters& chute = parameters_.parachutes[static_cast<size_t>(index)];
  const Sm2SuspensionParameters& sus = chute.suspension;
  const ParachuteMode& m = mode.parachutes[static_cast<size_t>(index)];
  Sm1Quantities& Q = out->payload;
  Sm2CanopyQuantities& C = out->canopies[static_cast<size_t>(index)];
  ParachuteQuantities& pq = Q.parachutes[static_cast<size_t>(index)];
  pq = ParachuteQuantities{};
  C.cleared = false;
  // Each element's quantities are all set below; those of cut elements are zero.
  C.elements.resize(static_cast<size_t>(ElementCount(index)));

  // Canopy kinematics.
  const int b = L2::Base(index);
  const Eigen::Vector3d r_c_E = Vec(y + b + L2::kCanopyPosition);
  C.v_C_m_s = Vec(y + b + L2::kCanopyVelocity);
  C.C_CE = EarthToBodyNormalised(Eigen::Map<const Eigen::Vector4d>(y + b + L2::kCanopyQuaternion));
  C.w_C_rad_s = Vec(y + b + L2::kCanopyRate);
  const Eigen::Vector3d joint_E = Vec(y + b + L2::kJointPosition);
  const Eigen::Vector3d v_c_E = C.C_CE.transpose() * C.v_C_m_s;

  const Eigen::Vector3d r_p_E = Vec(y + L1::kNorth);

  // The air, the aerodynamics and the added mass: the canopy's own quantities.
  if (part == CanopyPart::kAll) {
    // Environment at the canopy. The frozen gust field is met a separation later on the path.
    C.altitude_m = -r_c_E[2];
    const AirProperties& air = C.air_at_last_altitude.At(*P.atmosphere, C.altitude_m);
    C.density_kg_m3 = air.density_kg_m3;
    // The air's velocity (wind plus gust), NED; the gust at the canopy's place on the air path,
    // the payload's s_c less the canopy's distance behind it.
    Eigen::Vector3d air_velocity_E = P.wind.VelocityE(C.altitude_m);
    if (parameters_.gusts) {
      air_velocity_E +=
          parameters_.gusts->GustNed(y[L1::kPath] - (r_p_E - r_c_E).norm(), C.altitude_m);
    }
    C.wind_C_m_s = C.C_CE * air_velocity_E;
    C.v_air_C_m_s = C.v_C_m_s - C.wind_C_m_s;
    C.airspeed_m_s = C.v_air_C_m_s.norm();

    // Drag-area schedule (eq. 14) and the canopy's aerodynamics: the table gives the shape of
    // the loads, scaled so that at alpha = 0 the tangential force is SM1's drag
    // 1/2 rho V^2 (C_D S) eta (MODEL.md, "SM2", item 4): reference area (C_D S)(t) eta / C_T(0).
    const double fraction = DragAreaFraction(m.fill, t_s);
    pq.drag_area_m2 = chute.common.full_drag_area_m2 * fraction;
    const ParachuteConstants& K = constants_[static_cast<size_t>(index)];
    const double reference_area_m2 = pq.drag_area_m2 * chute.common.wake_efficiency / K.ct0;
    // The aerodynamic axis may be tilted about y_C by the trim offset (an asymmetric canopy).
    if (K.has_trim_offset) {
      const CanopyAeroLoads loads =
          CanopyAeroLoadsAt(chute.aero, K.R_AC * C.v_air_C_m_s, K.R_AC * C.w_C_rad_s,
                            air.density_kg_m3, reference_area_m2, chute.reference_length_m);
      C.aero_force_C_N = K.R_AC.transpose() * loads.force_C_N;
      C.aero_moment_C_Nm = K.R_AC.transpose() * loads.moment_C_Nm;
    } else {
      const CanopyAeroLoads loads =
          CanopyAeroLoadsAt(chute.aero, C.v_air_C_m_s, C.w_C_rad_s, air.density_kg_m3,
                            reference_area_m2, chute.reference_length_m);
      C.aero_force_C_N = loads.force_C_N;
      C.aero_moment_C_Nm = loads.moment_C_Nm;
    }
    // Spin damping: q_dyn S D C_lp p D / V = rho V S D^2 C_lp p / 2.
    const double D = chute.reference_length_m;
    C.aero_moment_C_Nm[0] += 0.5 * air.density_kg_m3 * C.airspeed_m_s * reference_area_m2 * D * D *
                             chute.spin_damping_coefficient * C.w_C_rad_s[0];

    // Added mass (MODEL.md, "SM2", item 3): axial as SM1's m_a (eq. 10), normal and rotational in
    // proportion; it follows the density (and, if asked, the inflation) of the canopy.
    const double per_density = K.added_mass_per_density_m3;
    const double density_rate = air.density_gradient_kg_m4 * (-v_c_E[2]);
    double axial = per_density * air.density_kg_m3;
    double axial_rate = per_density * density_rate;
    if (chute.common.added_mass_follows_inflation) {
      const double f15 = fraction * std::sqrt(fraction);
      const double rate = DragAreaFractionRate(m.fill, t_s);
      axial = per_density * air.density_kg_m3 * f15;
      axial_rate =
          per_density * (density_rate * f15 + air.density_kg_m3 * 1.5 * std::sqrt(fraction) * rate);
    }
    if (!chute.common.keep_added_mass_rate) axial_rate = 0;
    C.added = {axial, chute.normal_added_mass_ratio * axial,
               chute.rotational_added_inertia_m2 * axial};
    C.added_rate = {axial_rate, chute.normal_added_mass_ratio * axial_rate,
                    chute.rotational_added_inertia_m2 * axial_rate};
  }

  // Suspension geometry: the confluence point at the end of the rigid lines, the attachment
  // points on the payload. The payload's lever arms and rates are taken to Earth axes once:
  // C^T (w x a) = (C^T w) x (C^T a).
  const Eigen::Vector3d lines_C(sus.lines_length_m, 0, 0);
  const Eigen::Vector3d confluence_E = r_c_E + C.C_CE.transpose() * lines_C;
  const Eigen::Vector3d confluence_rate_E = v_c_E + C.C_CE.transpose() * C.w_C_rad_s.cross(lines_C);
  const Eigen::Matrix3d C_EB = Q.C_BE.transpose();
  const Eigen::Vector3d w_payload_E = C_EB * Q.w_B_rad_s;
  const int n_elements = ElementCount(index);
  std::array<ElementGeometry, 1 + kMaxBridles> elements;
  Eigen::Vector3d reference_rate_E = Eigen::Vector3d::Zero();
  int intact_bridles = 0;
  for (int k = 0; k < n_elements; ++k) {
    ElementGeometry& g = elements[static_cast<size_t>(k)];
    g.intact = ElementIntact(m, k);
    g.taut = g.intact && ElementTaut(m, k);
    double rest_length_m = 0;
    if (k == kRiserElement) {
      g.far_E_m = confluence_E;
      g.far_rate_E_m_s = confluence_rate_E;
      g.arm_E_m.setZero();
      rest_length_m = sus.riser_length_m;
      g.stiffness_N_m = sus.riser_stiffness_N_m;
      g.damping_N_s_m = sus.riser_damping_N_s_m;
    } else {
      g.arm_E_m =
          C_EB * (sus.bridle_attachments_B_m[static_cast<size_t>(k - 1)] - mode.mass.cg_B_m);
      g.far_E_m = r_p_E + g.arm_E_m;
      g.far_rate_E_m_s = Q.v_E_m_s + w_payload_E.cross(g.arm_E_m);
      rest_length_m = sus.bridle_lengths_m[static_cast<size_t>(k - 1)];
      g.stiffness_N_m = sus.bridle_stiffness_N_m;
      g.damping_N_s_m = sus.bridle_damping_N_s_m;
      if (g.intact) {
        reference_rate_E += g.far_rate_E_m_s;
        ++intact_bridles;
      }
    }
    const Eigen::Vector3d span_E = joint_E - g.far_E_m;
    const double length_m = span_E.norm();
    g.unit_E =
        length_m > 1e-9 ? Eigen::Vector3d(span_E * (1.0 / length_m)) : Eigen::Vector3d::UnitZ();
    g.elongation_m = length_m - rest_length_m;
  }
  reference_rate_E =
      intact_bridles > 0 ? Eigen::Vector3d(reference_rate_E / intact_bridles) : Q.v_E_m_s;

  // The massless joint: the forces on it balance, sum_e -T_e u_e + c_reg (X_ref' - J') = 0,
  // with T_e = k_e delta_e + c_e u_e.(J' - X_e') for every taut element. That is linear in J':
  //   [c_reg I + sum c_e u_e u_e^T] J' = c_reg X_ref' + sum (c_e u_e.X_e' - k_e delta_e) u_e,
  // a symmetric positive definite 3x3 system (MODEL.md, "SM2", item 5), its smallest eigenvalue
  // at least the regulariser: solved by cofactors from its upper triangle.
  const double c_reg = sus.joint_regularisation_N_s_m;
  double a00 = c_reg, a01 = 0, a02 = 0, a11 = c_reg, a12 = 0, a22 = c_reg;
  Eigen::Vector3d rhs = c_reg * reference_rate_E;
  for (int k = 0; k < n_elements; ++k) {
    const ElementGeometry& g = elements[static_cast<size_t>(k)];
    if (!g.taut) continue;
    const Eigen::Vector3d& u = g.unit_E;
    const Eigen::Vector3d cu = g.damping_N_s_m * u;
    a00 += cu[0] * u[0];
    a01 += cu[0] * u[1];
    a02 += cu[0] * u[2];
    a11 += cu[1] * u[1];
    a12 += cu[1] * u[2];
    a22 += cu[2] * u[2];
    rhs += (cu.dot(g.far_rate_E_m_s) - g.stiffness_N_m * g.elongation_m) * u;
  }
  C.joint_velocity_E_m_s = SolveSymmetric3(a00, a01, a02, a11, a12, a22, rhs);

  // Tensions, and their loads on the canopy (riser, at the confluence point) and on the payload
  // (bridles, at the attachment points, summed in Earth axes): each element pulls its far end
  // towards the joint.
  Eigen::Vector3d canopy_force_E = Eigen::Vector3d::Zero();
  Eigen::Vector3d bridle_force_E = Eigen::Vector3d::Zero();
  Eigen::Vector3d bridle_moment_E = Eigen::Vector3d::Zero();
  for (int k = 0; k < n_elements; ++k) {
    const ElementGeometry& g = elements[static_cast<size_t>(k)];
    Sm2ElementQuantities& eq = C.elements[static_cast<size_t>(k)];
    if (!g.intact) {
      eq = Sm2ElementQuantities{};
      continue;
    }
    eq.elongation_m = g.elongation_m;
    eq.elongation_rate_m_s = g.unit_E.dot(C.joint_velocity_E_m_s - g.far_rate_E_m_s);
    eq.tension_N = RiserForceN(g.taut, g.stiffness_N_m, g.damping_N_s_m, eq.elongation_m,
                               eq.elongation_rate_m_s);
    eq.switch_value = RiserSwitchFunction(g.stiffness_N_m, g.damping_N_s_m, eq.elongation_m,
                                          eq.elongation_rate_m_s);
    if (part == CanopyPart::kElements) continue;
    const Eigen::Vector3d pull_E = eq.tension_N * g.unit_E;
    if (k == kRiserElement) {
      canopy_force_E += pull_E;
    } else {
      bridle_force_E += pull_E;
      bridle_moment_E += g.arm_E_m.cross(pull_E);
    }
  }
  if (part == CanopyPart::kElements) return;
  // Torsion about the riser axis (suspension_torsion.h), while the riser and a bridle hold the
  // payload: equal and opposite couples on canopy and payload.
  Eigen::Vector3d twist_moment_on_canopy_E = Eigen::Vector3d::Zero();
  C.sin_twist = C.twist_rate_rad_s = C.twist_moment_Nm = 0;
  const bool has_torsion = sus.torsional_stiffness_N_m_rad > 0 ||
                           sus.torsion_radius_of_gyration_m > 0 ||
                           sus.torsional_damping_N_m_s_rad > 0;
  if (has_torsion && intact_bridles > 0) {
    const Eigen::Vector3d& axis_E = elements[kRiserElement].unit_E;  // canopy towards payload
    const double r_g = sus.torsion_radius_of_gyration_m;
    const double riser_tension_N = std::max(C.elements[kRiserElement].tension_N, 0.0);
    const double stiffness =
        sus.torsional_stiffness_N_m_rad +
        (r_g > 0 ? TensionTorsionalStiffnessN_m_rad(riser_tension_N, r_g, sus.riser_length_m) : 0);
    const SuspensionTwist twist = SuspensionTwistMoment(
        axis_E, C.C_CE.row(1).transpose(), Q.C_BE.row(1).transpose(),
        C.C_CE.transpose() * C.w_C_rad_s, w_payload_E, stiffness, sus.torsional_damping_N_m_s_rad);
    twist_moment_on_canopy_E = twist.moment_on_canopy_E_Nm;
    C.sin_twist = twist.sin_twist;
    C.twist_rate_rad_s = twist.twist_rate_rad_s;
    C.twist_moment_Nm = twist.moment_on_canopy_E_Nm.dot(axis_E);
  }
  Q.riser_force_B_N += Q.C_BE * bridle_force_E;
  Q.riser_moment_B_Nm += Q.C_BE * (bridle_moment_E - twist_moment_on_canopy_E);
  C.suspension_force_C_N = C.C_CE * canopy_force_E;
  C.suspension_moment_C_Nm =
      lines_C.cross(C.suspension_force_C_N) + C.C_CE * twist_moment_on_canopy_E;

  const Sm2ElementQuantities& riser = C.elements[kRiserElement];
  if (part != CanopyPart::kAll) return;
  pq.drag_N = C.aero_force_C_N.norm();
  pq.added_mass_kg = C.added.axial_kg;
  pq.added_mass_rate_kg_s = C.added_rate.axial_kg;
  pq.elongation_m = riser.elongation_m;
  pq.elongation_rate_m_s = riser.elongation_rate_m_s;
  pq.riser_force_N = riser.tension_N;
  pq.speed_m_s = C.airspeed_m_s;
}

void Sm2Model::AssembleResidual(const double* y, const double* yp, const Sm1Mode& mode,
                                const Sm2Quantities& quantities, double* residual) const {
  // Payload rows: SM1's (its suspension loads are the bridles').
  payload_model_.AssembleResidual(y, yp, mode, quantities.payload, residual);

  const Sm1Quantities& Q = quantities.payload;
  for (size_t i = 0; i < parameters_.parachutes.size(); ++i) {
    const int b = L2::Base(static_cast<int>(i));
    double* r = residual + b;
    const double* dy = yp + b;
    if (!mode.parachutes[i].active()) {
      for (int k = 0; k < L2::kParachuteSize; ++k) r[k] = dy[k];
      continue;
    }
    const Sm2ParachuteParameters& chute = parameters_.parachutes[i];
    const Sm2CanopyQuantities& C = quantities.canopies[i];
    const Eigen::Vector3d& v = C.v_C_m_s;
    const Eigen::Vector3d& w = C.w_C_rad_s;
    const Eigen::Vector3d v_dot = Vec(dy + L2::kCanopyVelocity);
    const Eigen::Vector3d w_dot = Vec(dy + L2::kCanopyRate);

    // Position: r_c' = C_CE^T v.
    Eigen::Map<Eigen::Vector3d>(r + L2::kCanopyPosition) =
        Vec(dy + L2::kCanopyPosition) - C.C_CE.transpose() * v;

    // Kirchhoff's equations about the canopy's centre, body plus entrained fluid (MODEL.md,
    // "SM2", item 3): with the body's generalised velocity nu = (v, w) (inertial) and the
    // fluid's nu_r = (v - wind_C, w),
    //   M_b nu' + M_a nu_r' + K(M_b, nu) + K(M_a, nu_r) + M_a' nu_r = tau,
    // K(M, nu) = (w x P, w x H + v x P) the Kirchhoff coupling (the fluid's v_r x A v_r is the
    // Munk moment), nu_r' = nu' + (w x wind_C, 0) for a wind steady in the Earth frame.
    // M_b, M_a and M_a' are diagonal (about the canopy's centre, sm2.h): held as diagonals.
    const Vector6d& M_body = constants_[i].body_mass_diagonal;
    const Vector6d M_fluid = AddedMassDiagonal(C.added);
    const Vector6d M_fluid_rate = AddedMassDiagonal(C.added_rate);
    Vector6d nu, nu_r, nu_dot, nu_r_dot;
    nu << v, w;
    nu_r << C.v_air_C_m_s, w;
    nu_dot << v_dot, w_dot;
    nu_r_dot << v_dot + w.cross(C.wind_C_m_s), w_dot;
    Vector6d tau;
    tau << C.aero_force_C_N + C.suspension_force_C_N +
               chute.common.mass_kg * Q.gravity_m_s2 * C.C_CE.col(2),
        C.aero_moment_C_Nm + C.suspension_moment_C_Nm;
    const Vector6d kirchhoff = M_body.cwiseProduct(nu_dot) + M_fluid.cwiseProduct(nu_r_dot) +
                               KirchhoffCouplingDiagonal(M_body, nu) +
                               KirchhoffCouplingDiagonal(M_fluid, nu_r) +
                               M_fluid_rate.cwiseProduct(nu_r) - tau;
    Eigen::Map<Eigen::Vector3d>(r + L2::kCanopyVelocity) = kirchhoff.head<3>();
    Eigen::Map<Eigen::Vector3d>(r + L2::kCanopyRate) = kirchhoff.tail<3>();

    // Attitude kinematics with norm stabilisation.
    const Eigen::Map<const Eigen::Vector4d> e(y + b + L2::kCanopyQuaternion);
    Eigen::Map<Eigen::Vector4d>(r + L2::kCanopyQuaternion) =
        Eigen::Map<const Eigen::Vector4d>(dy + L2::kCanopyQuaternion) -
        QuaternionRate(e, w, parameters_.payload.quaternion_norm_gain_1_s);

    // The joint moves as its force balance says.
    Eigen::Map<Eigen::Vector3d>(r + L2::kJointPosition) =
        Vec(dy + L2::kJointPosition) - C.joint_velocity_E_m_s;
  }
}

void Sm2Model::Residual(double t_s, const double* y, const double* yp, const Sm1Mode& mode,
                        Sm2Quantities* scratch, double* residual) const {
  ComputeQuantities(t_s, y, mode, scratch);
  AssembleResidual(y, yp, mode, *scratch, residual);
}

void Sm2Model::InitializeAtLineStretch(double* y, const Sm1Mode& mode, int index,
                                       double velocity_deficit_m_s, double slack_m) const {
  const Sm2ParachuteParameters& chute = parameters_.parachutes[static_cast<size_t>(index)];
  const Sm2SuspensionParameters& sus = chute.suspension;
  const ParachuteMode& m = mode.parachutes[static_cast<size_t>(index)];
  Sm2Quantities q;
  q.canopies.resize(parameters_.parachutes.size());
  Sm1Quantities& Q = q.payload;
  const Eigen::Vector3d gust_E = parameters_.gusts
                                     ? parameters_.gusts->GustNed(y[L1::kPath], -y[L1::kDown])
                                     : Eigen::Vector3d::Zero();
  payload_model_.ComputePayloadState(y, mode, gust_E, &Q);

  // The path direction (air-relative), straight down if the payload is at rest in the air.
  const Eigen::Vector3d along_E = Q.airspeed_m_s > 1e-6
                                      ? Eigen::Vector3d(Q.v_air_E_m_s / Q.airspeed_m_s)
                                      : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d r_p_E = Vec(y + L1::kNorth);
  std::vector<Eigen::Vector3d> attach_E;
  std::vector<double> lengths_m;
  Eigen::Vector3d centroid_E = Eigen::Vector3d::Zero();
  for (int k = 0; k < m.bridles_left; ++k) {
    const Eigen::Vector3d arm_B =
        sus.bridle_attachments_B_m[static_cast<size_t>(k)] - mode.mass.cg_B_m;
    attach_E.push_back(r_p_E + Q.C_BE.transpose() * arm_B);
    lengths_m.push_back(sus.bridle_lengths_m[static_cast<size_t>(k)] - slack_m);
    centroid_E += attach_E.back();
  }
  if (!attach_E.empty()) centroid_E /= static_cast<double>(attach_E.size());

  // The joint behind the attachment points on the path, as far as the most stretched bridle
  // allows: the largest s with max_i(|P - s t - P_i| - l_i) <= 0 (bisection; the function grows
  // with s beyond the attachment spread).
  auto overstretch = [&](double s) {
    double worst = -1e300;
    for (size_t k = 0; k < attach_E.size(); ++k) {
      worst = std::max(worst, (centroid_E - s * along_E - attach_E[k]).norm() - lengths_m[k]);
    }
    return worst;
  };
  double lo = 0, hi = 0;
  for (size_t k = 0; k < attach_E.size(); ++k) {
    hi = std::max(hi, lengths_m[k] + (attach_E[k] - centroid_E).norm());
  }
  if (!attach_E.empty() && overstretch(0) < 0) {
    for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
      const double mid = 0.5 * (lo + hi);
      (overstretch(mid) <= 0 ? lo : hi) = mid;
    }
  }
  const Eigen::Vector3d joint_E = centroid_E - lo * along_E;
  const Eigen::Vector3d confluence_E = joint_E - (sus.riser_length_m - slack_m) * along_E;
  const Eigen::Vector3d centre_E = confluence_E - sus.lines_length_m * along_E;

  // Canopy axes: x along the path, y as close to the payload's y as possible.
  const Eigen::Vector3d payload_y_E = Q.C_BE.row(1).transpose();
  Eigen::Vector3d y_axis = payload_y_E - payload_y_E.dot(along_E) * along_E;
  if (y_axis.norm() < 1e-6) y_axis = along_E.unitOrthogonal();
  y_axis.normalize();
  Eigen::Matrix3d C_CE;
  C_CE.row(0) = along_E.transpose();
  C_CE.row(1) = y_axis.transpose();
  C_CE.row(2) = along_E.cross(y_axis).transpose();
  const Quaternion e_c = QuaternionFromEarthToBody(C_CE);
  const Eigen::Vector3d v_c_E = Q.v_E_m_s - velocity_deficit_m_s * along_E;

  double* block = y + L2::Base(index);
  Eigen::Map<Eigen::Vector3d>(block + L2::kCanopyPosition) = centre_E;
  Eigen::Map<Eigen::Vector3d>(block + L2::kCanopyVelocity) = C_CE * v_c_E;
  Eigen::Map<Eigen::Vector4d>(block + L2::kCanopyQuaternion) = e_c;
  Eigen::Map<Eigen::Vector3d>(block + L2::kCanopyRate).setZero();
  Eigen::Map<Eigen::Vector3d>(block + L2::kJointPosition) = joint_E;
}

}  // namespace parasim::physics
