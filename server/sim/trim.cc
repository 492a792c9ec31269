#include "sim/trim.h"

#include <cmath>
#include <sstream>

#include "physics/quaternion.h"
#include "solver/kinsol_solver.h"

namespace parasim::sim {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
using L = physics::Sm1StateLayout;

// The SM1 state for a longitudinal candidate (V, alpha, theta) with zero sideslip and rates.
std::vector<double> StateFor(const physics::Sm1Model& model, const TrimRequest& request, double V,
                             double alpha, double theta) {
  std::vector<double> y(static_cast<size_t>(model.layout().size()), 0.0);
  const physics::Quaternion e =
      physics::QuaternionFromEuler(0.0, theta, request.heading_deg * kDegToRad);
  const Eigen::Matrix3d C_BE = physics::EarthToBody(e);
  const Eigen::Vector3d v_air_B(V * std::cos(alpha), 0.0, V * std::sin(alpha));
  const Eigen::Vector3d v_B =
      v_air_B + C_BE * model.parameters().wind.VelocityE(request.altitude_m);
  for (int i = 0; i < 3; ++i) y[L::kU + i] = v_B[i];
  for (int i = 0; i < 4; ++i) y[L::kE0 + i] = e[i];
  y[L::kNorth] = request.north_m;
  y[L::kEast] = request.east_m;
  y[L::kDown] = -request.altitude_m;
  return y;
}

// Steady residual rows (y' = 0): body x and z force balance, pitching moment.
Eigen::Vector3d SteadyResidual(const physics::Sm1Model& model, const physics::Sm1Mode& mode,
                               const std::vector<double>& y) {
  const std::vector<double> yp(y.size(), 0.0);
  std::vector<double> r(y.size(), 0.0);
  physics::Sm1Quantities q;
  model.Residual(0.0, y.data(), yp.data(), mode, &q, r.data());
  return Eigen::Vector3d(r[L::kU], r[L::kW], r[L::kQ]);
}

}  // namespace

StatusOr<TrimResult> TrimStabilisedFall(const physics::Sm1Model& model,
                                        const physics::Sm1Mode& mode, const TrimRequest& request) {
  const physics::Sm1Parameters& P = model.parameters();
  const double rho = P.atmosphere->At(request.altitude_m).density_kg_m3;
  const double area = M_PI * P.reference_diameter_m * P.reference_diameter_m / 4;
  const double weight_N = mode.mass.mass_kg * P.gravity_m_s2;
  double V0 = request.airspeed_guess_m_s;
  if (V0 <= 0) {
    // Start from the ballistic terminal speed with the axial force at alpha = 180 deg, heat
    // shield first: the statically stable branch, so the solve does not find a tumbling state.
    const double cx_180 = P.aero_2d ? P.aero_2d->Evaluate(M_PI, 0.0).cx : P.aero.Evaluate(M_PI).cx;
    const double cx = std::max(0.05, std::abs(cx_180));
    V0 = std::sqrt(2 * weight_N / (rho * area * cx));
  }
  const double gamma_fixed = request.flight_path_angle_deg * kDegToRad;
  const double moment_scale = weight_N * P.reference_diameter_m;

  TrimResult result;
  Eigen::VectorXd solution;
  if (!request.fix_flight_path) {
    solver::NonlinearFunction f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r) {
      if (!(x[0] > 0)) return false;
      *r = SteadyResidual(model, mode, StateFor(model, request, x[0], x[1], x[2]));
      return true;
    };
    Eigen::VectorXd x0(3), xs(3), fs(3);
    x0 << V0, M_PI, M_PI + (-M_PI / 2);  // alpha 180 deg, theta = gamma + alpha with gamma -90
    xs << 1 / V0, 1.0, 1.0;
    fs << 1 / weight_N, 1 / weight_N, 1 / moment_scale;
    auto solved = solver::SolveNonlinear(f, x0, xs, fs);
    if (!solved.ok()) {
      return Status(StatusCode::kFailedPrecondition, "trim at " +
                                                         std::to_string(request.altitude_m) +
                                                         " m failed: " + solved.status().message());
    }
    solution = solved->x;
    result.iterations = solved->iterations;
  } else {
    // Unknowns (V, alpha); theta = gamma + alpha. Residuals: moment and the force along the path.
    auto state_of = [&](const Eigen::VectorXd& x) {
      return StateFor(model, request, x[0], x[1], gamma_fixed + x[1]);
    };
    solver::NonlinearFunction f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* r) {
      if (!(x[0] > 0)) return false;
      const Eigen::Vector3d rows = SteadyResidual(model, mode, state_of(x));
      // Force residual along the air-relative velocity (cos a, 0, sin a) in body axes.
      r->resize(2);
      (*r)[0] = rows[0] * std::cos(x[1]) + rows[1] * std::sin(x[1]);
      (*r)[1] = rows[2];
      return true;
    };
    Eigen::VectorXd x0(2), xs(2), fs(2);
    x0 << V0, M_PI;
    xs << 1 / V0, 1.0;
    fs << 1 / weight_N, 1 / moment_scale;
    auto solved = solver::SolveNonlinear(f, x0, xs, fs);
    if (!solved.ok()) {
      return Status(StatusCode::kFailedPrecondition,
                    "trim at fixed flight-path angle failed: " + solved.status().message());
    }
    solution.resize(3);
    solution << solved->x[0], solved->x[1], gamma_fixed + solved->x[1];
    result.iterations = solved->iterations;
  }

  const double V = solution[0], alpha = physics::WrapTwoPi(solution[1]);
  const double theta = solution[2];
  result.airspeed_m_s = V;
  result.alpha_deg = alpha / kDegToRad;
  result.state = StateFor(model, request, V, alpha, theta);
  const Eigen::Vector3d pitch =
      physics::EulerFromQuaternion(Eigen::Map<const Eigen::Vector4d>(result.state.data() + L::kE0));
  result.pitch_deg = pitch[1] / kDegToRad;
  physics::Sm1Quantities q;
  model.ComputeQuantities(0.0, result.state.data(), mode, &q);
  result.flight_path_angle_deg = physics::Sm1Model::AirFlightPathRad(q) / kDegToRad;
  const Eigen::Vector3d rows = SteadyResidual(model, mode, result.state);
  result.force_x_N = rows[0];
  result.force_z_N = rows[1];
  result.moment_N_m = rows[2];
  // Static stability: the moment's slope in alpha at fixed flight path (rotate the body only).
  const double h = 1e-4;
  const double m_plus =
      -SteadyResidual(model, mode, StateFor(model, request, V, alpha + h, theta + h))[2];
  const double m_minus =
      -SteadyResidual(model, mode, StateFor(model, request, V, alpha - h, theta - h))[2];
  result.pitch_stiffness_N_m_rad = (m_plus - m_minus) / (2 * h);
  if (!(result.pitch_stiffness_N_m_rad < 0)) {
    std::ostringstream os;
    os << "trim found alpha = " << result.alpha_deg
       << " deg, which is not statically stable (dM/dalpha = " << result.pitch_stiffness_N_m_rad
       << " N m/rad); check the aerodynamic table and the CG";
    return Status(StatusCode::kFailedPrecondition, os.str());
  }
  return result;
}

}  // namespace parasim::sim
