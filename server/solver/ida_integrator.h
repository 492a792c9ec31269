// An adapter around SUNDIALS IDA (variable-order, variable-step BDF for F(t, y, y') = 0) with a
// dense direct linear solver, root finding for events and stop times for known discontinuities.
// It holds no physics: the system supplies the residual and the root functions.
// Setup follows the SUNDIALS examples' order (context, vectors, IDACreate/IDAInit, tolerances,
// matrix and linear solver, roots), teardown the reverse; every return code is checked by one
// helper that names the failing call.
#pragma once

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
  /// g_i(t, y, y'), i < RootCount().
  virtual void Roots(double t, const double* y, const double* yp, double* g) = 0;
  /// Direction filter per root: +1 only increasing, -1 only decreasing, 0 both.
  virtual void RootDirections(int* directions) const = 0;
};

struct IdaSettings {
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-7;
  double max_step_s = 0;        ///< 0: no limit
  long max_num_steps = 200000;  ///< per Advance call
};

struct IdaStats {
  long steps = 0;
  long residual_evals = 0;  ///< including those for finite-difference Jacobians
  long jacobian_evals = 0;
  long restarts = 0;
  long root_evals = 0;
  long error_test_failures = 0;
  long nonlinear_failures = 0;  ///< Newton convergence failures
  double last_step_s = 0;       ///< size of the last internal step
  int last_order = 0;           ///< BDF order of the last step
};

struct AdvanceResult {
  enum class Outcome { kReachedTarget, kReachedStop, kRoot };
  Outcome outcome = Outcome::kReachedTarget;
  double t = 0;
  std::vector<int> roots_found;  ///< per root function: 0, +1 (increasing) or -1 (decreasing)
};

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
  /// time or at a root. The solution is then in y()/yp() at time t().
  StatusOr<AdvanceResult> Advance(double t_target);
  void SetStopTime(double t_stop);
  void ClearStopTime();

  double t() const { return t_; }
  const double* y() const;
  const double* yp() const;
  int size() const { return size_; }
  IdaStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DaeSystem* system_;
  int size_;
  double t_ = 0;
  long restarts_ = 0;
  bool has_stop_time_ = false;
  double stop_time_ = 0;
};

}  // namespace parasim::solver
