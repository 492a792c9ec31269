#include "sim/sm2_setup.h"

#include <algorithm>
#include <cmath>

#include "physics/added_mass.h"
#include "physics/riser.h"
#include "sim/sm1_setup.h"

namespace parasim::sim {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

StatusOr<physics::Sm2Parameters> MakeSm2Parameters(const mission::Mission& mission) {
  physics::Sm2Parameters p;
  p.payload = MakeSm1Parameters(mission);
  // SM2's payload aerodynamics are those of an axisymmetric body in d / V: it takes S and C_D
  // (drag along the air velocity) but not the per-axis options of the NASA check bodies.
  const physics::PayloadAeroOptions& o = p.payload.aero_options;
  if (o.span_m > 0 || o.chord_m > 0 || o.half_length_rates || o.cnr || o.cy_beta != 0 ||
      o.cl_beta != 0 || o.cn_beta != 0) {
    return InvalidArgumentError(
        "vehicle.aerodynamics: span_m, chord_m, rate_normalisation, Cnr, CYbeta, Clbeta and "
        "Cnbeta are SM1 only (run with --model sm1, or leave them out for SM2)");
  }
  // SM2 looks its table up at the total angle of attack alone: a table's lateral columns or a
  // 2-D table would be silently dropped, so they are refused (docs/tables-format.md).
  if (p.payload.aero_2d) {
    return InvalidArgumentError(
        "vehicle.aerodynamics.table_2d: " + mission.vehicle.aero.table_path +
        ": a 2-D (alpha, beta) table is SM1 only (run with --model sm1, or "
        "give SM2 a 1-D `table`)");
  }
  if (p.payload.aero.lateral_columns().any()) {
    return InvalidArgumentError(
        "vehicle.aerodynamics.table: " + mission.vehicle.aero.table_path +
        ": the columns Cnr, CYbeta, Clbeta, Cnbeta and CD are SM1 only (run with --model sm1, or "
        "leave them out of the table for SM2)");
  }
  if (mission.environment.earth.model != mission::EarthModel::kFlat) {
    return InvalidArgumentError(
        "environment.earth.model: SM2 runs over a flat Earth only (run "
        "with --model sm1, or use earth model 'flat')");
  }
  const std::vector<physics::Sm1ParachuteParameters> common = p.payload.parachutes;
  p.payload.parachutes.clear();
  for (size_t i = 0; i < mission.parachutes.size(); ++i) {
    const mission::Parachute& chute = mission.parachutes[i];
    const mission::Sm2Parachute& s = chute.sm2;
    if (s.aero_table_path.empty()) {
      return InvalidArgumentError("parachutes[" + std::to_string(i) + "] (" + chute.name +
                                  "): sm2.aero_table: required by the SM2 model (a canopy "
                                  "table, docs/tables-format.md; e.g. "
                                  "config/aero/drogue_conical_ribbon.csv)");
    }
    physics::Sm2ParachuteParameters c;
    c.common = common[i];
    c.aero = s.aero;
    // A cluster is one equivalent canopy: the diameter of the same total area.
    const double n = chute.canopy_count;
    c.reference_length_m = chute.nominal_diameter_m * std::sqrt(n);
    // Added mass ratios from Lamb's spheroid of the inflated canopy (semi-axes h_c along the
    // axis, R across) unless given: a_n / a_x = k2 / k1, i_n / a_x = k' I_f / (k1 m_f).
    const double a = chute.inflated_height_m, b = chute.inflated_radius_m;
    const physics::SpheroidAddedMassCoefficients k = physics::LambSpheroidCoefficients(a, b);
    c.normal_added_mass_ratio = s.normal_added_mass_ratio.value_or(k.transverse / k.axial);
    c.rotational_added_inertia_m2 =
        s.rotational_added_inertia_m2.value_or(k.rotational * (a * a + b * b) / 5 / k.axial);
    // Canopy inertia unless given: a thin hemispherical shell of the equivalent radius about
    // its centre, (2/3) m R^2 about the axis and (5/12) m R^2 across it (estimate).
    const double r_eq = b * std::sqrt(n);
    const Eigen::Vector2d inertia = s.inertia_kg_m2.value_or(Eigen::Vector2d(
        2.0 / 3.0 * chute.mass_kg * r_eq * r_eq, 5.0 / 12.0 * chute.mass_kg * r_eq * r_eq));
    c.inertia_kg_m2 = Eigen::Vector3d(inertia[0], inertia[1], inertia[1]);
    c.trim_offset_rad = s.trim_offset_deg * kDegToRad;
    c.spin_damping_coefficient = s.spin_damping_coefficient;

    // Suspension: the riser takes what the lines and bridles leave of l_0; elements get
    // SM1's stiffnesses and one time constant c / k, so that riser and bridles in line give
    // SM1's k (eq. 2) and c (eq. 3).
    const mission::Suspension& sus = chute.suspension;
    physics::Sm2SuspensionParameters& e = c.suspension;
    e.lines_length_m = s.lines_length_m;
    e.riser_length_m = sus.unstretched_length_m - s.lines_length_m - s.bridle_length_m;
    e.riser_stiffness_N_m = sus.riser_stiffness_N_m;
    e.bridle_stiffness_N_m = sus.bridle_stiffness_N_m;
    const double k_series = physics::SeriesStiffnessN_m(sus.riser_stiffness_N_m,
                                                        sus.bridle_stiffness_N_m, sus.bridle_count);
    const double c_series = sus.damping_N_s_m
                                ? *sus.damping_N_s_m
                                : physics::DampingFromRatioN_s_m(sus.damping_ratio.value_or(0),
                                                                 k_series, chute.mass_kg);
    const double time_constant_s = c_series / k_series;
    e.riser_damping_N_s_m = time_constant_s * sus.riser_stiffness_N_m;
    e.bridle_damping_N_s_m = time_constant_s * sus.bridle_stiffness_N_m;
    // The joint's regulariser: 1 % of the stiffest element's damping. Enough to keep the
    // joint's fast lateral relaxation (time constant c_reg / (T / l)) from dominating the
    // Newton iterations (0.1 % took 2.7 times the residual evaluations on the ARD mission), small
    // enough to leave the results unchanged (ARD event altitudes within 0.1 m, peaks 0.1 %).
    e.joint_regularisation_N_s_m =
        std::max(1.0, 1e-2 * std::max(e.riser_damping_N_s_m, e.bridle_damping_N_s_m));
    // Torsion about the riser axis: a flat strap of width b has r_g = b / sqrt(12).
    e.torsional_stiffness_N_m_rad = s.torsional_stiffness_N_m_rad;
    e.torsion_radius_of_gyration_m = s.riser_width_m / std::sqrt(12.0);
    e.torsional_damping_N_m_s_rad = s.torsional_damping_N_m_s_rad;
    e.bridle_attachments_B_m = s.bridle_attachments_B_m;
    for (size_t j = 0; j < s.bridle_attachments_B_m.size(); ++j) {
      e.bridle_lengths_m.push_back(s.bridle_length_m + s.bridle_length_offsets_m[j]);
    }
    p.parachutes.push_back(c);
  }
  if (mission.sm2.turbulence) {
    physics::GustFieldParameters g;
    g.dryden = *mission.sm2.turbulence;
    g.spacing_m = mission.sm2.turbulence_spacing_m;
    g.ground_altitude_m = mission.integrator.ground_altitude_m;
    p.gusts = std::make_shared<physics::GustField>(g);
  }
  return p;
}

}  // namespace parasim::sim
