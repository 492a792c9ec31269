#include "solver/kinsol_solver.h"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <initializer_list>
#include <sstream>
#include <string>

#include "solver/serial_vector_ops.h"

namespace parasim::solver {

namespace {

struct Problem {
  const NonlinearFunction* f;
  Eigen::VectorXd x, r;
  std::string last_error;
};

int SystemAdapter(N_Vector u, N_Vector fval, void* user_data) {
  auto* p = static_cast<Problem*>(user_data);
  const long n = N_VGetLength(u);
  p->x = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(u), n);
  if (!(*p->f)(p->x, &p->r)) return 1;  // recoverable: KINSOL shortens the step
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(fval), n) = p->r;
  return p->r.allFinite() ? 0 : 1;
}

void ErrorHandler(int error_code, const char* module, const char* function, char* msg,
                  void* user_data) {
  auto* last = static_cast<std::string*>(user_data);
  *last = std::string(module) + "::" + function + " (" + std::to_string(error_code) + "): " + msg;
}

// Owns the KINSOL objects; frees them in reverse order of creation.
struct Kinsol {
  SUNContext context = nullptr;
  N_Vector u = nullptr, u_scale = nullptr, f_scale = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* mem = nullptr;
  ~Kinsol() {
    if (mem) KINFree(&mem);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (f_scale) N_VDestroy(f_scale);
    if (u_scale) N_VDestroy(u_scale);
    if (u) N_VDestroy(u);
    if (context) SUNContext_Free(&context);
  }
};

}  // namespace

StatusOr<NonlinearResult> SolveNonlinear(const NonlinearFunction& f, const Eigen::VectorXd& x0,
                                         const Eigen::VectorXd& x_scale,
                                         const Eigen::VectorXd& f_scale,
                                         const NonlinearSettings& settings) {
  const long n = x0.size();
  Problem problem{&f, x0, Eigen::VectorXd::Zero(n), {}};
  Kinsol k;
  if (SUNContext_Create(nullptr, &k.context) != 0) return InternalError("SUNContext_Create failed");
  k.u = N_VNew_Serial(n, k.context);
  k.u_scale = N_VNew_Serial(n, k.context);
  k.f_scale = N_VNew_Serial(n, k.context);
  for (N_Vector v : {k.u, k.u_scale, k.f_scale}) InstallCompiledSerialOps(v);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(k.u), n) = x0;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(k.u_scale), n) = x_scale;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(k.f_scale), n) = f_scale;
  k.mem = KINCreate(k.context);
  k.matrix = SUNDenseMatrix(n, n, k.context);
  k.linear_solver = SUNLinSol_Dense(k.u, k.matrix, k.context);
  if (!k.mem || !k.matrix || !k.linear_solver) return InternalError("KINSOL set-up: out of memory");
  KINSetErrHandlerFn(k.mem, ErrorHandler, &problem.last_error);
  if (KINInit(k.mem, SystemAdapter, k.u) < 0 || KINSetUserData(k.mem, &problem) < 0 ||
      KINSetLinearSolver(k.mem, k.linear_solver, k.matrix) < 0 ||
      KINSetFuncNormTol(k.mem, settings.function_tolerance) < 0 ||
      KINSetScaledStepTol(k.mem, settings.step_tolerance) < 0 ||
      KINSetNumMaxIters(k.mem, settings.max_iterations) < 0 || KINSetMaxSetupCalls(k.mem, 1) < 0) {
    return InternalError("KINSOL set-up failed: " + problem.last_error);
  }
  const int flag = KINSol(k.mem, k.u, KIN_LINESEARCH, k.u_scale, k.f_scale);
  NonlinearResult result;
  result.x = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(k.u), n);
  KINGetNumNonlinSolvIters(k.mem, &result.iterations);
  KINGetNumFuncEvals(k.mem, &result.function_evals);
  KINGetFuncNorm(k.mem, &result.scaled_residual_norm);
  if (flag < 0) {
    std::ostringstream os;
    os << "nonlinear solve did not converge after " << result.iterations
       << " iterations (scaled residual " << result.scaled_residual_norm << "; "
       << problem.last_error << ")";
    return InternalError(os.str());
  }
  return result;
}

}  // namespace parasim::solver
