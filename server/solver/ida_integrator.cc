#include "solver/ida_integrator.h"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdarg>
#include <cstdio>
#include <stdexcept>

namespace parasim::solver {

struct IdaIntegrator::Impl {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector yp = nullptr;
  N_Vector id = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* ida = nullptr;
  std::string last_error;
  std::vector<int> directions;
  int root_count = 0;
  bool root_init = false;
  IdaStats finished;  // counters of the runs before the last restart (IDAReInit zeroes them)

  IdaStats Current() const {
    IdaStats s;
    long lin_res = 0;
    IDAGetNumSteps(ida, &s.steps);
    IDAGetNumResEvals(ida, &s.residual_evals);
    IDAGetNumJacEvals(ida, &s.jacobian_evals);
    IDAGetNumLinResEvals(ida, &lin_res);
    IDAGetNumGEvals(ida, &s.root_evals);
    IDAGetNumErrTestFails(ida, &s.error_test_failures);
    IDAGetNumNonlinSolvConvFails(ida, &s.nonlinear_failures);
    IDAGetLastStep(ida, &s.last_step_s);
    IDAGetLastOrder(ida, &s.last_order);
    s.residual_evals += lin_res;
    return s;
  }

  ~Impl() {
    if (ida) IDAFree(&ida);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (id) N_VDestroy(id);
    if (yp) N_VDestroy(yp);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

namespace {

int ResidualAdapter(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* user_data) {
  auto* system = static_cast<DaeSystem*>(user_data);
  return system->Residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r));
}

int RootAdapter(realtype t, N_Vector y, N_Vector yp, realtype* g, void* user_data) {
  static_cast<DaeSystem*>(user_data)->Roots(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), g);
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

IdaIntegrator::IdaIntegrator(DaeSystem* system, int size, const IdaSettings& settings)
    : impl_(std::make_unique<Impl>()), system_(system), size_(size) {
  Impl& m = *impl_;
  Check(SUNContext_Create(nullptr, &m.context), "SUNContext_Create");
  m.y = N_VNew_Serial(size, m.context);
  m.yp = N_VNew_Serial(size, m.context);
  m.id = N_VNew_Serial(size, m.context);
  if (!m.y || !m.yp || !m.id) throw std::bad_alloc();
  N_VConst(0.0, m.y);
  N_VConst(0.0, m.yp);
  N_VConst(1.0, m.id);  // every component differential
  m.ida = IDACreate(m.context);
  if (!m.ida) throw std::bad_alloc();
  Check(IDASetErrHandlerFn(m.ida, ErrorHandler, &m.last_error), "IDASetErrHandlerFn");
  Check(IDAInit(m.ida, ResidualAdapter, 0.0, m.y, m.yp), "IDAInit");
  Check(IDASetUserData(m.ida, system_), "IDASetUserData");
  Check(IDASStolerances(m.ida, settings.relative_tolerance, settings.absolute_tolerance),
        "IDASStolerances");
  Check(IDASetId(m.ida, m.id), "IDASetId");
  Check(IDASetMaxNumSteps(m.ida, settings.max_num_steps), "IDASetMaxNumSteps");
  if (settings.max_step_s > 0) Check(IDASetMaxStep(m.ida, settings.max_step_s), "IDASetMaxStep");
  m.matrix = SUNDenseMatrix(size, size, m.context);
  m.linear_solver = SUNLinSol_Dense(m.y, m.matrix, m.context);
  if (!m.matrix || !m.linear_solver) throw std::bad_alloc();
  Check(IDASetLinearSolver(m.ida, m.linear_solver, m.matrix), "IDASetLinearSolver");
  Check(IDASetNoInactiveRootWarn(m.ida), "IDASetNoInactiveRootWarn");
}

IdaIntegrator::~IdaIntegrator() = default;

const double* IdaIntegrator::y() const { return N_VGetArrayPointer(impl_->y); }
const double* IdaIntegrator::yp() const { return N_VGetArrayPointer(impl_->yp); }

Status IdaIntegrator::Restart(double t0, const double* y0, const double* yp_guess, double t_hint) {
  Impl& m = *impl_;
  double* y = N_VGetArrayPointer(m.y);
  double* yp = N_VGetArrayPointer(m.yp);
  for (int i = 0; i < size_; ++i) {
    y[i] = y0[i];
    yp[i] = yp_guess ? yp_guess[i] : 0.0;
  }
  const IdaStats before = m.Current();
  m.finished.steps += before.steps;
  m.finished.residual_evals += before.residual_evals;
  m.finished.jacobian_evals += before.jacobian_evals;
  m.finished.root_evals += before.root_evals;
  m.finished.error_test_failures += before.error_test_failures;
  m.finished.nonlinear_failures += before.nonlinear_failures;
  int flag = IDAReInit(m.ida, t0, m.y, m.yp);
  if (flag < 0) return InternalError("IDAReInit failed: " + m.last_error);
  const int roots = system_->RootCount();
  if (roots != m.root_count || !m.root_init) {
    flag = IDARootInit(m.ida, roots, roots > 0 ? RootAdapter : nullptr);
    if (flag < 0) return InternalError("IDARootInit failed: " + m.last_error);
    m.root_count = roots;
    m.root_init = true;
  }
  if (roots > 0) {
    m.directions.assign(static_cast<size_t>(roots), 0);
    system_->RootDirections(m.directions.data());
    flag = IDASetRootDirection(m.ida, m.directions.data());
    if (flag < 0) return InternalError("IDASetRootDirection failed: " + m.last_error);
  }
  if (has_stop_time_) IDASetStopTime(m.ida, stop_time_);
  // All components are differential: IDA_YA_YDP_INIT then computes y' for the given y.
  flag = IDACalcIC(m.ida, IDA_YA_YDP_INIT, t_hint);
  if (flag < 0) {
    return InternalError("could not make initial derivatives consistent at t = " +
                         std::to_string(t0) + " s (IDACalcIC: " + m.last_error + ")");
  }
  flag = IDAGetConsistentIC(m.ida, m.y, m.yp);
  if (flag < 0) return InternalError("IDAGetConsistentIC failed: " + m.last_error);
  t_ = t0;
  ++restarts_;
  return OkStatus();
}

void IdaIntegrator::SetStopTime(double t_stop) {
  has_stop_time_ = true;
  stop_time_ = t_stop;
  IDASetStopTime(impl_->ida, t_stop);
}

void IdaIntegrator::ClearStopTime() {
  has_stop_time_ = false;
  // SUNDIALS 6.4 has no IDAClearStopTime: a stop time beyond any run has the same effect.
  IDASetStopTime(impl_->ida, 1e300);
}

StatusOr<AdvanceResult> IdaIntegrator::Advance(double t_target) {
  Impl& m = *impl_;
  realtype t_reached = t_;
  const int flag = IDASolve(m.ida, t_target, &t_reached, m.y, m.yp, IDA_NORMAL);
  if (flag < 0) {
    return InternalError("integration failed at t = " + std::to_string(t_reached) +
                         " s: " + m.last_error);
  }
  t_ = t_reached;
  AdvanceResult result;
  result.t = t_reached;
  if (flag == IDA_ROOT_RETURN) {
    result.outcome = AdvanceResult::Outcome::kRoot;
    result.roots_found.assign(static_cast<size_t>(m.root_count), 0);
    IDAGetRootInfo(m.ida, result.roots_found.data());
  } else if (flag == IDA_TSTOP_RETURN) {
    result.outcome = AdvanceResult::Outcome::kReachedStop;
    has_stop_time_ = false;  // IDA clears a reached stop time
  } else {
    result.outcome = AdvanceResult::Outcome::kReachedTarget;
  }
  return result;
}

IdaStats IdaIntegrator::stats() const {
  IdaStats s = impl_->Current();
  s.steps += impl_->finished.steps;
  s.residual_evals += impl_->finished.residual_evals;
  s.jacobian_evals += impl_->finished.jacobian_evals;
  s.root_evals += impl_->finished.root_evals;
  s.error_test_failures += impl_->finished.error_test_failures;
  s.nonlinear_failures += impl_->finished.nonlinear_failures;
  s.restarts = restarts_;
  return s;
}

}  // namespace parasim::solver
