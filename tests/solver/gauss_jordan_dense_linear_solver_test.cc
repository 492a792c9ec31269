#include "solver/gauss_jordan_dense_linear_solver.h"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

namespace parasim::solver {
namespace {

// A 3x3 system that needs pivoting (zero in the first pivot position), and a singular one.
TEST(GaussJordanDenseLinearSolverTest, SolvesWithPivotingAndReportsASingularMatrix) {
  SUNContext context = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &context), 0);
  SUNMatrix a = SUNDenseMatrix(3, 3, context);
  N_Vector x = N_VNew_Serial(3, context);
  N_Vector b = N_VNew_Serial(3, context);
  SUNLinearSolver ls = NewGaussJordanDenseLinearSolver(context);
  ASSERT_NE(ls, nullptr);
  EXPECT_EQ(SUNLinSolGetType(ls), SUNLINEARSOLVER_DIRECT);
  EXPECT_EQ(SUNLinSolInitialize(ls), SUNLS_SUCCESS);

  const double entries[3][3] = {{0, 2, 1}, {1, 1, 0}, {3, 0, 1}};  // row-major here
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) SM_ELEMENT_D(a, i, j) = entries[i][j];
  }
  // b = A (1, 2, 3)
  double* bb = N_VGetArrayPointer(b);
  bb[0] = 7;
  bb[1] = 3;
  bb[2] = 6;
  ASSERT_EQ(SUNLinSolSetup(ls, a), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolSolve(ls, a, x, b, 0.0), SUNLS_SUCCESS);
  const double* xx = N_VGetArrayPointer(x);
  EXPECT_NEAR(xx[0], 1, 1e-14);
  EXPECT_NEAR(xx[1], 2, 1e-14);
  EXPECT_NEAR(xx[2], 3, 1e-14);
  // In place (x and b one vector).
  ASSERT_EQ(SUNLinSolSolve(ls, a, b, b, 0.0), SUNLS_SUCCESS);
  EXPECT_NEAR(bb[0], 1, 1e-14);
  EXPECT_NEAR(bb[2], 3, 1e-14);

  SUNMatZero(a);  // singular: a recoverable failure, as SUNLinSol_Dense reports it
  EXPECT_EQ(SUNLinSolSetup(ls, a), SUNLS_LUFACT_FAIL);
  EXPECT_GT(SUNLinSolLastFlag(ls), 0);

  SUNLinSolFree(ls);
  N_VDestroy(b);
  N_VDestroy(x);
  SUNMatDestroy(a);
  SUNContext_Free(&context);
}

// Random systems of IDA's sizes, with a permutation that forces row exchanges at every size:
// the solution against Eigen's own LU solve, and a matrix that turns singular at its third pivot.
TEST(GaussJordanDenseLinearSolverTest, MatchesEigensLuOnRandomSystemsAndFindsTheZeroPivotColumn) {
  SUNContext context = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &context), 0);
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  for (const int n : {1, 2, 5, 16, 30, 46}) {
    SUNMatrix a = SUNDenseMatrix(n, n, context);
    N_Vector x = N_VNew_Serial(n, context);
    N_Vector b = N_VNew_Serial(n, context);
    SUNLinearSolver ls = NewGaussJordanDenseLinearSolver(context);
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) m(i, j) = normal(random);
    }
    // Rows reversed: the largest entries off the diagonal.
    m = (m + 4.0 * Eigen::MatrixXd::Identity(n, n)).colwise().reverse().eval();
    Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n) = m;
    Eigen::VectorXd rhs(n);
    for (int i = 0; i < n; ++i) rhs[i] = normal(random);
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(b), n) = rhs;
    ASSERT_EQ(SUNLinSolSetup(ls, a), SUNLS_SUCCESS) << n;
    ASSERT_EQ(SUNLinSolSolve(ls, a, x, b, 0.0), SUNLS_SUCCESS) << n;
    const Eigen::VectorXd expected = m.partialPivLu().solve(rhs);
    const Eigen::VectorXd got = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n);
    EXPECT_LT((got - expected).norm(), 1e-12 * (1.0 + expected.norm())) << n;
    EXPECT_LT((m * got - rhs).norm(), 1e-12 * (1.0 + rhs.norm())) << n;
    if (n >= 5) {
      // Column 2 a multiple of column 0 plus column 1: the third pivot is zero.
      Eigen::MatrixXd singular = m;
      singular.col(2) = 2.0 * m.col(0) - 0.5 * m.col(1);
      Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n) = singular;
      const int flag = SUNLinSolSetup(ls, a);
      // Rounding may leave a tiny pivot instead of an exact zero; if it is exact, it is column 3.
      if (flag != SUNLS_SUCCESS) {
        EXPECT_EQ(flag, SUNLS_LUFACT_FAIL);
        EXPECT_EQ(SUNLinSolLastFlag(ls), 3) << n;
      }
    }
    SUNLinSolFree(ls);
    N_VDestroy(b);
    N_VDestroy(x);
    SUNMatDestroy(a);
  }
  // An exact zero pivot at column 2 (integers: no rounding).
  SUNMatrix a = SUNDenseMatrix(3, 3, context);
  SUNLinearSolver ls = NewGaussJordanDenseLinearSolver(context);
  const double entries[3][3] = {{1, 2, 3}, {2, 4, 1}, {3, 6, 2}};  // column 1 = 2 column 0
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) SM_ELEMENT_D(a, i, j) = entries[i][j];
  }
  EXPECT_EQ(SUNLinSolSetup(ls, a), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(ls), 2);
  SUNLinSolFree(ls);
  SUNMatDestroy(a);
  SUNContext_Free(&context);
}

