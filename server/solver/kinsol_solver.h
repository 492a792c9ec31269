// An adapter around SUNDIALS KINSOL (Newton with line search, dense direct linear solver,
// finite-difference Jacobian) for small square nonlinear systems such as trim.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "common/status.h"

namespace parasim::solver {

/// f(x) into residual; return false if f cannot be evaluated at x (KINSOL backs off).
using NonlinearFunction = std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd* residual)>;

struct NonlinearSettings {
  double function_tolerance = 1e-10;  ///< on the scaled residual max norm
  double step_tolerance = 1e-13;
  long max_iterations = 200;
};

struct NonlinearResult {
  Eigen::VectorXd x;
  long iterations = 0;
  long function_evals = 0;
  double scaled_residual_norm = 0;
};

/// Solves f(x) = 0 from x0. x_scale and f_scale are KINSOL's diagonal scalings (1 / typical
/// magnitude of each unknown and each residual). Failure to converge returns a Status that says
/// why (KINSOL's own message) and where it stopped.
StatusOr<NonlinearResult> SolveNonlinear(const NonlinearFunction& f, const Eigen::VectorXd& x0,
                                         const Eigen::VectorXd& x_scale,
                                         const Eigen::VectorXd& f_scale,
                                         const NonlinearSettings& settings = {});

}  // namespace parasim::solver
