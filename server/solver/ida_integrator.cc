#include "solver/ida_integrator.h"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "solver/gauss_jordan_dense_linear_solver.h"
#include "solver/serial_vector_ops.h"

namespace parasim::solver {

namespace {
/// A time or step size for messages: 6 significant digits, any magnitude.
std::string FormatSeconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", s);
  return text;
}
}  // namespace

struct IdaIntegrator::Impl {
  DaeSystem* system = nullptr;
  IdaSettings settings;
  int size = 0;  // of the whole system
  SUNContext context = nullptr;
  N_Vector y = nullptr;  // the delivered solution at IdaIntegrator::t_ (live components)
  N_Vector yp = nullptr;
  N_Vector id = nullptr;
  // IDA's own output of each IDASolve call (the solution at the step's end or at the stop time),
  // kept apart from the delivered solution: a stop time inside the last step waits there until
  // the targets before it have been interpolated.
  N_Vector y_step = nullptr;
  N_Vector yp_step = nullptr;
  // The solution at a root found in the last step and not yet delivered, and at a trial time of
  // the root search (both interpolated on the last step).
  N_Vector y_root = nullptr, yp_root = nullptr;
  N_Vector y_trial = nullptr, yp_trial = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* ida = nullptr;
  std::string last_error;
  IdaStats finished;  // counters of the runs before the last restart (IDAReInit zeroes them)
  // Residual evaluations of the iteration matrices formed here (ColumnJacobian), since the last
  // restart: IDA counts its own difference quotients' (IDAGetNumLinResEvals), not these.
  long column_residual_evals = 0;
  N_Vector error_weights = nullptr;                         // IDA's, copied for ColumnJacobian
  std::function<void(const IdaIntegrator&)> step_observer;  // SetStepObserver

  // Where IDA's internal steps have reached (tn): the solution is known by interpolation on the
  // last step, up to t_step. A root, and the stop time, found inside that step and not yet
  // delivered because an earlier target came first: their times and the root's flags (y_root,
  // yp_root and y_step, yp_step hold the solution there). A root comes before the stop time.
  double t_step = 0;
  bool root_pending = false;
  double root_t = 0;
  std::vector<int> root_flags;
  bool stop_pending = false;
  double stop_t = 0;
  bool pending() const { return root_pending || stop_pending; }
  double pending_t() const { return root_pending ? root_t : stop_t; }

  // The root search (Advance's comment). g_lo: the root functions at t_lo, up to where they have
  // been searched; g_step: at t_step. watched: the function has been seen away from zero since
  // the last restart (one that starts at exactly zero is not watched until it has moved).
  // probe: some function was zero at the restart and is looked at again inside the first step.
  int root_count = 0;
  std::vector<int> directions;
  std::vector<char> watched;
  std::vector<double> g_lo, g_step, g_a, g_b, g_trial;
  double t_lo = 0;
  bool probe = false;
  long root_evals = 0;  // since construction (IDA counts none: it has no root functions)

  // g(t) for live y, y' (the whole vectors to the system; full_y, full_yp serve as scratch, as in
  // the residual's adapter, and Advance restores them).
  void EvaluateRoots(double t, N_Vector y_live, N_Vector yp_live, double* g) {
    ++root_evals;
    if (!packed) {
      system->Roots(t, N_VGetArrayPointer(y_live), N_VGetArrayPointer(yp_live), g);
      return;
    }
    Scatter(y_live, yp_live);
    system->Roots(t, full_y.data(), full_yp.data(), g);
  }
  // g at a time inside the last step, on IDA's interpolant.
  void EvaluateRootsAt(double t, double* g) {
    IDAGetDky(ida, t, 0, y_trial);
    IDAGetDky(ida, t, 1, yp_trial);
    EvaluateRoots(t, y_trial, yp_trial, g);
  }
  // +1 / -1 if root function i, watched, crosses zero from a to b (reaches it, or changes sign)
  // increasing / decreasing, in a direction it asks for; else 0.
  int Crossing(size_t i, double a, double b) const {
    if (!watched[i]) return 0;
    if (!((a < 0 && b >= 0) || (a > 0 && b <= 0))) return 0;
    const int direction = b > a ? 1 : -1;
    return directions[i] == 0 || directions[i] == direction ? direction : 0;
  }
  // (Re)starts the search at t with the solution there.
  void StartRootSearch(double t, N_Vector y_live, N_Vector yp_live);
  // Searches (t_lo, t_step]; on a crossing, the first root is pending.
  void SearchRoots();

