#include "engine_bench.h"

#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <vector>

#include "mission/mission_loader.h"
#include "sim/simulation.h"

#ifndef PARASIM_SOURCE_DIR
#error "PARASIM_SOURCE_DIR must name the source tree (see bench/CMakeLists.txt)"
#endif

namespace parasim::bench {

std::string ArdMissionPath() {
  return std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml";
}

/// The mission, loaded once (main loads it first, so a bad file is reported before any run).
const std::shared_ptr<const mission::Mission>& ArdMission() {
  static const std::shared_ptr<const mission::Mission> ard =
      std::make_shared<const mission::Mission>(mission::LoadMission(ArdMissionPath()));
  return ard;
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// CPU time of the calling thread: on a shared machine it is the steadier measure of the work.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Figures& RecordedFigures() {
  static Figures figures;
  return figures;
}

namespace {

/// A "Vm...:  1234 kB" line of /proc/self/status, in kB (-1 if absent).
long ProcStatusKb(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.compare(0, key.size(), key) == 0 && line.size() > key.size() &&
        line[key.size()] == ':') {
      return std::stol(line.substr(key.size() + 1));
    }
  }
  return -1;
}

/// Bytes handed out by malloc (arena and mmapped blocks).
double HeapInUseBytes() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd);
#else
  return -1;
#endif
}

void PrintSummary(const EngineSpec& spec) {
  const Figures& figures = RecordedFigures();
  std::printf("\nFigures (%s, %s)\n", spec.label, ArdMissionPath().c_str());
  if (figures.residual_ns >= 0) {
    std::printf("  one residual evaluation             %10.0f ns\n", figures.residual_ns);
  }
  if (figures.wall_s > 0) {
    const solver::IdaStats& st = figures.stats;
    const double steps = static_cast<double>(st.steps);
    const double rate = figures.simulated_s / figures.wall_s;
    std::printf(
        "  ARD mission, mortar fire to ground  %10.2f simulated s in %.3f s wall"
        " (%.3f s CPU)\n",
        figures.simulated_s, figures.wall_s, figures.cpu_s);
    std::printf("  simulated s per wall s              %10.0f   (per CPU s: %.0f)\n", rate,
                figures.simulated_s / figures.cpu_s);
    if (rate >= spec.target_simulated_per_wall) {
      std::printf("  target >= %.0f simulated s per wall s on one core: met\n",
                  spec.target_simulated_per_wall);
    } else {
      std::printf(
          "  target >= %.0f simulated s per wall s on one core: MISSED by a factor %.1f"
          " (the run would have to take %.1f ms)\n",
          spec.target_simulated_per_wall, spec.target_simulated_per_wall / rate,
          1e3 * figures.simulated_s / spec.target_simulated_per_wall);
    }
    std::printf(
        "  IDA steps                           %10ld   (%.2f us wall per step, %.1f steps"
        " per simulated s)\n",
        st.steps, 1e6 * figures.wall_s / steps, steps / figures.simulated_s);
    std::printf("  residual evaluations                %10ld   (%.2f per step", st.residual_evals,
                static_cast<double>(st.residual_evals) / steps);
    if (figures.residual_ns >= 0) {
      std::printf("; at the cost above, %.0f %% of the wall time",
                  100 * static_cast<double>(st.residual_evals) * figures.residual_ns * 1e-9 /
                      figures.wall_s);
    }
    std::printf(")\n");
    std::printf("    of which for the Jacobians        %10ld   (%.1f %%)\n",
                st.jacobian_residual_evals,
                100 * static_cast<double>(st.jacobian_residual_evals) /
                    static_cast<double>(std::max(st.residual_evals, 1L)));
    std::printf("  Newton iterations (linear solves)   %10ld   (%.2f per step)\n",
                st.nonlinear_iterations, static_cast<double>(st.nonlinear_iterations) / steps);
    std::printf("  Jacobian evaluations                %10ld   (%ld matrix set-ups)\n",
                st.jacobian_evals, st.linear_setups);
    std::printf("  error-test / Newton failures        %10ld / %ld\n", st.error_test_failures,
                st.nonlinear_failures);
    std::printf("  root-function evaluations           %10ld\n", st.root_evals);
    std::printf("  restarts                            %10ld\n", st.restarts);
    std::printf("  riser slack/taut switches           %10.0f\n", figures.riser_switches);
    std::printf("  samples (100 Hz)                    %10.0f\n", figures.samples);
  }
  std::printf("  peak resident set (VmHWM)           %10.1f MiB\n",
              static_cast<double>(ProcStatusKb("VmHWM")) / 1024);

  // One Simulation: the growth of the resident set and of malloc's bytes in use over 100
  // initialized simulations of the shared mission, divided by 100. malloc_trim first hands
  // freed pages back, so that new simulations do not hide in memory the runs left behind.
  constexpr int kCount = 100;
  sim::SimulationOptions options;
  options.output_interval_s = kOutputInterval_s;
  options.model = spec.model;
  malloc_trim(0);
  const long rss_before_kb = ProcStatusKb("VmRSS");
  const double heap_before = HeapInUseBytes();
  std::vector<std::unique_ptr<sim::Simulation>> simulations;
  for (int i = 0; i < kCount; ++i) {
    simulations.push_back(std::make_unique<sim::Simulation>(ArdMission(), options));
    if (const parasim::Status s = simulations.back()->Initialize(); !s.ok()) {
      std::printf("  one Simulation: initialization failed: %s\n", s.ToString().c_str());
      return;
    }
  }
  const long rss_after_kb = ProcStatusKb("VmRSS");
  const double heap_after = HeapInUseBytes();
  std::printf("  one initialized Simulation          %10.1f KiB resident (RSS growth / %d)",
              static_cast<double>(rss_after_kb - rss_before_kb) / kCount, kCount);
  if (heap_before >= 0) {
    std::printf(", %.1f KiB of heap", (heap_after - heap_before) / 1024 / kCount);
  }
  std::printf("\n");
}

}  // namespace

