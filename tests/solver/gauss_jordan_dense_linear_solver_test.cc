#include "solver/gauss_jordan_dense_linear_solver.h"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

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

}  // namespace
}  // namespace parasim::solver
