#include "solver/ida_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace parasim::solver {
namespace {

// The harmonic oscillator x'' = -w^2 x in residual form, with a root where x crosses zero
// downwards: closed form x = cos(w t), v = -w sin(w t).
class Oscillator : public DaeSystem {
 public:
  explicit Oscillator(double w) : w_(w) {}
  int Residual(double, const double* y, const double* yp, double* r) override {
    ++calls;
    if (fail_after > 0 && calls > fail_after) return -1;
    r[0] = yp[0] - y[1];
    r[1] = yp[1] + w_ * w_ * y[0];
    return 0;
  }
  int RootCount() const override { return roots; }
  void Roots(double, const double* y, const double*, double* g) override { g[0] = y[0]; }
  void RootDirections(int* d) const override { d[0] = -1; }

  int roots = 1;
  long calls = 0;
  long fail_after = 0;

 private:
  double w_;
};

TEST(IdaIntegratorTest, OscillatorMatchesTheClosedFormAndFindsItsZeroCrossings) {
  const double w = 2.0;
  Oscillator system(w);
  IdaSettings settings;
  settings.relative_tolerance = 1e-10;
  settings.absolute_tolerance = 1e-10;
  IdaIntegrator ida(&system, 2, settings);
  const double y0[2] = {1.0, 0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  EXPECT_NEAR(ida.yp()[1], -w * w, 1e-9);  // consistent derivatives from IDACalcIC
  // Downward zero crossings at w t = pi/2 + 2 k pi.
  std::vector<double> crossings;
  double t_out = 0;
  while (t_out < 10.0) {
    t_out += 0.25;
    while (true) {
      StatusOr<AdvanceResult> r = ida.Advance(t_out);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      if (r->outcome != AdvanceResult::Outcome::kRoot) break;
      EXPECT_EQ(r->roots_found[0], -1);
      crossings.push_back(r->t);
    }
    EXPECT_NEAR(ida.y()[0], std::cos(w * t_out), 1e-7) << t_out;
    EXPECT_NEAR(ida.y()[1], -w * std::sin(w * t_out), 1e-7) << t_out;
    // y' too, interpolated on demand at the same time.
    EXPECT_NEAR(ida.yp()[0], -w * std::sin(w * t_out), 1e-6) << t_out;
    EXPECT_NEAR(ida.yp()[1], -w * w * std::cos(w * t_out), 1e-6) << t_out;
  }
  ASSERT_EQ(crossings.size(), 3u);  // (pi/2 + 2 k pi) / w for k = 0, 1, 2 (t < 10)
  for (size_t k = 0; k < crossings.size(); ++k) {
    EXPECT_NEAR(crossings[k], (M_PI / 2 + 2 * M_PI * k) / w, 1e-8);
  }
  EXPECT_GT(ida.stats().steps, 10);
}

// restart_step_s: IDA's first step after a Restart is the one given (its own estimate, from
// ||h y'||, is far smaller) if the error test accepts it, and a quarter of it at a time until it
// does; either way the solution keeps to the closed form, and the doubling from a tiny first
// step is spared. At order 1 the local error is about h^2 / 2 |x''| = 2 h^2 (|x''| <= w^2 = 4),
// against a tolerance of 1e-8 |x| + 1e-8: 2e-5 s passes, 1e-3 s does not.
TEST(IdaIntegratorTest, TheRestartStepIsTheFirstStepIfTheErrorTestAcceptsIt) {
  const double w = 2.0;
  const double given_s[3] = {0, 2e-5, 1e-3};
  long steps[3] = {0, 0, 0}, error_test_failures[3] = {0, 0, 0};
  double first_step_s[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    Oscillator system(w);
    system.roots = 0;
    IdaSettings settings;
    settings.relative_tolerance = 1e-8;
    settings.absolute_tolerance = 1e-8;
    settings.restart_step_s = given_s[k];
    IdaIntegrator ida(&system, 2, settings);
    ida.SetStepObserver([&, k](const IdaIntegrator& i) {
      StepDiagnostics d;
      i.LastStep(&d);
      if (first_step_s[k] == 0) first_step_s[k] = d.h_s;
    });
    // Restarted at t0 = 1 on the closed form, as after an event.
    const double t0 = 1.0;
    const double y0[2] = {std::cos(w * t0), -w * std::sin(w * t0)};
    ASSERT_TRUE(ida.Restart(t0, y0, nullptr, 0.1).ok());
    for (double t_out = t0 + 0.05; t_out < t0 + 2.0; t_out += 0.05) {
      StatusOr<AdvanceResult> r = ida.Advance(t_out);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      EXPECT_NEAR(ida.y()[0], std::cos(w * t_out), 1e-6) << given_s[k] << " " << t_out;
      EXPECT_NEAR(ida.y()[1], -w * std::sin(w * t_out), 2e-6) << given_s[k] << " " << t_out;
    }
    steps[k] = ida.stats().steps;
    error_test_failures[k] = ida.stats().error_test_failures;
  }
  EXPECT_LT(first_step_s[0], 2e-6) << "IDA's own estimate";
  EXPECT_DOUBLE_EQ(first_step_s[1], 2e-5);
  EXPECT_LT(steps[1], steps[0]);
  EXPECT_LE(error_test_failures[1], error_test_failures[0]);
  EXPECT_LT(first_step_s[2], 1e-4) << "too long a first step is cut";
  EXPECT_GE(error_test_failures[2], 1);
}

// x' = 1 from x(0) = 0 (so x = t) with root functions of x chosen by the test: the roots are
// known exactly, and IDA's steps grow large on this trivial solution, so that several roots and
// stop times fall inside one step.
class Clock : public DaeSystem {
 public:
  int Residual(double, const double*, const double* yp, double* r) override {
    r[0] = yp[0] - 1.0;
    return 0;
  }
  int RootCount() const override { return static_cast<int>(crossings.size()); }
  void Roots(double, const double* y, const double*, double* g) override {
    ++root_calls;
    for (size_t i = 0; i < crossings.size(); ++i) g[i] = y[0] - crossings[i];
  }
  void RootDirections(int* d) const override {
    for (size_t i = 0; i < directions.size(); ++i) d[i] = directions[i];
  }
  std::vector<double> crossings;  // root i where x = crossings[i]
  std::vector<int> directions;
  long root_calls = 0;
};

// Several roots inside one step, each delivered in order at its own time with its own flag
// (continuing without a restart), a crossing against a root's direction ignored, and a stop time
// after them in the same step delivered last.
TEST(IdaIntegratorTest, RootsInsideOneStepAreDeliveredInOrderBeforeTheStopTime) {
  Clock system;
  system.crossings = {0.8, 0.45, 0.5, 0.6};
  system.directions = {0, 1, -1, 0};  // the third increases: not a root in its direction
  IdaIntegrator ida(&system, 1, IdaSettings{});
  std::vector<double> step_ends;
  ida.SetStepObserver([&step_ends](const IdaIntegrator& integrator) {
    StepDiagnostics d;
    integrator.LastStep(&d);
    step_ends.push_back(d.t_s);
  });
  const double y0[1] = {0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 1.0).ok());
  ASSERT_TRUE(ida.SetStopTime(0.7).ok());
  std::vector<std::pair<double, std::vector<int>>> roots;
  StatusOr<AdvanceResult> r = ida.Advance(10.0);
  while (r.ok() && r->outcome == AdvanceResult::Outcome::kRoot) {
    roots.emplace_back(r->t, r->roots_found);
    EXPECT_NEAR(ida.y()[0], r->t, 1e-12);  // the solution at the root
    r = ida.Advance(10.0);
  }
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->outcome, AdvanceResult::Outcome::kReachedStop);
  EXPECT_DOUBLE_EQ(r->t, 0.7);
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_NEAR(roots[0].first, 0.45, 1e-12);
  EXPECT_EQ(roots[0].second, (std::vector<int>{0, 1, 0, 0}));
  EXPECT_NEAR(roots[1].first, 0.6, 1e-12);
  EXPECT_EQ(roots[1].second, (std::vector<int>{0, 0, 0, 1}));
  // The root is reported where the function has crossed: at its time or just after.
  EXPECT_GE(roots[0].first, 0.45 - 1e-15);
  // The premise: both roots and the stop time in the last of IDA's steps so far.
  ASSERT_GE(step_ends.size(), 2u);
  EXPECT_DOUBLE_EQ(step_ends.back(), 0.7);
  EXPECT_LT(step_ends[step_ends.size() - 2], 0.45) << step_ends[step_ends.size() - 2];
  // On to the last root, past the stop time.
  ida.ClearStopTime();
  r = ida.Advance(10.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, AdvanceResult::Outcome::kRoot);
  EXPECT_NEAR(r->t, 0.8, 1e-12);
  EXPECT_EQ(r->roots_found, (std::vector<int>{1, 0, 0, 0}));
  // Once per step and a few times per root located: far fewer evaluations than steps times
  // functions would suggest, and the counter says how many.
  EXPECT_EQ(ida.stats().root_evals, system.root_calls);
}

