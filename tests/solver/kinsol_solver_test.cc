#include "solver/kinsol_solver.h"

#include <gtest/gtest.h>

#include <cmath>

namespace parasim::solver {
namespace {

TEST(KinsolSolverTest, SolvesACoupledNonlinearSystem) {
  // x^2 + y^2 = 4, x y = 1: a root near (1.932, 0.518).
  NonlinearFunction f = [](const Eigen::VectorXd& x, Eigen::VectorXd* r) {
    r->resize(2);
    (*r)[0] = x[0] * x[0] + x[1] * x[1] - 4;
    (*r)[1] = x[0] * x[1] - 1;
    return true;
  };
  Eigen::VectorXd x0(2), scale = Eigen::VectorXd::Ones(2);
  x0 << 2.0, 0.3;
  StatusOr<NonlinearResult> result = SolveNonlinear(f, x0, scale, scale);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const double x = result->x[0], y = result->x[1];
  EXPECT_NEAR(x * x + y * y, 4.0, 1e-9);
  EXPECT_NEAR(x * y, 1.0, 1e-9);
  // Closed form: x^2 = 2 + sqrt(3).
  EXPECT_NEAR(x, std::sqrt(2 + std::sqrt(3.0)), 1e-9);
}

TEST(KinsolSolverTest, NoSolutionIsAnErrorThatSaysSo) {
  NonlinearFunction f = [](const Eigen::VectorXd& x, Eigen::VectorXd* r) {
    r->resize(1);
    (*r)[0] = x[0] * x[0] + 1;  // never zero
    return true;
  };
  Eigen::VectorXd x0(1), scale = Eigen::VectorXd::Ones(1);
  x0 << 1.0;
  StatusOr<NonlinearResult> result = SolveNonlinear(f, x0, scale, scale);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInternal);
  EXPECT_NE(result.status().message().find("did not converge"), std::string::npos);
}

}  // namespace
}  // namespace parasim::solver
