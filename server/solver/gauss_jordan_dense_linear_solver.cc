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
  //
  // Only over the coupled components: a component whose row and column hold nothing but the
  // diagonal (a parachute still stowed or already gone: its residual is y' and nothing reads
  // its state, so its block is cj I) is solved alone, x_i = b_i / a_ii. Under the ARD mission's
  // mains that leaves 30 of SM2's 46 components and 19 of SM1's 24. Gauss-Jordan on the whole
  // matrix gives the coupled block the same bits: a decoupled pivot changes no coupled entry,
  // and a coupled pivot subtracts exact zeros from the decoupled rows and columns.
  Eigen::MatrixXd inverse;                 // m x m, m = coupled.size()
  std::vector<Eigen::Index> coupled;       // the components of the inverse, ascending
  std::vector<Eigen::Index> decoupled;     // the others, ascending
  Eigen::VectorXd decoupled_inverse;       // 1 / a_ii for each decoupled i
  Eigen::VectorXd column;                  // scratch: the pivot column of the elimination
  Eigen::VectorXd rhs;                     // b on the coupled components
  Eigen::VectorXd solution;                // x on the coupled components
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
// True if row i and column i of the column-major n x n matrix a are zero off the diagonal.
bool IsDecoupled(Eigen::Index n, const double* a, Eigen::Index i) {
  for (Eigen::Index j = 0; j < n; ++j) {
    if (j != i && (a[j * n + i] != 0.0 || a[i * n + j] != 0.0)) return false;
  }
  return true;
}

int LuSetup(SUNLinearSolver s, SUNMatrix a) {
  GaussJordanInverse& c = Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  const double* data = SUNDenseMatrix_Data(a);
  c.coupled.clear();
  c.decoupled.clear();
  // The first zero pivot Gauss-Jordan on the whole matrix would meet (1-based), 0 if none.
  sunindextype zero_pivot = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!IsDecoupled(n, data, i)) {
      c.coupled.push_back(i);
      continue;
    }
    c.decoupled.push_back(i);
    if (data[i * n + i] == 0.0 && zero_pivot == 0) zero_pivot = i + 1;
  }
  const auto m = static_cast<Eigen::Index>(c.coupled.size());
  c.decoupled_inverse.resize(static_cast<Eigen::Index>(c.decoupled.size()));
  for (size_t d = 0; d < c.decoupled.size(); ++d) {
    const Eigen::Index i = c.decoupled[d];
    c.decoupled_inverse[static_cast<Eigen::Index>(d)] = 1.0 / data[i * n + i];
  }
  if (m == n) {
    c.inverse = Eigen::Map<const Eigen::MatrixXd>(data, n, n);
  } else {
    c.inverse.resize(m, m);
    for (Eigen::Index col = 0; col < m; ++col) {
      const double* from = data + c.coupled[static_cast<size_t>(col)] * n;
      double* to = c.inverse.data() + col * m;
      for (Eigen::Index row = 0; row < m; ++row) to[row] = from[c.coupled[static_cast<size_t>(row)]];
    }
  }
  c.column.resize(m);
  c.rhs.resize(m);
  c.solution.resize(m);
  c.swapped_with.resize(static_cast<size_t>(m));
  c.to_update.resize(static_cast<size_t>(m));
  // A zero pivot: singular, as SUNLinSol_Dense reports it (recoverable, the column in lastflag).
  const sunindextype coupled_zero = InvertInPlace(m, c.inverse.data(), c.column.data(),
                                                  c.to_update.data(), c.swapped_with.data());
  if (coupled_zero != 0) {
    const sunindextype column = c.coupled[static_cast<size_t>(coupled_zero - 1)] + 1;
    zero_pivot = zero_pivot == 0 ? column : std::min(zero_pivot, column);
  }
  c.last_flag = zero_pivot;
  return c.last_flag == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}
int LuSolve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, realtype) {
  GaussJordanInverse& c = Content(s);
  const sunindextype n = SUNDenseMatrix_Rows(a);
  const double* b_data = N_VGetArrayPointer(b);
  double* x_data = N_VGetArrayPointer(x);  // may be b's
  const auto m = static_cast<Eigen::Index>(c.coupled.size());
  if (m == n) {
    c.rhs = Eigen::Map<const Eigen::VectorXd>(b_data, n);
    MultiplyColumnMajor(n, c.inverse.data(), c.rhs.data(), x_data);
  } else {
    for (Eigen::Index k = 0; k < m; ++k) c.rhs[k] = b_data[c.coupled[static_cast<size_t>(k)]];
    if (m > 0) MultiplyColumnMajor(m, c.inverse.data(), c.rhs.data(), c.solution.data());
    for (size_t d = 0; d < c.decoupled.size(); ++d) {
      const Eigen::Index i = c.decoupled[d];
      x_data[i] = c.decoupled_inverse[static_cast<Eigen::Index>(d)] * b_data[i];
    }
    for (Eigen::Index k = 0; k < m; ++k) x_data[c.coupled[static_cast<size_t>(k)]] = c.solution[k];
  }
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
