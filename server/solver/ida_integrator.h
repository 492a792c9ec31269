// An adapter around SUNDIALS IDA (variable-order, variable-step BDF for F(t, y, y') = 0) with a
// dense direct linear solver, root finding for events (on IDA's steps, by the adapter) and stop
// times for known discontinuities.
// It holds no physics: the system supplies the residual and the root functions.
// Setup follows the SUNDIALS examples' order (context, vectors, IDACreate/IDAInit, tolerances,
// matrix and linear solver), teardown the reverse; every return code is checked by one
// helper that names the failing call.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace parasim::solver {

class DaeSystem {
 public:
  virtual ~DaeSystem() = default;
  /// F(t, y, y') into r. Returns 0 on success, > 0 for a recoverable failure (IDA retries with a
  /// smaller step), < 0 for an unrecoverable one.
  virtual int Residual(double t, const double* y, const double* yp, double* r) = 0;
  /// Number of root functions; read again at every Restart.
  virtual int RootCount() const = 0;
  /// g_i(t, y, y'), i < RootCount(). A root is where g_i crosses zero (in its direction); one
  /// that is exactly zero at a restart is watched from where it has moved away.
  virtual void Roots(double t, const double* y, const double* yp, double* g) = 0;
  /// Direction filter per root: +1 only increasing, -1 only decreasing, 0 both.
  virtual void RootDirections(int* directions) const = 0;
  /// Optional: sets frozen[i] (size() entries, all false on entry) for the components that stay
  /// frozen until the next restart: y_i constant, y'_i = 0, residual row i is y'_i, and no other
  /// row depends on y_i or y'_i (e.g. the block of a stowed or released parachute). The
  /// integrator then leaves them out of IDA, which integrates the others only (see
  /// IdaIntegrator). Read at every Restart; the default freezes nothing.
  virtual void FrozenComponents(bool* frozen) const { (void)frozen; }
  /// Optional: sets excluded[i] (size() entries, all false on entry) for the components left out
  /// of IDA's local error test until the next restart: quasi-static ones, such as the position of
  /// a massless joint that its elements' stiff springs hold in force balance. Their error shows
  /// in the loads on the bodies they join, whose states are tested; testing them as well would
  /// make IDA resolve a fast relaxation that carries no information. They stay in the Newton
  /// iteration (solved to its tolerance at every step). Read at every Restart; default none.
  virtual void ExcludedFromErrorTest(bool* excluded) const { (void)excluded; }

  /// Optional, for the iteration matrix's difference quotients: the residual at a point that
  /// differs from (t, y, y') of the last BeginColumns in component j alone (y_j and y'_j), which
  /// a system may evaluate from what BeginColumns kept, for the parts that do not depend on
  /// component j. It must give the bits of Residual at the same point. The integrator then
  /// forms the matrix itself, with IDA's own increments and quotients (same bits as IDA's).
  virtual bool HasColumnResiduals() const { return false; }
  virtual void BeginColumns(double t, const double* y, const double* yp) {
    (void)t, (void)y, (void)yp;
  }
  virtual int ColumnResidual(double t, const double* y, const double* yp, int j, double* r) {
    (void)j;
    return Residual(t, y, yp, r);
  }
};

/// The linear solver of IDA's Newton iteration (both dense, with partial pivoting).
enum class DenseLinearSolver {
  kSundials,     ///< SUNLinSol_Dense
  kGaussJordan,  ///< inverse by Gauss-Jordan at set-up (gauss_jordan_dense_linear_solver.h):
                 ///< faster, rounding differs
};

struct IdaSettings {
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-7;
  double max_step_s = 0;  ///< 0: no limit
  /// The first step after each Restart (IDASetInitStep), taken at order 1; 0: IDA's own
  /// estimate, h with ||h y'|| = 0.5 in the error weights' norm, which after an event is far
  /// below the step the error test would accept (the components with small values and large
  /// rates set it): the ARD run's restarts began at 4e-8 to 6e-7 s and took 12-20 steps of
  /// doubling to reach the 1e-3 to 4e-2 s they settled at. The error test still holds every
  /// step; a first step it rejects is cut and retried.
  double restart_step_s = 0;
  long max_num_steps = 200000;  ///< per Advance call; more: RESOURCE_EXHAUSTED (steps collapsed)
  DenseLinearSolver linear_solver = DenseLinearSolver::kSundials;
};