  void AddCounters(const IdaStats& s) {
    finished.steps += s.steps;
    finished.residual_evals += s.residual_evals;
    finished.jacobian_evals += s.jacobian_evals;
    finished.jacobian_residual_evals += s.jacobian_residual_evals;
    finished.nonlinear_iterations += s.nonlinear_iterations;
    finished.linear_setups += s.linear_setups;
    finished.error_test_failures += s.error_test_failures;
    finished.nonlinear_failures += s.nonlinear_failures;
  }

  // Components excluded from the error test (DaeSystem::ExcludedFromErrorTest), as IDA's id
  // vector over the live ones: 0 excluded, 1 tested. suppressing: IDA has that id and
  // IDASetSuppressAlg on; otherwise id is all ones (every component differential), as IDACalcIC
  // needs it.
  bool suppressing = false;
  Status SetErrorTestExclusions(const bool* excluded_whole) {
    double* ids = N_VGetArrayPointer(id);
    bool any = false;
    for (size_t k = 0; k < live.size(); ++k) {
      const bool excluded = excluded_whole != nullptr && excluded_whole[live[k]];
      ids[k] = excluded ? 0.0 : 1.0;
      any = any || excluded;
    }
    if (!any && !suppressing) return OkStatus();
    if (IDASetId(ida, id) < 0 || IDASetSuppressAlg(ida, any ? SUNTRUE : SUNFALSE) < 0) {
      return InternalError("could not set the components of the error test: " + last_error);
    }
    suppressing = any;
    return OkStatus();
  }

  // Frozen components. live: the indices IDA integrates (all of them when nothing is frozen, and
  // then the vectors below are unused). full_y / full_yp: the whole y, y' the callbacks see and
  // y()/yp() return, frozen values held, y' = 0 there; full_r: the whole residual.
  std::vector<int> live;
  bool packed = false;
  std::vector<double> full_y, full_yp, full_r;

  void Scatter(N_Vector y_live, N_Vector yp_live) {
    ScatterOne(y_live, &full_y);
    ScatterOne(yp_live, &full_yp);
  }
  // The live components as runs of consecutive indices (a parachute's block is frozen or
  // live as a whole): (first index in the whole vector, length), in order.
  std::vector<std::pair<int, int>> live_runs;
  void SetLive(std::vector<int> indices) {
    live = std::move(indices);
    live_runs.clear();
    for (size_t k = 0; k < live.size(); ++k) {
      if (k > 0 && live[k] == live[k - 1] + 1) {
        ++live_runs.back().second;
      } else {
        live_runs.emplace_back(live[k], 1);
      }
    }
  }
  void ScatterOne(N_Vector live_values, std::vector<double>* full) {
    const double* a = N_VGetArrayPointer(live_values);
    for (const auto& [first, length] : live_runs) {
      std::copy(a, a + length, full->data() + first);
      a += length;
    }
  }
  void Gather(const std::vector<double>& full, N_Vector live_values) {
    double* a = N_VGetArrayPointer(live_values);
    for (const auto& [first, length] : live_runs) {
      std::copy(full.data() + first, full.data() + first + length, a);
      a += length;
    }
  }

  // The delivered y' is interpolated only when asked for (yp()): the samples need y alone.
  // True while yp does not yet hold y' at the delivered time t.
  bool yp_stale = false;
  double t_delivered = 0;
  void RefreshYp() {
    if (!yp_stale) return;
    IDAGetDky(ida, t_delivered, 1, yp);  // t_delivered is inside the last step: cannot fail
    if (packed) ScatterOne(yp, &full_yp);
    yp_stale = false;
  }

  IdaStats Current() const {
    IdaStats s;
    long lin_res = 0;
    IDAGetNumSteps(ida, &s.steps);
    IDAGetNumResEvals(ida, &s.residual_evals);
    IDAGetNumJacEvals(ida, &s.jacobian_evals);
    IDAGetNumLinResEvals(ida, &lin_res);
    IDAGetNumNonlinSolvIters(ida, &s.nonlinear_iterations);
    IDAGetNumLinSolvSetups(ida, &s.linear_setups);
    IDAGetNumErrTestFails(ida, &s.error_test_failures);
    IDAGetNumNonlinSolvConvFails(ida, &s.nonlinear_failures);
    IDAGetLastStep(ida, &s.last_step_s);
    IDAGetLastOrder(ida, &s.last_order);
    s.jacobian_residual_evals = lin_res + column_residual_evals;
    s.residual_evals += s.jacobian_residual_evals;
    return s;
  }

