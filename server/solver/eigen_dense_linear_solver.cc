#include "solver/eigen_dense_linear_solver.h"

#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <vector>

namespace parasim::solver {

namespace {

struct EigenDenseLu {
  // The inverse of the last matrix set up: IDA solves with one iteration matrix some 50 to 150
  // times (its Newton iterations reuse it over many steps), and at these sizes one
  // matrix-vector product costs a fraction of two triangular solves.
  Eigen::MatrixXd inverse;
  Eigen::VectorXd column;                  // scratch: the pivot column of the elimination
  Eigen::VectorXd rhs;                     // b, kept when x and b are one vector
  std::vector<Eigen::Index> swapped_with;  // the row exchanged with row k at pivot k
  sunindextype last_flag = 0;
};

// In-place Gauss-Jordan inversion with partial pivoting (the sweep form: each pivot step turns
// column k into the inverse's column, so no identity matrix is carried). Pivot candidates are
// those of LU with partial pivoting, so a zero pivot shows in the same column. Returns 0, or
// the 1-based column of a zero pivot. About n^3 multiply-adds in column-wise loops: at 16-46
// components several times faster than Eigen's blocked LU and inverse (callgrind, SM2 ARD:
// 218k instructions per set-up at n = 30).
sunindextype InvertInPlace(Eigen::MatrixXd* matrix, Eigen::VectorXd* column,
                           std::vector<Eigen::Index>* swapped_with) {
  Eigen::MatrixXd& a = *matrix;
  const Eigen::Index n = a.rows();
  swapped_with->resize(static_cast<size_t>(n));
  column->resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    a.col(k).tail(n - k).cwiseAbs().maxCoeff(&p);
    p += k;
    if (a(p, k) == 0.0) return k + 1;
    (*swapped_with)[static_cast<size_t>(k)] = p;
    if (p != k) a.row(p).swap(a.row(k));
    const double inverse_pivot = 1.0 / a(k, k);
    *column = a.col(k);
    (*column)[k] = 0.0;  // row k is only scaled
    a(k, k) = 1.0;
    a.row(k) *= inverse_pivot;
    // A(i, j) -= A(i, k) A(k, j) / p for i != k, column by column (contiguous).
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j == k) continue;
      const double a_kj = a(k, j);
      if (a_kj != 0.0) a.col(j) -= a_kj * *column;
    }
    a.col(k) = -inverse_pivot * *column;
    a(k, k) = inverse_pivot;
  }
  // Row exchanges of the matrix are column exchanges of the inverse, undone in reverse order.
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const Eigen::Index p = (*swapped_with)[static_cast<size_t>(k)];
    if (p != k) a.col(p).swap(a.col(k));
  }
  return 0;
}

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
  c.inverse = Eigen::Map<const Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n);
  // A zero pivot: singular, as SUNLinSol_Dense reports it (recoverable, the column in lastflag).
  c.last_flag = InvertInPlace(&c.inverse, &c.column, &c.swapped_with);
  return c.last_flag == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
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