struct CompactSample {  // what the callback keeps of each sample
  double time_s;
  double altitude_m;
  double airspeed_m_s;
  double load_factor_g;
  double riser_force_N;
};

void RunArdMission(benchmark::State& state, const EngineSpec& spec) {
  sim::SimulationOptions options;
  options.output_interval_s = kOutputInterval_s;
  options.model = spec.model;
  std::vector<CompactSample> history;
  history.reserve(1 << 17);  // 1310 s at 100 Hz; ARD needs about 790 s (SM1) or 805 s (SM2)

  double simulated_s = 0, wall_s = 0, cpu_s = 0, riser_switches = 0, samples = 0;
  solver::IdaStats totals;
  std::string finish;
  for (auto _ : state) {
    history.clear();
    const Clock::time_point start = Clock::now();
    const double cpu_start = ThreadCpuSeconds();
    sim::Simulation simulation(ArdMission(), options);
    const parasim::Status status = simulation.Run([&history](const sim::Sample& s) {
      double riser_N = 0;
      for (const sim::ParachuteSample& p : s.parachutes) riser_N += p.riser_force_N;
      history.push_back({s.time_s, s.altitude_m, s.airspeed_m_s, s.load_factor_g, riser_N});
    });
    const double wall = Seconds(Clock::now() - start);
    const double cpu = ThreadCpuSeconds() - cpu_start;
    if (!status.ok()) {
      state.SkipWithError(("simulation failed: " + status.ToString()).c_str());
      return;
    }
    benchmark::DoNotOptimize(history.data());
    simulated_s += simulation.current().time_s;
    wall_s += wall;
    cpu_s += cpu;
    const solver::IdaStats st = simulation.solver_stats();
    totals.steps += st.steps;
    totals.residual_evals += st.residual_evals;
    totals.jacobian_evals += st.jacobian_evals;
    totals.jacobian_residual_evals += st.jacobian_residual_evals;
    totals.nonlinear_iterations += st.nonlinear_iterations;
    totals.linear_setups += st.linear_setups;
    totals.error_test_failures += st.error_test_failures;
    totals.nonlinear_failures += st.nonlinear_failures;
    totals.restarts += st.restarts;
    totals.root_evals += st.root_evals;
    riser_switches += static_cast<double>(simulation.riser_switches());
    samples += static_cast<double>(history.size());
    finish = simulation.finish_reason();
  }

  // Per run (the mean over the iterations).
  const double n = static_cast<double>(state.iterations());
  auto& c = state.counters;
  c["sim_s"] = simulated_s / n;
  c["wall_s"] = wall_s / n;
  c["sim_s/wall_s"] = simulated_s / wall_s;
  c["sim_s/cpu_s"] = simulated_s / cpu_s;
  c["steps"] = static_cast<double>(totals.steps) / n;
  c["res_evals"] = static_cast<double>(totals.residual_evals) / n;
  c["jac_evals"] = static_cast<double>(totals.jacobian_evals) / n;
  c["jac_res_evals"] = static_cast<double>(totals.jacobian_residual_evals) / n;
  c["newton_iters"] = static_cast<double>(totals.nonlinear_iterations) / n;
  c["restarts"] = static_cast<double>(totals.restarts) / n;
  c["riser_switches"] = riser_switches / n;
  c["samples"] = samples / n;
  const double rate = simulated_s / wall_s;
  char label[160];
  std::snprintf(label, sizeof label, "%s; target >= %.0f sim s/wall s: %s", finish.c_str(),
                spec.target_simulated_per_wall,
                rate >= spec.target_simulated_per_wall ? "met" : "MISSED");
  state.SetLabel(label);

  RecordedFigures().simulated_s = simulated_s / n;
  RecordedFigures().wall_s = wall_s / n;
  RecordedFigures().cpu_s = cpu_s / n;
  RecordedFigures().stats.steps =
      static_cast<long>(std::lround(static_cast<double>(totals.steps) / n));
  RecordedFigures().stats.residual_evals =
      static_cast<long>(std::lround(static_cast<double>(totals.residual_evals) / n));
  RecordedFigures().stats.jacobian_evals =
      static_cast<long>(std::lround(static_cast<double>(totals.jacobian_evals) / n));
  RecordedFigures().stats.jacobian_residual_evals =
      static_cast<long>(std::lround(static_cast<double>(totals.jacobian_residual_evals) / n));
  RecordedFigures().stats.nonlinear_iterations =
      static_cast<long>(std::lround(static_cast<double>(totals.nonlinear_iterations) / n));
  RecordedFigures().stats.linear_setups =
      static_cast<long>(std::lround(static_cast<double>(totals.linear_setups) / n));
  RecordedFigures().stats.error_test_failures =
      static_cast<long>(std::lround(static_cast<double>(totals.error_test_failures) / n));
  RecordedFigures().stats.nonlinear_failures =
      static_cast<long>(std::lround(static_cast<double>(totals.nonlinear_failures) / n));
  RecordedFigures().stats.restarts =
      static_cast<long>(std::lround(static_cast<double>(totals.restarts) / n));
  RecordedFigures().stats.root_evals =
      static_cast<long>(std::lround(static_cast<double>(totals.root_evals) / n));
  RecordedFigures().riser_switches = riser_switches / n;
  RecordedFigures().samples = samples / n;
}
int EngineBenchMain(int argc, char** argv, const EngineSpec& spec) {
  benchmark::Initialize(&argc, argv);
  // 2: bad usage, as in every parasim program.
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  try {
    ArdMission();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  std::cout.flush();
  PrintSummary(spec);
  benchmark::Shutdown();
  return 0;
}

}  // namespace parasim::bench