  // IDA's memory, vectors, matrix and linear solver for n components (after Free).
  void Build(int n);
  // Frees what Build made, in reverse order.
  void Free() {
    if (ida) IDAFree(&ida);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    for (N_Vector v : {y_root, yp_root, y_trial, yp_trial, yp_step, y_step}) {
      if (v) N_VDestroy(v);
    }
    if (id) N_VDestroy(id);
    if (yp) N_VDestroy(yp);
    if (y) N_VDestroy(y);
    if (error_weights) N_VDestroy(error_weights);
    error_weights = nullptr;
    ida = nullptr;
    suppressing = false;
    linear_solver = nullptr;
    matrix = nullptr;
    id = yp = y = y_step = yp_step = nullptr;
    y_root = yp_root = y_trial = yp_trial = nullptr;
  }

  ~Impl() {
    Free();
    if (context) SUNContext_Free(&context);
  }
};

namespace {

using Impl = IdaIntegrator::Impl;

int ResidualAdapter(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* user_data) {
  auto* m = static_cast<Impl*>(user_data);
  if (!m->packed) {
    return m->system->Residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                               N_VGetArrayPointer(r));
  }
  m->Scatter(y, yp);
  const int flag = m->system->Residual(t, m->full_y.data(), m->full_yp.data(), m->full_r.data());
  m->Gather(m->full_r, r);
  return flag;
}

// The iteration matrix dF/dy + c_j dF/dy' by difference quotients, column by column, as IDA's
// own idaLsDenseDQJac (SUNDIALS 6.4, ida_ls.c) forms it: the same increment for each component
// (from sqrt(unit roundoff) |y_j|, |h y'_j| and 1 / ewt_j, signed as h y'_j, rounded through
// y_j + inc), y'_j moved by c_j inc, and the quotient (F(y + inc e_j) - F(y)) / inc as IDA's
// N_VLinearSum(1/inc, F+, -1/inc, F) computes it, 1/inc (F+ - F). The residual of each column
// comes from the system's ColumnResidual, which may reuse what does not depend on y_j; the
// matrix is then that of IDA to the last bit. No constraints are set on IDA (IDASetConstraints),
// so none adjust the increments.
int ColumnJacobian(realtype t, realtype c_j, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J,
                   void* user_data, N_Vector, N_Vector, N_Vector) {
  auto* m = static_cast<Impl*>(user_data);
  double h = 0;
  if (IDAGetCurrentStep(m->ida, &h) != IDA_SUCCESS) return -1;
  if (IDAGetErrWeights(m->ida, m->error_weights) != IDA_SUCCESS) return -1;
  const double srur = std::sqrt(DBL_EPSILON);  // SUNRsqrt(uround), uround = DBL_EPSILON
  const double* ewt = N_VGetArrayPointer(m->error_weights);
  const double* y_live = N_VGetArrayPointer(y);
  const double* yp_live = N_VGetArrayPointer(yp);
  const double* r_live = N_VGetArrayPointer(r);
  const int n = static_cast<int>(N_VGetLength(y));
  if (m->packed) {
    m->Scatter(y, yp);
  } else {
    std::copy(y_live, y_live + n, m->full_y.begin());
    std::copy(yp_live, yp_live + n, m->full_yp.begin());
  }
  double* full_y = m->full_y.data();
  double* full_yp = m->full_yp.data();
  const double* full_r = m->full_r.data();
  m->system->BeginColumns(t, full_y, full_yp);
  for (int k = 0; k < n; ++k) {
    const int j = m->packed ? m->live[static_cast<size_t>(k)] : k;
    const double yj = y_live[k], ypj = yp_live[k];
    const double scaled = std::abs(yj) > std::abs(h * ypj) ? std::abs(yj) : std::abs(h * ypj);
    double inc = srur * scaled > 1.0 / ewt[k] ? srur * scaled : 1.0 / ewt[k];
    if (h * ypj < 0) inc = -inc;
    inc = (yj + inc) - yj;
    full_y[j] = yj + inc;
    full_yp[j] = ypj + c_j * inc;
    const int flag = m->system->ColumnResidual(t, full_y, full_yp, j, m->full_r.data());
    ++m->column_residual_evals;
    full_y[j] = yj;
    full_yp[j] = ypj;
    if (flag != 0) return flag;
    const double inc_inv = 1.0 / inc;
    double* column = SUNDenseMatrix_Column(J, k);
    if (m->packed) {
      for (int i = 0; i < n; ++i) {
        column[i] = inc_inv * (full_r[m->live[static_cast<size_t>(i)]] - r_live[i]);
      }
    } else {
      for (int i = 0; i < n; ++i) column[i] = inc_inv * (full_r[i] - r_live[i]);
    }
  }
  return 0;
}

void ErrorHandler(int error_code, const char* module, const char* function, char* msg,
                  void* user_data) {
  auto* last = static_cast<std::string*>(user_data);
  *last = std::string(module) + "::" + function + " (" + std::to_string(error_code) + "): " + msg;
}

