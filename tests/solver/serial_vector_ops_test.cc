#include "solver/serial_vector_ops.h"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <functional>
#include <random>
#include <vector>

namespace parasim::solver {
namespace {

// Every installed operation against SUNDIALS' own serial implementation on the same data: the
// results must be the same to the last bit (the compiled operations replicate the serial code's
// arithmetic, case by case). Two sets of vectors, one with SUNDIALS' operations, one with the
// compiled ones, hold the same random values (signed, over several decades, some zeros).
class SerialVectorOpsTest : public ::testing::Test {
 protected:
  static constexpr int kVectors = 7;
  static constexpr sunindextype kLength = 37;

  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &context_), 0);
    std::mt19937_64 random(20261214);
    std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-6, 6);
    for (int k = 0; k < kVectors; ++k) {
      reference_.push_back(N_VNew_Serial(kLength, context_));
      compiled_.push_back(N_VNew_Serial(kLength, context_));
      N_VEnableFusedOps_Serial(reference_.back(), SUNTRUE);
      InstallCompiledSerialOps(compiled_.back());
      for (sunindextype i = 0; i < kLength; ++i) {
        const double v = (i % 11 == 3) ? 0.0 : mantissa(random) * std::pow(10.0, exponent(random));
        NV_Ith_S(reference_.back(), i) = v;
        NV_Ith_S(compiled_.back(), i) = v;
      }
    }
  }
  void TearDown() override {
    for (N_Vector v : reference_) N_VDestroy(v);
    for (N_Vector v : compiled_) N_VDestroy(v);
    SUNContext_Free(&context_);
  }

  // The same operation on both sets (`op` gets the set), then every vector compared bitwise.
  void ExpectSame(const std::function<void(std::vector<N_Vector>&)>& op, const char* what) {
    op(reference_);
    op(compiled_);
    for (int k = 0; k < kVectors; ++k) {
      EXPECT_EQ(std::memcmp(N_VGetArrayPointer(reference_[k]), N_VGetArrayPointer(compiled_[k]),
                            sizeof(double) * kLength),
                0)
          << what << ": vector " << k << " differs";
    }
  }
  // A scalar result of the same operation on both sets, compared bitwise.
  void ExpectSameScalar(const std::function<double(std::vector<N_Vector>&)>& op, const char* what) {
    const double a = op(reference_), b = op(compiled_);
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << ": " << a << " vs " << b;
  }

  SUNContext context_ = nullptr;
  std::vector<N_Vector> reference_, compiled_;
};

TEST_F(SerialVectorOpsTest, ClonesCarryTheCompiledOperations) {
  N_Vector clone = N_VClone(compiled_[0]);
  EXPECT_EQ(clone->ops->nvlinearcombination, compiled_[0]->ops->nvlinearcombination);
  EXPECT_NE(clone->ops->nvlinearsum, reference_[0]->ops->nvlinearsum);
  EXPECT_EQ(N_VGetLength(clone), kLength);
  N_VDestroy(clone);
  InstallCompiledSerialOps(nullptr);  // left alone
}

TEST_F(SerialVectorOpsTest, LinearSumInEveryCaseOfTheSerialCode) {
  // Coefficient pairs that select each branch of N_VLinearSum_Serial, out of place and in
  // place (z = x, z = y).
  const double pairs[][2] = {{1, 1},    {1, -1},    {-1, 1},     {1, 0.3},    {0.3, 1}, {-1, 0.3},
                             {0.3, -1}, {0.7, 0.7}, {0.7, -0.7}, {0.3, -2.5}, {-1, -1}, {0, 0}};
  for (const auto& p : pairs) {
    const double a = p[0], b = p[1];
    ExpectSame([&](std::vector<N_Vector>& v) { N_VLinearSum(a, v[0], b, v[1], v[2]); }, "z");
    ExpectSame([&](std::vector<N_Vector>& v) { N_VLinearSum(a, v[0], b, v[1], v[1]); }, "z=y");
    ExpectSame([&](std::vector<N_Vector>& v) { N_VLinearSum(a, v[3], b, v[4], v[3]); }, "z=x");
  }
}

TEST_F(SerialVectorOpsTest, ElementwiseOperations) {
  ExpectSame([](std::vector<N_Vector>& v) { N_VScale(-2.5, v[0], v[1]); }, "scale");
  ExpectSame([](std::vector<N_Vector>& v) { N_VScale(1.0, v[2], v[3]); }, "scale 1");
  ExpectSame([](std::vector<N_Vector>& v) { N_VScale(-1.0, v[2], v[2]); }, "scale -1 in place");
  ExpectSame([](std::vector<N_Vector>& v) { N_VProd(v[0], v[1], v[2]); }, "prod");
  ExpectSame([](std::vector<N_Vector>& v) { N_VAbs(v[0], v[3]); }, "abs");
  ExpectSame([](std::vector<N_Vector>& v) { N_VAddConst(v[3], 1.5, v[4]); }, "addconst");
  ExpectSame([](std::vector<N_Vector>& v) { N_VDiv(v[0], v[4], v[5]); }, "div");
  ExpectSame([](std::vector<N_Vector>& v) { N_VInv(v[4], v[6]); }, "inv");
  ExpectSame([](std::vector<N_Vector>& v) { N_VCompare(0.01, v[0], v[5]); }, "compare");
  ExpectSame([](std::vector<N_Vector>& v) { N_VConst(0.25, v[1]); }, "const");
  ExpectSameScalar(
      [](std::vector<N_Vector>& v) { return static_cast<double>(N_VInvTest(v[0], v[6])); },
      "invtest with zeros");
  ExpectSame([](std::vector<N_Vector>& v) { (void)N_VInvTest(v[0], v[6]); }, "invtest result");
}

