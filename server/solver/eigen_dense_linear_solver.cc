#include "solver/eigen_dense_linear_solver.h"

#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <Eigen/LU>

namespace parasim::solver {

namespace {

struct EigenDenseLu {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  // The inverse, formed from the LU at each setup: IDA solves with one factorisation some 50 to
  // 150 times (its Newton iterations reuse the iteration matrix over many steps), and at these
  // sizes one matrix-vector product costs a fraction of two of Eigen's blocked triangular solves.
  Eigen::MatrixXd inverse;
  Eigen::VectorXd rhs;  // b, kept when x and b are one vector
  sunindextype last_flag = 0;
};

EigenDenseLu& Content(SUNLinearSolver s) { return *static_cast<EigenDenseLu*>(s->content); }

SUNLinearSolver_Type LuGetType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID LuGetId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int LuInitialize(SUNLinearSolver s) {
  Content(s).last_flag = 0;
  return SUNLS_SUCCESS;
}
int LuSetup(SUNLinearSolver s, SUNMatrix a) {
  EigenDenseLu& c = Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  c.lu.compute(Eigen::Map<const Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n));
  // A zero pivot: singular, as SUNLinSol_Dense reports it (recoverable, the column in lastflag).
  const auto diagonal = c.lu.matrixLU().diagonal();
  for (sunindextype k = 0; k < n; ++k) {
    if (diagonal[k] == 0.0) {
      c.last_flag = k + 1;
      return SUNLS_LUFACT_FAIL;
    }
  }
  c.inverse = c.lu.inverse();
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}
int LuSolve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, realtype) {
  EigenDenseLu& c = Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  Eigen::Map<Eigen::VectorXd> out(N_VGetArrayPointer(x), n);
  c.rhs = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n);
  out.noalias() = c.inverse * c.rhs;
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}
sunindextype LuLastFlag(SUNLinearSolver s) { return Content(s).last_flag; }
int LuFree(SUNLinearSolver s) {
  if (!s) return SUNLS_SUCCESS;
  delete static_cast<EigenDenseLu*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver NewEigenDenseLinearSolver(SUNContext context) {
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (!s) return nullptr;
  s->ops->gettype = LuGetType;
  s->ops->getid = LuGetId;
  s->ops->initialize = LuInitialize;
  s->ops->setup = LuSetup;
  s->ops->solve = LuSolve;
  s->ops->lastflag = LuLastFlag;
  s->ops->free = LuFree;
  s->content = new EigenDenseLu;
  return s;
}

}  // namespace parasim::solver