// Checks a SUNDIALS return code at set-up, where a failure is a broken invariant.
void Check(int flag, const char* call) {
  if (flag < 0)
    throw std::logic_error(std::string(call) + " failed with code " + std::to_string(flag));
}

}  // namespace

void IdaIntegrator::Impl::Build(int n) {
  y = N_VNew_Serial(n, context);
  yp = N_VNew_Serial(n, context);
  id = N_VNew_Serial(n, context);
  if (!y || !yp || !id) throw std::bad_alloc();
  // IDA clones its work vectors from y, with its operation table: the compiled operations
  // (serial_vector_ops.h), fused ones included, so that its linear combinations (prediction,
  // interpolation, error test) are one loop each instead of a chain of N_VLinearSum calls.
  for (N_Vector v : {y, yp, id}) InstallCompiledSerialOps(v);
  N_VConst(0.0, y);
  N_VConst(0.0, yp);
  N_VConst(1.0, id);  // every component differential
  y_step = N_VClone(y);
  yp_step = N_VClone(y);
  y_root = N_VClone(y);
  yp_root = N_VClone(y);
  y_trial = N_VClone(y);
  yp_trial = N_VClone(y);
  if (!y_step || !yp_step || !y_root || !yp_root || !y_trial || !yp_trial) {
    throw std::bad_alloc();
  }
  ida = IDACreate(context);
  if (!ida) throw std::bad_alloc();
  Check(IDASetErrHandlerFn(ida, ErrorHandler, &last_error), "IDASetErrHandlerFn");
  Check(IDAInit(ida, ResidualAdapter, 0.0, y, yp), "IDAInit");
  Check(IDASetUserData(ida, this), "IDASetUserData");
  // The whole system's error norms (see the header): frozen components have no error.
  const double scale = std::sqrt(static_cast<double>(size) / static_cast<double>(n));
  const double rtol = n == size ? settings.relative_tolerance : settings.relative_tolerance * scale;
  const double atol = n == size ? settings.absolute_tolerance : settings.absolute_tolerance * scale;
  Check(IDASStolerances(ida, rtol, atol), "IDASStolerances");
  Check(IDASetId(ida, id), "IDASetId");
  // Step-size adaptivity. By default IDA keeps its step unless it could double it (fixed-step
  // bounds [1, 2]): on the long smooth oscillations of a descent (the capsule's pitch cycle, the
  // spin under the mains) the step then lags well behind what the error test allows. Growing it
  // by 20 % and more cuts the ARD steps by a third (SM1 119k -> 82k, SM2 36k -> 27k). Keeping it
  // while the estimate asks for at most 5 % less (by default any less cuts it, and by 10 % at
  // least: ida.c's eta_low) spares cuts that the next steps undo: SM1 29.0k -> 28.0k steps,
  // instructions per ARD run SM1 -1.5 %, SM2 -3.3 % (callgrind), interleaved wall time +3 % both. A
  // step changed more often moves the Newton matrix's cj more often: the matrix is refreshed
  // only when cj has left [1/3, 3] times the matrix's own (IDASetDeltaCjLSetup 0.5; IDA's default
  // 0.25 is [0.6, 1.67]), which keeps the factorisations to the previous count. Refreshing it
  // sooner (0.2, [0.67, 1.5]: SM1's Newton iterations 1.81 -> 1.22 a step), or growth held to
  // 1.3x a step, ran SM1 faster (up to 9 %) but moved the closed-form checks of tests/solver past
  // their bounds (global errors a few per cent larger), so neither is kept. The event table and
  // peaks of the ARD run are unchanged at their printed precision.
  Check(IDASetEtaFixedStepBounds(ida, 0.95, 1.2), "IDASetEtaFixedStepBounds");
  Check(IDASetDeltaCjLSetup(ida, 0.5), "IDASetDeltaCjLSetup");
  Check(IDASetMaxNumSteps(ida, settings.max_num_steps), "IDASetMaxNumSteps");
  if (settings.max_step_s > 0) Check(IDASetMaxStep(ida, settings.max_step_s), "IDASetMaxStep");
  matrix = SUNDenseMatrix(n, n, context);
  linear_solver = settings.linear_solver == DenseLinearSolver::kGaussJordan
                      ? NewGaussJordanDenseLinearSolver(context)
                      : SUNLinSol_Dense(y, matrix, context);
  if (!matrix || !linear_solver) throw std::bad_alloc();
  Check(IDASetLinearSolver(ida, linear_solver, matrix), "IDASetLinearSolver");
  if (system->HasColumnResiduals()) {
    error_weights = N_VClone(y);
    if (!error_weights) throw std::bad_alloc();
    Check(IDASetJacFn(ida, ColumnJacobian), "IDASetJacFn");
  }
}