struct IdaStats {
  long steps = 0;
  long residual_evals = 0;  ///< including those for finite-difference Jacobians
  long jacobian_evals = 0;
  long jacobian_residual_evals = 0;  ///< the part of residual_evals that formed Jacobians
  /// Newton iterations of the steps (each one residual evaluation and one linear solve with the
  /// dense solvers); the consistent initial conditions' iterations are not counted.
  long nonlinear_iterations = 0;
  long linear_setups = 0;  ///< factorisations (inversions) of the iteration matrix
  long restarts = 0;
  long root_evals = 0;
  long error_test_failures = 0;
  long nonlinear_failures = 0;  ///< Newton convergence failures
  double last_step_s = 0;       ///< size of the last internal step
  int last_order = 0;           ///< BDF order of the last step
};

/// What IDA's last internal step was, for diagnostics (IdaIntegrator::LastStep): the step
/// history, and which components set its size. Per component of the whole y; frozen ones have
/// weight and error 0 and are not tested.
struct StepDiagnostics {
  double t_s = 0;  ///< where the step ended (IDA's tn)
  double h_s = 0;  ///< its size
  int order = 0;   ///< its BDF order
  /// IDA's error weights, 1 / (rtol |y_i| + atol) (scaled as IdaIntegrator's comment says), and
  /// its estimate of the step's local error (the corrector's total correction times the order's
  /// error constant): IDA's error test bounds the weighted RMS norm of their products.
  std::vector<double> error_weights;
  std::vector<double> local_errors;
  std::vector<bool> tested;  ///< in the local error test (not frozen, not excluded)
};

struct AdvanceResult {
  enum class Outcome { kReachedTarget, kReachedStop, kRoot };
  Outcome outcome = Outcome::kReachedTarget;
  double t = 0;
  std::vector<int> roots_found;  ///< per root function: 0, +1 (increasing) or -1 (decreasing)
};

/// Frozen components (DaeSystem::FrozenComponents) are not part of IDA's system: IDA is sized to
/// the live components (rebuilt when the frozen set changes at a Restart), the residual and root
/// callbacks see the whole y with the frozen values held and y' = 0 there, and y()/yp() are
/// always the whole vectors. The error control is kept that of the whole system, in which the
/// frozen components have no error: the weighted RMS norms divide by the number of all
/// components, so the tolerances given to IDA are scaled by sqrt(size / live). With nothing
/// frozen, IDA integrates y itself, as without the hook.
/// Components excluded from the error test (DaeSystem::ExcludedFromErrorTest) are marked
/// algebraic (id = 0) for IDA's suppressed error test (IDASetSuppressAlg) after the consistent
/// initial conditions are computed, for which every component stays differential.
class IdaIntegrator {
 public:
  IdaIntegrator(DaeSystem* system, int size, const IdaSettings& settings);
  ~IdaIntegrator();
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  /// (Re)starts at t0 from y0 after a discontinuity: re-reads the root functions and computes
  /// y' consistent with y0 (IDACalcIC; yp_guess seeds it). `t_hint` is a time ahead of t0 in the
  /// direction of integration, for the initial step estimate.
  Status Restart(double t0, const double* y0, const double* yp_guess, double t_hint);

  /// Integrates to t_target (returning y there by interpolation), or stops earlier at the stop
  /// time or at a root. The solution is then in y()/yp() at time t(). IDA's internal steps run
  /// ahead of t(); targets inside the last step cost one interpolation (of y; y' is interpolated
  /// when yp() asks for it). After a root, Advance continues from it (or Restart starts afresh).
  /// After a failure y() is still the solution at t(), and yp() is that too or NaN.
  StatusOr<AdvanceResult> Advance(double t_target);
  /// IDA will not step past t_stop (> t()): Advance returns there with kReachedStop. If its
  /// steps already have, IDA restarts from the solution at t() first.
  Status SetStopTime(double t_stop);
  void ClearStopTime();
  bool has_stop_time() const { return has_stop_time_; }
  double stop_time() const { return stop_time_; }

  /// Optional, for diagnostics: called after every internal step IDA takes (inside Advance),
  /// when LastStep describes it; y() and yp() are still the solution delivered last. Empty by
  /// default; it costs one test per step.
  void SetStepObserver(std::function<void(const IdaIntegrator&)> observer);
  /// IDA's last internal step (see StepDiagnostics).
  void LastStep(StepDiagnostics* out) const;

  double t() const { return t_; }
  const double* y() const;
  const double* yp() const;
  int size() const { return size_; }
  IdaStats stats() const;

  struct Impl;  ///< SUNDIALS' objects (ida_integrator.cc); public for the C callbacks there

 private:
  // IDA restarted at t() from the delivered solution (steps taken beyond t() are dropped).
  Status Rewind();

  std::unique_ptr<Impl> impl_;
  DaeSystem* system_;
  int size_;
  double t_ = 0;
  long restarts_ = 0;
  bool has_stop_time_ = false;
  double stop_time_ = 0;
};

}  // namespace parasim::solver
