// Benchmarks of the SM1 engine on the reference mission, config/missions/ard.yaml
// (bench/README.md says how to run them and what each figure means):
//   BM_Sm1Residual    one residual evaluation F(t, y, y') (physics::Sm1Model::Residual) at an ARD
//                     state under the open, taut drogue, with both parachutes' slots in y
//   BM_ArdMissionSm1  the ARD mission from mortar fire to splashdown, 100 Hz samples collected
//                     into memory (no file I/O), with the solver's counters
// and, after the runs, the process's peak resident set and the memory of one initialized
// Simulation. Target: >= 20000 simulated s per wall s for SM1 on one core.
// The mission benchmark, the summary and the memory figures are shared (engine_bench.h).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "engine_bench.h"
#include "mission/mission.h"
#include "physics/riser.h"
#include "sim/sm1_setup.h"

namespace {

namespace bench = parasim::bench;
namespace mission = parasim::mission;
namespace physics = parasim::physics;
namespace sim = parasim::sim;

const bench::EngineSpec kSpec{sim::ModelKind::kSm1, "SM1", 20000};

// ---------------------------------------------------------------------------------------------
// One residual evaluation.

void BM_Sm1Residual(benchmark::State& state) {
  using L = physics::Sm1StateLayout;
  const mission::Mission& m = *bench::ArdMission();
  const physics::Sm1Model model(sim::MakeSm1Parameters(m));
  int drogue = -1;
  for (size_t i = 0; i < m.parachutes.size(); ++i) {
    if (m.parachutes[i].name == "drogue") drogue = static_cast<int>(i);
  }
  if (drogue < 0 || m.parachutes.size() < 2) {
    state.SkipWithError("the ARD mission should have a drogue and a main");
    return;
  }
  const mission::Parachute& chute = m.parachutes[static_cast<size_t>(drogue)];

  // The mode some 20 s after mortar fire: drogue in its last stage, fill ended (open), riser
  // taut with all its bridles; the main stowed.
  physics::Sm1Mode mode = sim::MakeInitialMode(m);
  physics::ParachuteMode& p = mode.parachutes[static_cast<size_t>(drogue)];
  p.status = physics::CanopyStatus::kOpen;
  p.stage = static_cast<int>(chute.stages.size()) - 1;
  p.fill = physics::StageFill{9.34, 0.5, chute.stages.front().fraction, 1.0,
                              chute.stages.back().exponent};
  p.taut = true;
  p.stiffness_N_m = physics::SeriesStiffnessN_m(
      chute.suspension.riser_stiffness_N_m, chute.suspension.bridle_stiffness_N_m, p.bridles_left);
  p.damping_N_s_m = chute.suspension.damping_N_s_m.value_or(physics::DampingFromRatioN_s_m(
      chute.suspension.damping_ratio.value_or(0), p.stiffness_N_m, chute.mass_kg));

  // The state: the mission's initial attitude and velocity moved down to 10.5 km (inside a
  // layer of the atmosphere), the riser stretched 0.1 m and the canopy slightly slower.
  std::vector<double> y = sim::MakeGivenInitialState(m, model);
  y[L::kDown] = -10500;
  y[L::kPath] = 3500;
  y[static_cast<size_t>(L::Separation(drogue))] = chute.suspension.unstretched_length_m + 0.1;
  y[static_cast<size_t>(L::ParachuteSpeed(drogue))] = m.initial.airspeed_m_s - 0.5;
  const std::vector<double> yp(y.size(), 0.0);
  std::vector<double> r(y.size(), 0.0);
  physics::Sm1Quantities scratch;
  const double t_s = 20;

  model.ComputeQuantities(t_s, y.data(), mode, &scratch);
  if (!(scratch.parachutes[static_cast<size_t>(drogue)].riser_force_N > 0)) {
    state.SkipWithError("the benchmark state should load the drogue riser");
    return;
  }

  bench::TimeResidual(
      state, [&] { model.Residual(t_s, y.data(), yp.data(), mode, &scratch, r.data()); }, r);
}
BENCHMARK(BM_Sm1Residual);

// The whole ARD mission (engine_bench.cc).
void BM_ArdMissionSm1(benchmark::State& state) { bench::RunArdMission(state, kSpec); }
BENCHMARK(BM_ArdMissionSm1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

int main(int argc, char** argv) { return bench::EngineBenchMain(argc, argv, kSpec); }