IdaIntegrator::IdaIntegrator(DaeSystem* system, int size, const IdaSettings& settings)
    : impl_(std::make_unique<Impl>()), system_(system), size_(size) {
  Impl& m = *impl_;
  m.system = system;
  m.settings = settings;
  m.size = size;
  std::vector<int> all(static_cast<size_t>(size));
  for (int i = 0; i < size; ++i) all[static_cast<size_t>(i)] = i;
  m.SetLive(std::move(all));
  m.full_y.assign(static_cast<size_t>(size), 0.0);
  m.full_yp.assign(static_cast<size_t>(size), 0.0);
  m.full_r.assign(static_cast<size_t>(size), 0.0);
  Check(SUNContext_Create(nullptr, &m.context), "SUNContext_Create");
  m.Build(size);
}

IdaIntegrator::~IdaIntegrator() = default;

const double* IdaIntegrator::y() const {
  return impl_->packed ? impl_->full_y.data() : N_VGetArrayPointer(impl_->y);
}
const double* IdaIntegrator::yp() const {
  impl_->RefreshYp();
  return impl_->packed ? impl_->full_yp.data() : N_VGetArrayPointer(impl_->yp);
}

Status IdaIntegrator::Restart(double t0, const double* y0, const double* yp_guess, double t_hint) {
  Impl& m = *impl_;
  m.AddCounters(m.Current());
  m.column_residual_evals = 0;  // IDA's counters restart with IDAReInit below

  // The live components; IDA is rebuilt for them when they change (its counters restart at
  // zero, as after IDAReInit).
  std::unique_ptr<bool[]> frozen(new bool[static_cast<size_t>(size_)]());
  system_->FrozenComponents(frozen.get());
  std::unique_ptr<bool[]> excluded(new bool[static_cast<size_t>(size_)]());
  system_->ExcludedFromErrorTest(excluded.get());
  std::vector<int> live;
  live.reserve(static_cast<size_t>(size_));
  for (int i = 0; i < size_; ++i) {
    if (!frozen[static_cast<size_t>(i)]) live.push_back(i);
  }
  if (live.empty()) return InternalError("every component is frozen: nothing to integrate");
  if (live != m.live) {
    m.Free();
    m.SetLive(std::move(live));
    m.packed = static_cast<int>(m.live.size()) != size_;
    m.Build(static_cast<int>(m.live.size()));
  }
  for (int i = 0; i < size_; ++i) {
    m.full_y[static_cast<size_t>(i)] = y0[i];
    m.full_yp[static_cast<size_t>(i)] = yp_guess ? yp_guess[i] : 0.0;
  }
  double* y = N_VGetArrayPointer(m.y);
  double* yp = N_VGetArrayPointer(m.yp);
  for (size_t k = 0; k < m.live.size(); ++k) {
    y[k] = y0[m.live[k]];
    yp[k] = yp_guess ? yp_guess[m.live[k]] : 0.0;
  }
  // Frozen: y' = 0 (their residual rows are y').
  if (m.packed) {
    for (int i = 0; i < size_; ++i) {
      if (frozen[static_cast<size_t>(i)]) m.full_yp[static_cast<size_t>(i)] = 0.0;
    }
  }
  int flag = IDAReInit(m.ida, t0, m.y, m.yp);
  if (flag < 0) return InternalError("IDAReInit failed: " + m.last_error);
  // The root functions, searched by the integrator itself (Advance).
  m.root_count = system_->RootCount();
  const size_t roots = static_cast<size_t>(m.root_count);
  m.directions.assign(roots, 0);
  if (roots > 0) system_->RootDirections(m.directions.data());
  for (std::vector<double>* g : {&m.g_lo, &m.g_step, &m.g_a, &m.g_b, &m.g_trial}) {
    g->assign(roots, 0.0);
  }
  if (has_stop_time_) IDASetStopTime(m.ida, stop_time_);
  if (IDASetInitStep(m.ida, m.settings.restart_step_s) < 0) {
    return InternalError("IDASetInitStep failed: " + m.last_error);
  }
  // All components are differential: IDA_YA_YDP_INIT then computes y' for the given y. The
  // error test's exclusions are set after it (they would make it solve for those y instead).
  if (Status s = m.SetErrorTestExclusions(nullptr); !s.ok()) return s;
  flag = IDACalcIC(m.ida, IDA_YA_YDP_INIT, t_hint);
  if (flag < 0) {
    return InternalError("could not make initial derivatives consistent at t = " +
                         std::to_string(t0) + " s (IDACalcIC: " + m.last_error + ")");
  }
  flag = IDAGetConsistentIC(m.ida, m.y, m.yp);
  if (flag < 0) return InternalError("IDAGetConsistentIC failed: " + m.last_error);
  if (Status s = m.SetErrorTestExclusions(excluded.get()); !s.ok()) return s;
  t_ = t0;
  m.t_step = t0;
  m.yp_stale = false;
  m.root_pending = m.stop_pending = false;
  m.watched.assign(roots, 0);
  m.StartRootSearch(t0, m.y, m.yp);
  if (m.packed) m.Scatter(m.y, m.yp);
  ++restarts_;
  return OkStatus();
}

