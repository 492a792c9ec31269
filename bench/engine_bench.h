// What the engine benchmarks (sm1_bench.cc, sm2_bench.cc) share: the reference mission, the
// whole-mission benchmark, the summary and the memory figures (bench/README.md explains them).
// Each program adds its model's residual benchmark and calls EngineBenchMain.
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mission/mission.h"
#include "sim/descent_model.h"
#include "solver/ida_integrator.h"

namespace parasim::bench {

struct EngineSpec {
  sim::ModelKind model = sim::ModelKind::kSm1;
  const char* label = "SM1";             ///< in the summary's title
  double target_simulated_per_wall = 0;  ///< simulated s per wall s on one core
};

inline constexpr double kOutputInterval_s = 0.01;  ///< 100 Hz samples

std::string ArdMissionPath();
/// The mission, loaded once (EngineBenchMain loads it first, so a bad file is reported before
/// any run).
const std::shared_ptr<const mission::Mission>& ArdMission();

using Clock = std::chrono::steady_clock;
double Seconds(Clock::duration d);
/// CPU time of the calling thread: on a shared machine it is the steadier measure of the work.
double ThreadCpuSeconds();

// What the runs measured, for the summary main prints after the table (negative: not run).
struct Figures {
  double residual_ns = -1;
  double simulated_s = -1;
  double wall_s = -1;
  double cpu_s = -1;
  solver::IdaStats stats;
  double riser_switches = 0;
  double samples = 0;
};

/// The figures of this process's runs (the residual benchmark sets residual_ns).
Figures& RecordedFigures();

/// Times one residual evaluation: calls evaluate() (which writes r) in the benchmark loop, then
/// checks r is finite and records the mean time per evaluation in RecordedFigures(). A template,
/// so the loop body is the evaluation itself (no indirect call inside the timing).
template <typename Evaluate>
void TimeResidual(benchmark::State& state, Evaluate&& evaluate, const std::vector<double>& r) {
  const Clock::time_point start = Clock::now();
  for (auto _ : state) {
    evaluate();
    benchmark::DoNotOptimize(r.data());
    benchmark::ClobberMemory();
  }
  const double elapsed_s = Seconds(Clock::now() - start);
  for (double v : r) {
    if (!std::isfinite(v)) {
      state.SkipWithError("non-finite residual");
      return;
    }
  }
  state.counters["evals/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  RecordedFigures().residual_ns = 1e9 * elapsed_s / static_cast<double>(state.iterations());
}

/// The whole ARD mission with spec.model, mortar fire to the ground, 100 Hz samples collected
/// into memory: the body of BM_ArdMissionSm1/Sm2, counters and label included.
void RunArdMission(benchmark::State& state, const EngineSpec& spec);

/// Runs the registered benchmarks, then prints the summary and the memory figures.
int EngineBenchMain(int argc, char** argv, const EngineSpec& spec);

}  // namespace parasim::bench
