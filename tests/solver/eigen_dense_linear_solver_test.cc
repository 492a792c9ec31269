#include "solver/eigen_dense_linear_solver.h"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace parasim::solver {
namespace {

// A 3x3 system that needs pivoting (zero in the first pivot position), and a singular one.
TEST(EigenDenseLinearSolverTest, SolvesWithPivotingAndReportsASingularMatrix) {
  SUNContext context = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &context), 0);
  SUNMatrix a = SUNDenseMatrix(3, 3, context);
  N_Vector x = N_VNew_Serial(3, context);
  N_Vector b = N_VNew_Serial(3, context);
  SUNLinearSolver ls = NewEigenDenseLinearSolver(context);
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

}  // namespace
}  // namespace parasim::solver