Status IdaIntegrator::SetStopTime(double t_stop) {
  Impl& m = *impl_;
  if (!(t_stop > t_)) {
    return InvalidArgumentError("stop time " + std::to_string(t_stop) +
                                " s is not after the current time " + std::to_string(t_) + " s");
  }
  // IDA's steps may already have passed t_stop (they run ahead of the delivered time t_): then
  // IDA restarts from the delivered solution, so that it cannot integrate across the
  // discontinuity at t_stop.
  if (t_stop < m.t_step || (m.pending() && t_stop < m.pending_t())) {
    if (Status s = Rewind(); !s.ok()) return s;
  }
  has_stop_time_ = true;
  stop_time_ = t_stop;
  if (IDASetStopTime(m.ida, t_stop) < 0) {
    return InternalError("IDASetStopTime failed: " + m.last_error);
  }
  return OkStatus();
}

void IdaIntegrator::ClearStopTime() {
  has_stop_time_ = false;
  // SUNDIALS 6.4 has no IDAClearStopTime: a stop time beyond any run has the same effect.
  IDASetStopTime(impl_->ida, 1e300);
}

Status IdaIntegrator::Rewind() {
  Impl& m = *impl_;
  m.AddCounters(m.Current());
  m.column_residual_evals = 0;  // IDA's counters restart with IDAReInit below
  // The delivered y, y' are IDA's interpolant at t_: consistent to the integration's accuracy,
  // so no IDACalcIC is needed.
  m.RefreshYp();
  if (IDAReInit(m.ida, t_, m.y, m.yp) < 0)
    return InternalError("IDAReInit failed: " + m.last_error);
  m.t_step = t_;
  m.root_pending = m.stop_pending = false;
  m.StartRootSearch(t_, m.y, m.yp);  // the functions watched stay watched
  if (m.packed) m.Scatter(m.y, m.yp);
  return OkStatus();
}

void IdaIntegrator::Impl::StartRootSearch(double t, N_Vector y_live, N_Vector yp_live) {
  t_lo = t;
  probe = false;
  if (root_count == 0) return;
  EvaluateRoots(t, y_live, yp_live, g_lo.data());
  for (size_t i = 0; i < g_lo.size(); ++i) {
    if (g_lo[i] != 0) watched[i] = 1;
    if (!watched[i]) probe = true;
  }
}