// A root function that is exactly zero at a restart is not a root there: it is watched from
// where it has moved away, and its next crossing is found.
TEST(IdaIntegratorTest, RootFunctionZeroAtTheRestartIsWatchedOnceItHasMoved) {
  Clock system;
  system.crossings = {0.0, 0.4};
  system.directions = {0, 0};
  IdaIntegrator ida(&system, 1, IdaSettings{});
  const double y0[1] = {0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 1.0).ok());
  StatusOr<AdvanceResult> r = ida.Advance(1.0);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->outcome, AdvanceResult::Outcome::kRoot);
  EXPECT_NEAR(r->t, 0.4, 1e-12);
  EXPECT_EQ(r->roots_found, (std::vector<int>{0, 1}));
  // Restarted on the second root's zero, and the first function moved back through zero by
  // changing what it watches: x = 0.9 is a crossing for both now.
  system.crossings = {0.9, 0.4};
  const double y1[1] = {ida.y()[0]};
  ASSERT_TRUE(ida.Restart(r->t, y1, nullptr, 1.0).ok());
  r = ida.Advance(2.0);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->outcome, AdvanceResult::Outcome::kRoot);
  EXPECT_NEAR(r->t, 0.9, 1e-12);
  EXPECT_EQ(r->roots_found, (std::vector<int>{1, 0}));
  r = ida.Advance(2.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, AdvanceResult::Outcome::kReachedTarget);
  EXPECT_NEAR(ida.y()[0], 2.0, 1e-12);
}