// A matrix with decoupled components (rows and columns zero off the diagonal, as a stowed
// parachute's cj I block): the solution against Eigen's LU of the whole matrix, the coupled
// components bit for bit those of the coupled block solved alone, in place too, and zero pivots
// reported at their column of the whole matrix.
TEST(GaussJordanDenseLinearSolverTest, SolvesDecoupledComponentsAloneWithTheSameBits) {
  SUNContext context = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &context), 0);
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  const int n = 46;
  // The ARD layout under the mains: the payload's 14 and the main's 16 coupled, the drogue's
  // 16 (components 14-29) alone; and one more alone at the end, a coupled one between.
  std::vector<int> coupled, decoupled;
  for (int i = 0; i < n; ++i) {
    const bool alone = (i >= 14 && i < 30) || i == 45;
    (alone ? decoupled : coupled).push_back(i);
  }
  const int m = static_cast<int>(coupled.size());
  Eigen::MatrixXd block(m, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) block(i, j) = normal(random);
  }
  block = (block + 4.0 * Eigen::MatrixXd::Identity(m, m)).colwise().reverse().eval();
  Eigen::MatrixXd whole = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) whole(coupled[i], coupled[j]) = block(i, j);
  }
  for (int i : decoupled) whole(i, i) = 3.0 + normal(random);
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) rhs[i] = normal(random);

  SUNMatrix a = SUNDenseMatrix(n, n, context);
  N_Vector x = N_VNew_Serial(n, context);
  N_Vector b = N_VNew_Serial(n, context);
  SUNLinearSolver ls = NewGaussJordanDenseLinearSolver(context);
  Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n) = whole;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(b), n) = rhs;
  ASSERT_EQ(SUNLinSolSetup(ls, a), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolSolve(ls, a, x, b, 0.0), SUNLS_SUCCESS);
  const Eigen::VectorXd got = Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n);
  const Eigen::VectorXd expected = whole.partialPivLu().solve(rhs);
  EXPECT_LT((got - expected).norm(), 1e-12 * (1.0 + expected.norm()));
  for (int i : decoupled) EXPECT_EQ(got[i], (1.0 / whole(i, i)) * rhs[i]) << i;

  // The coupled block alone, through the same solver.
  SUNMatrix a_block = SUNDenseMatrix(m, m, context);
  N_Vector x_block = N_VNew_Serial(m, context);
  N_Vector b_block = N_VNew_Serial(m, context);
  SUNLinearSolver ls_block = NewGaussJordanDenseLinearSolver(context);
  Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(a_block), m, m) = block;
  for (int i = 0; i < m; ++i) N_VGetArrayPointer(b_block)[i] = rhs[coupled[i]];
  ASSERT_EQ(SUNLinSolSetup(ls_block, a_block), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolSolve(ls_block, a_block, x_block, b_block, 0.0), SUNLS_SUCCESS);
  for (int i = 0; i < m; ++i) EXPECT_EQ(got[coupled[i]], N_VGetArrayPointer(x_block)[i]) << i;

  // In place.
  ASSERT_EQ(SUNLinSolSolve(ls, a, b, b, 0.0), SUNLS_SUCCESS);
  for (int i = 0; i < n; ++i) EXPECT_EQ(N_VGetArrayPointer(b)[i], got[i]) << i;

  // A zero decoupled pivot (component 20) is reported at its column, before a zero pivot of
  // the coupled block at a later column (a coupled column the copy of another).
  Eigen::MatrixXd singular = whole;
  singular(20, 20) = 0.0;
  Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n) = singular;
  EXPECT_EQ(SUNLinSolSetup(ls, a), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(ls), 21);
  // A coupled block singular at its second pivot (its first two columns equal; integers and a
  // first pivot of 8, so the elimination is exact): reported as column 2 of the whole matrix.
  Eigen::MatrixXd exact = Eigen::MatrixXd::Zero(n, n);
  for (int i : decoupled) exact(i, i) = 2.0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) exact(coupled[i], coupled[j]) = (i == j ? 8.0 : 1.0) + (i + j) % 3;
  }
  for (int i = 0; i < m; ++i) exact(coupled[i], coupled[1]) = exact(coupled[i], coupled[0]);
  Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(a), n, n) = exact;
  EXPECT_EQ(SUNLinSolSetup(ls, a), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(ls), 2);

  SUNLinSolFree(ls_block);
  N_VDestroy(b_block);
  N_VDestroy(x_block);
  SUNMatDestroy(a_block);
  SUNLinSolFree(ls);
  N_VDestroy(b);
  N_VDestroy(x);
  SUNMatDestroy(a);
  SUNContext_Free(&context);
}

}  // namespace
}  // namespace parasim::solver