void IdaIntegrator::Impl::SearchRoots() {
  const size_t n = g_lo.size();
  // A function that was zero at the restart is looked at a tenth into the first step (as IDA
  // does), then at each step's end, and watched from its first value away from zero on.
  if (probe) {
    probe = false;
    EvaluateRootsAt(t_lo + 0.1 * (t_step - t_lo), g_trial.data());
    for (size_t i = 0; i < n; ++i) {
      if (!watched[i] && g_trial[i] != 0) {
        watched[i] = 1;
        g_lo[i] = g_trial[i];
      }
    }
  }
  bool crossing = false;
  for (size_t i = 0; i < n; ++i) {
    if (!watched[i] && g_step[i] != 0) {
      watched[i] = 1;
      g_lo[i] = g_step[i];
    }
    if (Crossing(i, g_lo[i], g_step[i]) != 0) crossing = true;
  }
  if (!crossing) {
    t_lo = t_step;
    g_lo = g_step;
    return;
  }
  // The first crossing in (a, b]: secant steps on the function that seems to cross first, kept
  // a tenth of the bracket away from its ends, and a bisection whenever the same end has been
  // kept twice; to IDA's own tolerance, 100 ulp of t plus h. The root is reported at the bracket's
  // right end, where the function has crossed (the restart there sees its new sign).
  double h = 0;
  IDAGetLastStep(ida, &h);
  const double tolerance = 100 * DBL_EPSILON * (std::abs(t_step) + std::abs(h));
  double a = t_lo, b = t_step;
  g_a = g_lo;
  g_b = g_step;
  int kept = 0;  // > 0: b kept that many times in a row, < 0: a
  for (int iteration = 0; iteration < 200 && b - a > tolerance; ++iteration) {
    double t = 0.5 * (a + b);
    if (kept > -2 && kept < 2) {
      double first = b;
      for (size_t i = 0; i < n; ++i) {
        if (Crossing(i, g_a[i], g_b[i]) == 0) continue;
        first = std::min(first, a + (b - a) * (g_a[i] / (g_a[i] - g_b[i])));
      }
      const double margin = std::max(0.1 * (b - a), 0.5 * tolerance);
      t = std::clamp(first, a + margin, b - margin);
    }
    EvaluateRootsAt(t, g_trial.data());
    bool before = false;
    for (size_t i = 0; i < n && !before; ++i) before = Crossing(i, g_a[i], g_trial[i]) != 0;
    if (before) {
      b = t;
      g_b.swap(g_trial);
      kept = kept < 0 ? kept - 1 : -1;
    } else {
      a = t;
      g_a.swap(g_trial);
      kept = kept > 0 ? kept + 1 : 1;
    }
  }
  root_flags.assign(n, 0);
  for (size_t i = 0; i < n; ++i) root_flags[i] = Crossing(i, g_a[i], g_b[i]);
  if (b == t_step) {
    N_VScale(1.0, y_step, y_root);
    N_VScale(1.0, yp_step, yp_root);
  } else {
    IDAGetDky(ida, b, 0, y_root);
    IDAGetDky(ida, b, 1, yp_root);
  }
  root_pending = true;
  root_t = b;
  t_lo = b;
  g_lo = g_b;
}

// IDA runs in its one-step mode: each IDASolve call takes one internal step, and the targets
// inside that step are interpolated on it (IDAGetDky) without further steps. In IDA's normal mode
// every target would also cut the root search's interval there, one more evaluation of every root
// function per target; at 100 Hz samples, several per step, that was a tenth of an ARD run.
//
// The root functions are searched here, not by IDA: after each step they are evaluated once on
// the solution the step has just computed (IDA's output of the step), and only where one has
// crossed zero on the step's interpolant. IDA's own search interpolated y and y' at every step's
// end again first, 5 % of an SM1 run (bench/README.md). A root found inside the last step is
// delivered first; the rest of that step is searched before the next step (or the stop time).
StatusOr<AdvanceResult> IdaIntegrator::Advance(double t_target) {
  Impl& m = *impl_;
  // Times within this distance are the same instant (IDA's own fuzz for t is 100 ulp).
  const double fuzz = 100 * DBL_EPSILON * (std::abs(t_target) + std::abs(m.t_step - t_) + 1.0);
  if (t_target < t_ - fuzz) {
    return InvalidArgumentError("Advance: target " + std::to_string(t_target) +
                                " s is before the current time " + std::to_string(t_) + " s");
  }
  AdvanceResult result;
  // IDA's own step limit (IDASetMaxNumSteps) counts the steps of one IDASolve call, one in its
  // one-step mode: the limit per Advance call is counted here, so that a step size that has
  // collapsed (or a t + h that no longer moves in round-off) ends the call instead of looping.
  long steps_this_call = 0;
  const double t_start = t_;
  while (true) {
    // The last step not yet searched for roots (all of it after a step, or what follows a root
    // delivered inside it).
    if (m.root_count > 0 && !m.root_pending && m.t_lo < m.t_step) m.SearchRoots();
    // A root or the stop time in the last step, at or before the target: delivered first.
    if (m.root_pending && m.root_t <= t_target + fuzz) {
      N_VScale(1.0, m.y_root, m.y);
      N_VScale(1.0, m.yp_root, m.yp);
      m.yp_stale = false;
      t_ = m.root_t;
      result.outcome = AdvanceResult::Outcome::kRoot;
      result.roots_found = m.root_flags;
      m.root_pending = false;
      break;
    }
    if (!m.root_pending && m.stop_pending && m.stop_t <= t_target + fuzz) {
      N_VScale(1.0, m.y_step, m.y);
      N_VScale(1.0, m.yp_step, m.yp);
      m.yp_stale = false;
      t_ = m.stop_t;
      result.outcome = AdvanceResult::Outcome::kReachedStop;
      m.stop_pending = false;
      break;
    }
    // The target within the steps taken: interpolated on the last one.
    if (t_target <= t_ + fuzz) {
      result.outcome = AdvanceResult::Outcome::kReachedTarget;
      break;
    }
    if (t_target <= m.t_step) {
      if (IDAGetDky(m.ida, t_target, 0, m.y) < 0) {
        return InternalError("interpolation failed at t = " + std::to_string(t_target) +
                             " s: " + m.last_error);
      }
      t_ = t_target;
      m.t_delivered = t_target;
      m.yp_stale = true;
      result.outcome = AdvanceResult::Outcome::kReachedTarget;
      break;
    }
    // One more step.
    if (++steps_this_call > m.settings.max_num_steps) {
      realtype h = 0;
      IDAGetLastStep(m.ida, &h);
      return Status(StatusCode::kResourceExhausted,
                    "the step size collapsed: " + std::to_string(m.settings.max_num_steps) +
                        " steps took the solution only from t = " + FormatSeconds(t_start) +
                        " s to " + FormatSeconds(m.t_step) + " s, short of " +
                        FormatSeconds(t_target) + " s (last step " + FormatSeconds(h) + " s)");
    }
    // An observer may read yp(): interpolated while the delivered time is in IDA's last step.
    if (m.step_observer) m.RefreshYp();
    realtype t_reached = m.t_step;
    const int flag = IDASolve(m.ida, t_target, &t_reached, m.y_step, m.yp_step, IDA_ONE_STEP);
    if (flag < 0) {
      // y() stays the solution at t(); a y' not yet interpolated there cannot be any more (the
      // step it lay in may no longer be IDA's last): NaN says so.
      if (m.yp_stale) {
        N_VConst(std::numeric_limits<double>::quiet_NaN(), m.yp);
        m.yp_stale = false;
      }
      if (m.packed) m.Scatter(m.y, m.yp);  // the callbacks may have left a trial state there
      return InternalError("integration failed at t = " + std::to_string(t_reached) +
                           " s: " + m.last_error);
    }
    IDAGetCurrentTime(m.ida, &m.t_step);
    if (m.step_observer) {
      if (m.packed) m.Scatter(m.y, m.yp);  // the callbacks left a trial state there
      m.step_observer(*this);
    }
    if (flag == IDA_TSTOP_RETURN) {
      m.stop_pending = true;
      m.stop_t = t_reached;
      has_stop_time_ = false;  // IDA clears a reached stop time
    }
    // The root functions at the step's end, on its own solution (at the stop time, if reached).
    if (m.root_count > 0) m.EvaluateRoots(m.t_step, m.y_step, m.yp_step, m.g_step.data());
  }
  result.t = t_;
  if (m.packed) {
    m.ScatterOne(m.y, &m.full_y);
    if (!m.yp_stale) m.ScatterOne(m.yp, &m.full_yp);
  }
  return result;
}