TEST(IdaIntegratorTest, StopsExactlyAtTheStopTimeAndRestartsThere) {
  Oscillator system(1.0);
  system.roots = 0;
  IdaIntegrator ida(&system, 2, IdaSettings{});
  const double y0[2] = {1.0, 0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  ASSERT_TRUE(ida.SetStopTime(0.7).ok());
  StatusOr<AdvanceResult> r = ida.Advance(5.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, AdvanceResult::Outcome::kReachedStop);
  EXPECT_DOUBLE_EQ(r->t, 0.7);
  // Restart with a kick (a discontinuity), then continue: the new solution is the shifted one.
  const double y1[2] = {ida.y()[0], ida.y()[1] + 1.0};
  ASSERT_TRUE(ida.Restart(0.7, y1, nullptr, 0.8).ok());
  ida.ClearStopTime();
  ASSERT_TRUE(ida.Advance(2.0).ok());
  const double x = y1[0] * std::cos(1.3) + y1[1] * std::sin(1.3);
  EXPECT_NEAR(ida.y()[0], x, 1e-5);
  EXPECT_EQ(ida.stats().restarts, 2);
}

// IDA's steps run ahead of the delivered time; a stop time set inside the last step (behind
// IDA's own time) is still honoured exactly, and the samples before it are unaffected.
TEST(IdaIntegratorTest, StopTimeInsideTheLastStepIsStillExact) {
  Oscillator system(1.0);
  system.roots = 0;
  IdaSettings settings;
  settings.relative_tolerance = 1e-9;
  settings.absolute_tolerance = 1e-9;
  IdaIntegrator ida(&system, 2, settings);
  const double y0[2] = {1.0, 0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  ASSERT_TRUE(ida.Advance(1.0).ok());
  const long calls_at_1 = system.calls;
  // Targets just after 1.0 are inside the step that reached past it: no residual evaluations.
  ASSERT_TRUE(ida.Advance(1.0 + 1e-6).ok());
  EXPECT_EQ(system.calls, calls_at_1);
  EXPECT_NEAR(ida.y()[0], std::cos(1.0 + 1e-6), 1e-7);
  ASSERT_TRUE(ida.SetStopTime(1.0 + 2e-6).ok());
  StatusOr<AdvanceResult> r = ida.Advance(2.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, AdvanceResult::Outcome::kReachedStop);
  EXPECT_DOUBLE_EQ(r->t, 1.0 + 2e-6);
  EXPECT_NEAR(ida.y()[0], std::cos(1.0 + 2e-6), 1e-7);
  EXPECT_NEAR(ida.y()[1], -std::sin(1.0 + 2e-6), 1e-7);
  // A stop time in the past is refused, and a target in the past too.
  EXPECT_EQ(ida.SetStopTime(0.5).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ida.Advance(0.5).status().code(), StatusCode::kInvalidArgument);
  ida.ClearStopTime();
  ASSERT_TRUE(ida.Advance(3.0).ok());
  EXPECT_NEAR(ida.y()[0], std::cos(3.0), 1e-6);
}

TEST(IdaIntegratorTest, ResidualFailureIsAStatusNotACrash) {
  Oscillator system(1.0);
  IdaIntegrator ida(&system, 2, IdaSettings{});
  const double y0[2] = {1.0, 0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  system.fail_after = system.calls + 5;
  StatusOr<AdvanceResult> r = ida.Advance(10.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInternal);
  EXPECT_NE(r.status().message().find("integration failed at t ="), std::string::npos)
      << r.status().message();
}

// IDA runs in its one-step mode, where its own step limit counts one step per call: the
// adapter bounds the steps of one Advance, so a collapsed step size ends it with a status.
TEST(IdaIntegratorTest, TooManyStepsInOneAdvanceIsAStatusNamingTheProgress) {
  Oscillator system(1000.0);  // a period of 6.3 ms: far more than 50 steps to t = 10 s
  system.roots = 0;
  IdaSettings settings;
  settings.max_num_steps = 50;
  IdaIntegrator ida(&system, 2, settings);
  const double y0[2] = {1.0, 0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  StatusOr<AdvanceResult> r = ida.Advance(10.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  for (const char* fragment :
       {"the step size collapsed: 50 steps took the solution only from t = 0 s", "short of 10 s",
        "last step"}) {
    EXPECT_NE(r.status().message().find(fragment), std::string::npos) << r.status().message();
  }
  EXPECT_LT(ida.t(), 10.0);
}

TEST(IdaIntegratorTest, AfterAFailureTheSolutionAtTheLastTimeRemains) {
  Oscillator system(1.0);
  system.roots = 0;
  IdaIntegrator ida(&system, 2, IdaSettings{});
  const double y0[2] = {1.0, 0.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  ASSERT_TRUE(ida.Advance(0.5).ok());
  system.fail_after = system.calls;  // every further residual fails
  ASSERT_FALSE(ida.Advance(10.0).ok());
  EXPECT_DOUBLE_EQ(ida.t(), 0.5);
  EXPECT_NEAR(ida.y()[0], std::cos(0.5), 1e-5);
  EXPECT_NEAR(ida.y()[1], -std::sin(0.5), 1e-5);
  // y' at 0.5 was not asked for before the failure: not available any more, and says so.
  EXPECT_TRUE(std::isnan(ida.yp()[0]) || std::abs(ida.yp()[0] + std::sin(0.5)) < 1e-5);
}

// The oscillator in components 0 and 2, a decaying component 1 (y1' = -y1) between them, and
// component 3 frozen (r = y'); component 1 too while `freeze_middle`. The roots see the whole y.
class OscillatorWithFrozenParts : public DaeSystem {
 public:
  int Residual(double, const double* y, const double* yp, double* r) override {
    r[0] = yp[0] - y[2];
    r[1] = freeze_middle ? yp[1] : yp[1] + y[1];
    r[2] = yp[2] + 4.0 * y[0];
    r[3] = yp[3];
    return 0;
  }
  int RootCount() const override { return 1; }
  void Roots(double, const double* y, const double*, double* g) override {
    g[0] = y[0];
    seen_frozen = y[3];
  }
  void RootDirections(int* d) const override { d[0] = -1; }
  void FrozenComponents(bool* frozen) const override {
    frozen[3] = true;
    frozen[1] = freeze_middle;
  }

  bool freeze_middle = true;
  double seen_frozen = 0;
};

class IdaIntegratorSolverTest : public ::testing::TestWithParam<DenseLinearSolver> {
 protected:
  // rtol = atol = tolerance, with the dense solver of the test's parameter.
  static IdaSettings Settings(double tolerance) {
    IdaSettings settings;
    settings.relative_tolerance = tolerance;
    settings.absolute_tolerance = tolerance;
    settings.linear_solver = GetParam();
    return settings;
  }
};

TEST_P(IdaIntegratorSolverTest, FrozenComponentsAreHeldAndLeftOutOfTheSolver) {
  OscillatorWithFrozenParts system;
  const IdaSettings settings = Settings(1e-10);
  IdaIntegrator ida(&system, 4, settings);
  const double y0[4] = {1.0, 5.0, 0.0, 7.0};
  ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.1).ok());
  double crossing = -1;
  for (double t_out = 0.25; t_out <= 1.0; t_out += 0.25) {
    StatusOr<AdvanceResult> r = ida.Advance(t_out);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (r->outcome == AdvanceResult::Outcome::kRoot) {
      crossing = r->t;
      r = ida.Advance(t_out);
      ASSERT_TRUE(r.ok());
    }
    EXPECT_NEAR(ida.y()[0], std::cos(2.0 * t_out), 1e-7) << t_out;
    EXPECT_NEAR(ida.y()[2], -2.0 * std::sin(2.0 * t_out), 1e-7) << t_out;
    EXPECT_EQ(ida.y()[1], 5.0);
    EXPECT_EQ(ida.y()[3], 7.0);
    EXPECT_EQ(ida.yp()[3], 0.0);
  }
  EXPECT_NEAR(crossing, M_PI / 4, 1e-8);
  EXPECT_EQ(system.seen_frozen, 7.0);

  // Unfreezing component 1 at a restart: it now decays from where it was held.
  system.freeze_middle = false;
  const double t0 = ida.t();
  std::vector<double> y(ida.y(), ida.y() + 4);
  ASSERT_TRUE(ida.Restart(t0, y.data(), nullptr, t0 + 0.1).ok());
  EXPECT_NEAR(ida.yp()[1], -5.0, 1e-8);
  ASSERT_TRUE(ida.Advance(t0 + 1.0).ok());
  EXPECT_NEAR(ida.y()[1], 5.0 * std::exp(-1.0), 1e-7);
  EXPECT_NEAR(ida.y()[0], std::cos(2.0 * (t0 + 1.0)), 1e-7);
  EXPECT_EQ(ida.y()[3], 7.0);
}

// A slow oscillator x'' = -x (components 0 and 2, closed form x = cos t), a frozen component 1
// between them, and a quasi-static component 3 that follows a faster forcing through a stiff
// relaxation, eps z' + z = cos(5 t): after its start, z = (cos 5t + 5 eps sin 5t) / (1 + 25 eps^2),
// within 5 eps of cos 5t. Tested, z sets the step size; excluded, the oscillator does.
class OscillatorWithQuasiStaticPart : public DaeSystem {
 public:
  static constexpr double kEps = 1e-6;
  int Residual(double t, const double* y, const double* yp, double* r) override {
    r[0] = yp[0] - y[2];
    r[1] = yp[1];
    r[2] = yp[2] + y[0];
    r[3] = kEps * yp[3] + y[3] - std::cos(5.0 * t);
    return 0;
  }
  int RootCount() const override { return 0; }
  void Roots(double, const double*, const double*, double*) override {}
  void RootDirections(int*) const override {}
  void FrozenComponents(bool* frozen) const override { frozen[1] = true; }
  void ExcludedFromErrorTest(bool* excluded) const override { excluded[3] = exclude; }

  bool exclude = true;
};

TEST_P(IdaIntegratorSolverTest, ComponentsExcludedFromTheErrorTestDoNotSetTheStep) {
  auto run = [](bool exclude, IdaStats* stats) {
    OscillatorWithQuasiStaticPart system;
    system.exclude = exclude;
    const IdaSettings settings = Settings(1e-8);
    IdaIntegrator ida(&system, 4, settings);
    const double z0 = 1.0 / (1.0 + 25 * OscillatorWithQuasiStaticPart::kEps *
                                       OscillatorWithQuasiStaticPart::kEps);
    const double y0[4] = {1.0, 3.0, 0.0, z0};
    ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.01).ok());
    // Consistent derivatives for every component, the excluded one too: z'(0) = (1 - z0) / eps,
    // to IDACalcIC's Newton tolerance.
    const double zp0 = (1.0 - z0) / OscillatorWithQuasiStaticPart::kEps;
    EXPECT_NEAR(ida.yp()[3], zp0, 1e-2 * zp0);
    for (double t_out = 0.1; t_out <= 10.0 + 1e-9; t_out += 0.1) {
      StatusOr<AdvanceResult> r = ida.Advance(t_out);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      EXPECT_NEAR(ida.y()[0], std::cos(t_out), 1e-6) << t_out;
      EXPECT_NEAR(ida.y()[2], -std::sin(t_out), 1e-6) << t_out;
      EXPECT_EQ(ida.y()[1], 3.0);
      // Still solved at every step, and its interpolation on the larger steps is still close.
      EXPECT_NEAR(ida.y()[3], std::cos(5.0 * t_out), exclude ? 1e-3 : 1e-5) << t_out;
    }
    *stats = ida.stats();
  };
  IdaStats tested, excluded;
  run(false, &tested);
  run(true, &excluded);
  // The quasi-static component's faster forcing needs several times the steps of the slow
  // oscillator: 5x the frequency at order up to 5.
  EXPECT_LT(2 * excluded.steps, tested.steps)
      << "tested " << tested.steps << ", excluded " << excluded.steps;
}

TEST_P(IdaIntegratorSolverTest, ErrorTestExclusionsFollowTheRestarts) {
  OscillatorWithQuasiStaticPart system;
  const IdaSettings settings = Settings(1e-8);
  IdaIntegrator ida(&system, 4, settings);
  const double y0[4] = {1.0, 3.0, 0.0, 1.0};
  long steps_excluded = 0, steps_tested = 0;
  for (int k = 0; k < 4; ++k) {
    // Alternately excluded and tested, over 2 s each; the consistent start recomputed each time.
    system.exclude = k % 2 == 0;
    const double t0 = 2.0 * k;
    std::vector<double> y(y0, y0 + 4);
    if (k > 0) y.assign(ida.y(), ida.y() + 4);
    ASSERT_TRUE(ida.Restart(t0, y.data(), nullptr, t0 + 0.01).ok());
    const long before = ida.stats().steps;
    ASSERT_TRUE(ida.Advance(t0 + 2.0).ok());
    EXPECT_NEAR(ida.y()[0], std::cos(t0 + 2.0), 1e-6);
    (system.exclude ? steps_excluded : steps_tested) += ida.stats().steps - before;
  }
  EXPECT_LT(2 * steps_excluded, steps_tested)
      << "tested " << steps_tested << ", excluded " << steps_excluded;
}

// A nonlinear system (a damped pendulum with a drag term, components 0-1, and a decaying
// component 3 coupled to it) with component 2 frozen, whose iteration matrix the integrator forms
// itself from ColumnResidual while `columns`: it must be IDA's own difference-quotient matrix to
// the last bit, so that the whole run is. `skew` makes ColumnResidual differ from Residual by a
// part in 1e12, which the comparison must see.
class PendulumWithColumns : public DaeSystem {
 public:
  int Residual(double, const double* y, const double* yp, double* r) override {
    ++residual_calls;
    r[0] = yp[0] - y[1];
    r[1] = yp[1] + 9.81 * std::sin(y[0]) + 0.3 * y[1] * std::abs(y[1]);
    r[2] = yp[2];
    r[3] = yp[3] + 2.0 * y[3] - std::cos(y[0]);
    return 0;
  }
  int RootCount() const override { return 0; }
  void Roots(double, const double*, const double*, double*) override {}
  void RootDirections(int*) const override {}
  void FrozenComponents(bool* frozen) const override { frozen[2] = freeze; }
  bool HasColumnResiduals() const override { return columns; }
  void BeginColumns(double, const double* y, const double* yp) override {
    ++begins;
    // The whole state: the frozen component at its value, y' = 0 there.
    EXPECT_EQ(y[2], 3.0);
    if (freeze) {
      EXPECT_EQ(yp[2], 0.0);
    }
    base_y0 = y[0];
  }
  int ColumnResidual(double t, const double* y, const double* yp, int j, double* r) override {
    ++column_calls;
    if (freeze) {
      EXPECT_NE(j, 2) << "a frozen component has no column";
    }
    // Only component j differs from BeginColumns' point.
    if (j != 0) {
      EXPECT_EQ(y[0], base_y0);
    }
    const int flag = Residual(t, y, yp, r);
    if (skew) r[1] *= 1.0 + 1e-12;
    return flag;
  }

  bool columns = true;
  bool freeze = true;  // component 2 frozen (IDA integrates 0, 1, 3) or integrated (r = y')
  bool skew = false;
  long begins = 0;
  long column_calls = 0;
  long residual_calls = 0;  ///< every evaluation, the columns' included
  double base_y0 = 0;
};

std::vector<double> RunPendulum(PendulumWithColumns* system, const IdaSettings& settings,
                                IdaStats* stats) {
  IdaIntegrator ida(system, 4, settings);
  const double y0[4] = {2.5, 0.0, 3.0, 0.0};
  EXPECT_TRUE(ida.Restart(0.0, y0, nullptr, 0.01).ok());
  std::vector<double> history;
  for (int k = 1; k <= 100; ++k) {
    EXPECT_TRUE(ida.Advance(0.05 * k).ok());
    history.insert(history.end(), ida.y(), ida.y() + 4);
  }
  *stats = ida.stats();
  return history;
}

TEST_P(IdaIntegratorSolverTest, MatrixFromColumnResidualsIsIdasOwnToTheLastBit) {
  for (bool freeze : {true, false}) {
    SCOPED_TRACE(freeze ? "component 2 frozen" : "nothing frozen");
    const IdaSettings settings = Settings(1e-8);
    PendulumWithColumns own, ida_dq;
    own.freeze = ida_dq.freeze = freeze;
    ida_dq.columns = false;
    IdaStats own_stats, ida_stats;
    const std::vector<double> a = RunPendulum(&own, settings, &own_stats);
    const std::vector<double> b = RunPendulum(&ida_dq, settings, &ida_stats);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "output " << i / 4;
    EXPECT_EQ(own_stats.steps, ida_stats.steps);
    EXPECT_EQ(own_stats.jacobian_evals, ida_stats.jacobian_evals);
    // The columns' residuals are counted as IDA counts its own difference quotients'.
    EXPECT_EQ(own_stats.residual_evals, ida_stats.residual_evals);
    EXPECT_GT(own_stats.jacobian_evals, 3);
    EXPECT_EQ(own.begins, own_stats.jacobian_evals);
    EXPECT_EQ(own.column_calls, (freeze ? 3 : 4) * own_stats.jacobian_evals);  // live components
    EXPECT_EQ(ida_dq.column_calls, 0);

    // A column residual off by a part in 1e12 changes the run: the comparison above can fail.
    PendulumWithColumns skewed;
    skewed.freeze = freeze;
    skewed.skew = true;
    IdaStats skewed_stats;
    const std::vector<double> c = RunPendulum(&skewed, settings, &skewed_stats);
    bool any_difference = false;
    for (size_t i = 0; i < a.size(); ++i) any_difference = any_difference || a[i] != c[i];
    EXPECT_TRUE(any_difference);
  }
}

// The counters against the system's own count of its evaluations, over restarts (IDA's counters
// restart with each): every residual is counted, those of the Jacobians apart, and each Newton
// iteration of a step costs one residual.
TEST_P(IdaIntegratorSolverTest, CountersMatchTheSystemsEvaluations) {
  for (bool columns : {true, false}) {
    SCOPED_TRACE(columns ? "column residuals" : "IDA's difference quotients");
    PendulumWithColumns system;
    system.columns = columns;
    IdaIntegrator ida(&system, 4, Settings(1e-8));
    const double y0[4] = {2.5, 0.0, 3.0, 0.0};
    ASSERT_TRUE(ida.Restart(0.0, y0, nullptr, 0.01).ok());
    long ic_residuals = 0;  // those of the consistent initial conditions, not Newton's of a step
    ic_residuals += system.residual_calls;
    for (int k = 1; k <= 100; ++k) {
      ASSERT_TRUE(ida.Advance(0.05 * k).ok());
      if (k == 40 || k == 70) {
        const long before = system.residual_calls;
        ASSERT_TRUE(ida.Restart(ida.t(), ida.y(), ida.yp(), ida.t() + 0.01).ok());
        ic_residuals += system.residual_calls - before;
      }
    }
    const IdaStats stats = ida.stats();
    EXPECT_EQ(stats.restarts, 3);
    EXPECT_EQ(stats.residual_evals, system.residual_calls);
    EXPECT_GT(stats.jacobian_evals, 3);
    EXPECT_EQ(stats.jacobian_residual_evals, 3 * stats.jacobian_evals);  // 3 live components
    if (columns) {
      EXPECT_EQ(stats.jacobian_residual_evals, system.column_calls);
    }
    EXPECT_GE(stats.nonlinear_iterations, stats.steps);
    // IDACalcIC forms Jacobians too: its residuals are the rest, the Newton iterations' and the
    // Jacobians' of the steps apart.
    EXPECT_GT(stats.nonlinear_iterations, 0);
    EXPECT_LE(stats.nonlinear_iterations + stats.jacobian_residual_evals, stats.residual_evals);
    EXPECT_GE(stats.nonlinear_iterations + stats.jacobian_residual_evals + ic_residuals,
              stats.residual_evals);
    EXPECT_GE(stats.linear_setups, stats.jacobian_evals);
  }
}

INSTANTIATE_TEST_SUITE_P(BothDenseSolvers, IdaIntegratorSolverTest,
                         ::testing::Values(DenseLinearSolver::kSundials,
                                           DenseLinearSolver::kGaussJordan));

}  // namespace
}  // namespace parasim::solver