TEST_F(SerialVectorOpsTest, ReductionsAndNorms) {
  ExpectSame([](std::vector<N_Vector>& v) { N_VAbs(v[1], v[1]); }, "weights");  // w >= 0
  ExpectSame([](std::vector<N_Vector>& v) { N_VCompare(0.5, v[2], v[6]); }, "mask");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VDotProd(v[0], v[2]); }, "dot");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VMaxNorm(v[0]); }, "maxnorm");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VWrmsNorm(v[0], v[1]); }, "wrms");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VWrmsNormMask(v[0], v[1], v[6]); },
                   "wrms mask");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VMin(v[0]); }, "min");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VWL2Norm(v[0], v[1]); }, "wl2");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VL1Norm(v[0]); }, "l1");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VWSqrSumLocal(v[0], v[1]); }, "wsqrsum");
  ExpectSameScalar([](std::vector<N_Vector>& v) { return N_VWSqrSumMaskLocal(v[0], v[1], v[6]); },
                   "wsqrsum mask");
}

TEST_F(SerialVectorOpsTest, FusedOperationsAsIdaCallsThem) {
  double c[8] = {1.0, -0.37, 2.5, 1e-3, -1.0, 0.5, 7.25, -0.125};
  // Up to 8 terms: the compiled code adds three per pass over z (IDA uses up to 6).
  for (int nvec = 1; nvec <= 8; ++nvec) {
    // z apart; z = X[0] with c[0] = 1 (IDA's predictor form); z = X[0] with another c[0].
    ExpectSame(
        [&](std::vector<N_Vector>& v) {
          N_Vector X[8] = {v[0], v[1], v[2], v[3], v[4], v[5], v[1], v[2]};
          N_VLinearCombination(nvec, c, X, v[6]);
        },
        "linear combination");
    ExpectSame(
        [&](std::vector<N_Vector>& v) {
          N_Vector X[8] = {v[6], v[1], v[2], v[3], v[4], v[5], v[0], v[2]};
          N_VLinearCombination(nvec, c, X, v[6]);
        },
        "linear combination into X[0]");
    double c2[8] = {0.8, -0.37, 2.5, 1e-3, -1.0, 0.5, 7.25, -0.125};
    ExpectSame(
        [&](std::vector<N_Vector>& v) {
          N_Vector X[8] = {v[5], v[1], v[2], v[3], v[4], v[0], v[6], v[2]};
          N_VLinearCombination(nvec, c2, X, v[5]);
        },
        "linear combination into X[0], scaled");
  }
  // z among X[1..]: the serial code's vector-by-vector order.
  ExpectSame(
      [&](std::vector<N_Vector>& v) {
        N_Vector X[3] = {v[0], v[1], v[2]};
        N_VLinearCombination(3, c, X, v[1]);
      },
      "linear combination into X[1]");
  double a[3] = {0.5, -1.0, 3.0};
  ExpectSame(
      [&](std::vector<N_Vector>& v) {
        N_Vector Y[3] = {v[1], v[2], v[3]}, Z[3] = {v[4], v[5], v[6]};
        N_VScaleAddMulti(3, a, v[0], Y, Z);
      },
      "scale add multi");
  ExpectSame(
      [&](std::vector<N_Vector>& v) {
        N_Vector Y[3] = {v[1], v[2], v[3]};
        N_VScaleAddMulti(3, a, v[0], Y, Y);
      },
      "scale add multi in place");
  ExpectSame(
      [&](std::vector<N_Vector>& v) {
        N_Vector Y[1] = {v[1]}, Z[1] = {v[2]};
        N_VScaleAddMulti(1, a, v[0], Y, Z);
      },
      "scale add multi, one vector");
  for (int k = 0; k < 3; ++k) {
    ExpectSameScalar(
        [&](std::vector<N_Vector>& v) {
          N_Vector Y[3] = {v[1], v[2], v[3]};
          double d[3];
          N_VDotProdMulti(3, v[0], Y, d);
          return d[k];
        },
        "dot product multi");
  }
}

TEST_F(SerialVectorOpsTest, VectorArrayOperations) {
  ExpectSame(
      [](std::vector<N_Vector>& v) {
        N_Vector X[2] = {v[0], v[1]}, Y[2] = {v[2], v[3]}, Z[2] = {v[4], v[5]};
        N_VLinearSumVectorArray(2, 0.7, X, -0.7, Y, Z);
      },
      "linear sum array");
  ExpectSame(
      [](std::vector<N_Vector>& v) {
        double c[2] = {3.0, -0.5};
        N_Vector X[2] = {v[0], v[1]}, Z[2] = {v[4], v[5]};
        N_VScaleVectorArray(2, c, X, Z);
      },
      "scale array");
  ExpectSame(
      [](std::vector<N_Vector>& v) {
        N_Vector Z[2] = {v[4], v[5]};
        N_VConstVectorArray(2, -4.0, Z);
      },
      "const array");
  ExpectSame([](std::vector<N_Vector>& v) { N_VAbs(v[2], v[2]); }, "weights");
  for (int k = 0; k < 2; ++k) {
    ExpectSameScalar(
        [&](std::vector<N_Vector>& v) {
          N_Vector X[2] = {v[0], v[1]}, W[2] = {v[2], v[2]};
          double norms[2];
          N_VWrmsNormVectorArray(2, X, W, norms);
          return norms[k];
        },
        "wrms array");
  }
}

}  // namespace
}  // namespace parasim::solver