void IdaIntegrator::SetStepObserver(std::function<void(const IdaIntegrator&)> observer) {
  impl_->step_observer = std::move(observer);
}

void IdaIntegrator::LastStep(StepDiagnostics* out) const {
  const Impl& m = *impl_;
  IDAGetCurrentTime(m.ida, &out->t_s);
  IDAGetLastStep(m.ida, &out->h_s);
  IDAGetLastOrder(m.ida, &out->order);
  const size_t n = static_cast<size_t>(size_);
  out->error_weights.assign(n, 0.0);
  out->local_errors.assign(n, 0.0);
  out->tested.assign(n, false);
  N_Vector weights = N_VClone(m.y);
  N_Vector errors = N_VClone(m.y);
  if (!weights || !errors) throw std::bad_alloc();
  IDAGetErrWeights(m.ida, weights);
  IDAGetEstLocalErrors(m.ida, errors);
  const double* w = N_VGetArrayPointer(weights);
  const double* e = N_VGetArrayPointer(errors);
  const double* ids = N_VGetArrayPointer(m.id);
  for (size_t k = 0; k < m.live.size(); ++k) {
    const size_t i = static_cast<size_t>(m.live[k]);
    out->error_weights[i] = w[k];
    out->local_errors[i] = e[k];
    out->tested[i] = !m.suppressing || ids[k] != 0.0;
  }
  N_VDestroy(errors);
  N_VDestroy(weights);
}

IdaStats IdaIntegrator::stats() const {
  IdaStats s = impl_->Current();
  s.steps += impl_->finished.steps;
  s.residual_evals += impl_->finished.residual_evals;
  s.jacobian_evals += impl_->finished.jacobian_evals;
  s.jacobian_residual_evals += impl_->finished.jacobian_residual_evals;
  s.nonlinear_iterations += impl_->finished.nonlinear_iterations;
  s.linear_setups += impl_->finished.linear_setups;
  s.error_test_failures += impl_->finished.error_test_failures;
  s.nonlinear_failures += impl_->finished.nonlinear_failures;
  s.restarts = restarts_;
  s.root_evals = impl_->root_evals;
  return s;
}

}  // namespace parasim::solver
