#include "solver/gauss_jordan_dense_linear_solver.h"

#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "solver/vector_clones.h"

namespace parasim::solver {

namespace {

struct GaussJordanInverse {
  // The inverse of the last matrix set up: IDA solves with one iteration matrix some 50 to 150
  // times (its Newton iterations reuse it over many steps), and at these sizes one
  // matrix-vector product costs a fraction of two triangular solves.
  Eigen::MatrixXd inverse;
  Eigen::VectorXd column;                  // scratch: the pivot column of the elimination
  Eigen::VectorXd rhs;                     // b, kept when x and b are one vector
  std::vector<Eigen::Index> swapped_with;  // the row exchanged with row k at pivot k
  std::vector<Eigen::Index> to_update;     // scratch: the columns a pivot step changes
  sunindextype last_flag = 0;
};

// a_j(i) -= a_j(k) column(i) for three distinct columns a_0, a_1, a_2 (their factors read
// before the loop; column(k) is zero, so row k is left as it is).
inline void UpdateThreeColumns(Eigen::Index n, Eigen::Index k, const double* __restrict column,
                               double* __restrict a0, double* __restrict a1,
                               double* __restrict a2) {
  const double f0 = a0[k], f1 = a1[k], f2 = a2[k];
  for (Eigen::Index i = 0; i < n; ++i) {
    const double c = column[i];
    a0[i] -= f0 * c;
    a1[i] -= f1 * c;
    a2[i] -= f2 * c;
  }
}

// In-place Gauss-Jordan inversion with partial pivoting (the sweep form: each pivot step turns
// column k into the inverse's column, so no identity matrix is carried) of the column-major
// n x n matrix a. Pivot candidates are those of LU with partial pivoting (the first of the
// largest magnitudes), so a zero pivot shows in the same column. Returns 0, or the 1-based
// column of a zero pivot. About n^3 multiply-adds in contiguous column loops: at 16-46
// components several times faster than Eigen's blocked LU and inverse.
PARASIM_VECTOR_CLONES sunindextype InvertInPlace(Eigen::Index n, double* a, double* column,
                                                 Eigen::Index* to_update,
                                                 Eigen::Index* swapped_with) {
  for (Eigen::Index k = 0; k < n; ++k) {
    double* a_k = a + k * n;  // column k
    Eigen::Index p = k;
    double largest = std::abs(a_k[k]);
    for (Eigen::Index i = k + 1; i < n; ++i) {
      if (std::abs(a_k[i]) > largest) {
        largest = std::abs(a_k[i]);
        p = i;
      }
    }
    if (a_k[p] == 0.0) return k + 1;
    swapped_with[k] = p;
    if (p != k) {
      for (Eigen::Index j = 0; j < n; ++j) std::swap(a[j * n + p], a[j * n + k]);
    }
    const double inverse_pivot = 1.0 / a_k[k];
    std::copy(a_k, a_k + n, column);
    column[k] = 0.0;  // row k is only scaled
    a_k[k] = 1.0;
    for (Eigen::Index j = 0; j < n; ++j) a[j * n + k] *= inverse_pivot;
    // A(i, j) -= A(k, j) column(i) for i != k, for the columns j != k with A(k, j) != 0,
    // three columns per pass over `column` (each element gets the same operation as one
    // column at a time: the same bits).
    Eigen::Index count = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j != k && a[j * n + k] != 0.0) to_update[count++] = j;
    }
    Eigen::Index t = 0;
    for (; t + 2 < count; t += 3) {
      UpdateThreeColumns(n, k, column, a + to_update[t] * n, a + to_update[t + 1] * n,
                         a + to_update[t + 2] * n);
    }
    for (; t < count; ++t) {
      double* a_j = a + to_update[t] * n;
      const double a_kj = a_j[k];
      for (Eigen::Index i = 0; i < n; ++i) a_j[i] -= a_kj * column[i];
    }
    for (Eigen::Index i = 0; i < n; ++i) a_k[i] = -inverse_pivot * column[i];
    a_k[k] = inverse_pivot;
  }
  // Row exchanges of the matrix are column exchanges of the inverse, undone in reverse order.
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const Eigen::Index p = swapped_with[k];
    if (p != k) std::swap_ranges(a + p * n, a + p * n + n, a + k * n);
  }
  return 0;
}

// x = A b for the column-major n x n matrix a: x = sum_j A(:, j) b_j, the columns added in turn
// to every element, three per pass over x (x is loaded and stored once per pass).
PARASIM_VECTOR_CLONES void MultiplyColumnMajor(Eigen::Index n, const double* __restrict a,
                                               const double* __restrict b, double* __restrict x) {
  for (Eigen::Index i = 0; i < n; ++i) x[i] = a[i] * b[0];
  Eigen::Index j = 1;
  for (; j + 2 < n; j += 3) {
    const double* a0 = a + j * n;
    const double* a1 = a0 + n;
    const double* a2 = a1 + n;
    const double b0 = b[j], b1 = b[j + 1], b2 = b[j + 2];
    for (Eigen::Index i = 0; i < n; ++i) x[i] = ((x[i] + a0[i] * b0) + a1[i] * b1) + a2[i] * b2;
  }
  for (; j < n; ++j) {
    const double* a0 = a + j * n;
    const double b0 = b[j];
    for (Eigen::Index i = 0; i < n; ++i) x[i] += a0[i] * b0;
  }
}

GaussJordanInverse& Content(SUNLinearSolver s) {
  return *static_cast<GaussJordanInverse*>(s->content);
}

SUNLinearSolver_Type LuGetType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID LuGetId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int LuInitialize(SUNLinearSolver s) {
  Content(s).last_flag = 0;
  return SUNLS_SUCCESS;
}
int LuSetup(SUNLinearSolver s, SUNMatrix a) {
  GaussJordanInverse& c = Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  c.inverse = Eigen::Map<const Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n);
  c.column.resize(n);
  c.swapped_with.resize(static_cast<size_t>(n));
  c.to_update.resize(static_cast<size_t>(n));
  // A zero pivot: singular, as SUNLinSol_Dense reports it (recoverable, the column in lastflag).
  c.last_flag = InvertInPlace(n, c.inverse.data(), c.column.data(), c.to_update.data(),
                              c.swapped_with.data());
  return c.last_flag == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}
int LuSolve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, realtype) {
  GaussJordanInverse& c = Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  c.rhs = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n);
  MultiplyColumnMajor(n, c.inverse.data(), c.rhs.data(), N_VGetArrayPointer(x));
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}
sunindextype LuLastFlag(SUNLinearSolver s) { return Content(s).last_flag; }
int LuFree(SUNLinearSolver s) {
  if (!s) return SUNLS_SUCCESS;
  delete static_cast<GaussJordanInverse*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver NewGaussJordanDenseLinearSolver(SUNContext context) {
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (!s) return nullptr;
  s->ops->gettype = LuGetType;
  s->ops->getid = LuGetId;
  s->ops->initialize = LuInitialize;
  s->ops->setup = LuSetup;
  s->ops->solve = LuSolve;
  s->ops->lastflag = LuLastFlag;
  s->ops->free = LuFree;
  s->content = new GaussJordanInverse;
  return s;
}

}  // namespace parasim::solver
