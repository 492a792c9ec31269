#include "solver/ida_interpolation.h"

#include <gtest/gtest.h>
#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "solver/serial_vector_ops.h"

namespace parasim::solver {
namespace {

// Three damped oscillators, x'' + 2 zeta w x' + w^2 x = 0, as the first-order residual
// F = y' - A y (y = (x, x') per oscillator), from x = 1, x' = 0: a closed form to compare with,
// and frequencies far enough apart that IDA moves through its orders 1 to 5.
constexpr int kOscillators = 3;
constexpr int kSize = 2 * kOscillators;
constexpr double kOmega_rad_s[kOscillators] = {1.0, 3.7, 11.0};
constexpr double kZeta = 0.05;

int Residual(realtype, N_Vector y, N_Vector yp, N_Vector r, void*) {
  const double* x = N_VGetArrayPointer(y);
  const double* xp = N_VGetArrayPointer(yp);
  double* out = N_VGetArrayPointer(r);
  for (int k = 0; k < kOscillators; ++k) {
    const double w = kOmega_rad_s[k];
    out[2 * k] = xp[2 * k] - x[2 * k + 1];
    out[2 * k + 1] = xp[2 * k + 1] + 2 * kZeta * w * x[2 * k + 1] + w * w * x[2 * k];
  }
  return 0;
}

double ExactPosition(int k, double t) {
  const double w = kOmega_rad_s[k];
  const double wd = w * std::sqrt(1 - kZeta * kZeta);
  return std::exp(-kZeta * w * t) * (std::cos(wd * t) + kZeta * w / wd * std::sin(wd * t));
}

void Silent(int, const char*, const char*, char*, void*) {}

class IdaInterpolationTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &context_), 0);
    y_ = N_VNew_Serial(kSize, context_);
    yp_ = N_VNew_Serial(kSize, context_);
    // Production installs the compiled operations; SUNDIALS' own must give the same answer.
    if (GetParam()) {
      InstallCompiledSerialOps(y_);
      InstallCompiledSerialOps(yp_);
    }
    for (int k = 0; k < kOscillators; ++k) {
      NV_Ith_S(y_, 2 * k) = 1.0;
      NV_Ith_S(y_, 2 * k + 1) = 0.0;
      NV_Ith_S(yp_, 2 * k) = 0.0;
      NV_Ith_S(yp_, 2 * k + 1) = -kOmega_rad_s[k] * kOmega_rad_s[k];
    }
    ida_ = IDACreate(context_);
    ASSERT_NE(ida_, nullptr);
    ASSERT_EQ(IDAInit(ida_, Residual, 0.0, y_, yp_), IDA_SUCCESS);
    ASSERT_EQ(IDASStolerances(ida_, 1e-9, 1e-9), IDA_SUCCESS);
    ASSERT_EQ(IDASetErrHandlerFn(ida_, Silent, nullptr), IDA_SUCCESS);
    matrix_ = SUNDenseMatrix(kSize, kSize, context_);
    solver_ = SUNLinSol_Dense(y_, matrix_, context_);
    ASSERT_EQ(IDASetLinearSolver(ida_, solver_, matrix_), IDA_SUCCESS);
    ours_ = N_VClone(y_);
    theirs_ = N_VClone(y_);
  }
  void TearDown() override {
    IDAFree(&ida_);
    SUNLinSolFree(solver_);
    SUNMatDestroy(matrix_);
    for (N_Vector v : {y_, yp_, ours_, theirs_}) N_VDestroy(v);
    SUNContext_Free(&context_);
  }

  SUNContext context_ = nullptr;
  void* ida_ = nullptr;
  N_Vector y_ = nullptr, yp_ = nullptr, ours_ = nullptr, theirs_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver solver_ = nullptr;
};

TEST_P(IdaInterpolationTest, MatchesIdaGetDkyBitForBitOnEveryStepAndOrder) {
  ASSERT_TRUE(InterpolatesOnItsOwn()) << "the SUNDIALS release here takes IDAGetDky's path";
  bool order_seen[6] = {};
  double worst_error = 0;
  int compared = 0;
  double t = 0;
  while (t < 20.0) {
    ASSERT_GE(IDASolve(ida_, 20.0, &t, y_, yp_, IDA_ONE_STEP), 0);
    int order = 0;
    double h = 0;
    IDAGetLastOrder(ida_, &order);
    IDAGetLastStep(ida_, &h);
    order_seen[std::clamp(order, 0, 5)] = true;
    // Both ends of the step and points inside it, as the samples fall.
    for (int i = 0; i <= 8; ++i) {
      const double at = t - h + h * i / 8.0;
      N_VConst(-1.0, ours_);
      N_VConst(-2.0, theirs_);
      ASSERT_EQ(InterpolateOnLastStep(ida_, at, ours_), IDA_SUCCESS) << "t = " << at;
      ASSERT_EQ(IDAGetDky(ida_, at, 0, theirs_), IDA_SUCCESS) << "t = " << at;
      ASSERT_EQ(std::memcmp(N_VGetArrayPointer(ours_), N_VGetArrayPointer(theirs_),
                            sizeof(double) * kSize),
                0)
          << "t = " << at << ", order " << order;
      ++compared;
      for (int k = 0; k < kOscillators; ++k) {
        worst_error =
            std::max(worst_error, std::abs(NV_Ith_S(ours_, 2 * k) - ExactPosition(k, at)));
      }
    }
  }
  for (int order = 1; order <= 5; ++order) EXPECT_TRUE(order_seen[order]) << "order " << order;
  EXPECT_GT(compared, 500);
  // It is an interpolation of the solution, not merely IDA's bits: the closed form agrees to
  // the accuracy the tolerances allow.
  EXPECT_LT(worst_error, 1e-6);
}

TEST_P(IdaInterpolationTest, RefusesATimeBeforeTheLastStepAsIdaGetDkyDoes) {
  double t = 0;
  for (int i = 0; i < 20; ++i) ASSERT_GE(IDASolve(ida_, 20.0, &t, y_, yp_, IDA_ONE_STEP), 0);
  double h = 0;
  IDAGetLastStep(ida_, &h);
  const double before = t - 2 * h;
  EXPECT_EQ(IDAGetDky(ida_, before, 0, theirs_), IDA_BAD_T);
  EXPECT_EQ(InterpolateOnLastStep(ida_, before, ours_), IDA_BAD_T);
}

INSTANTIATE_TEST_SUITE_P(VectorOperations, IdaInterpolationTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? "Compiled" : "Sundials";
                         });

}  // namespace
}  // namespace parasim::solver
