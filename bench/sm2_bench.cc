// Benchmarks of the SM2 engine on the reference mission, config/missions/ard.yaml
// (bench/README.md says how to run them and what each figure means):
//   BM_Sm2Residual    one residual evaluation F(t, y, y') (physics::Sm2Model::Residual) at an ARD
//                     state under the open drogue, its riser and bridles taut and loaded, with
//                     both parachutes' blocks in y (the main's stowed)
//   BM_ArdMissionSm2  the ARD mission from mortar fire to splashdown, 100 Hz samples collected
//                     into memory (no file I/O), with the solver's counters
// and, after the runs, the process's peak resident set and the memory of one initialized
// Simulation. Target: >= 10000 simulated s per wall s for SM2 on one core (issue 14; it was
// 5000).
// The mission benchmark, the summary and the memory figures are shared (engine_bench.h).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "engine_bench.h"
#include "mission/mission.h"
#include "physics/riser.h"
#include "sim/sm1_setup.h"
#include "sim/sm2_setup.h"

namespace {

namespace bench = parasim::bench;
namespace mission = parasim::mission;
namespace physics = parasim::physics;
namespace sim = parasim::sim;

const bench::EngineSpec kSpec{sim::ModelKind::kSm2, "SM2", 10000};

// ---------------------------------------------------------------------------------------------
// One residual evaluation.

void BM_Sm2Residual(benchmark::State& state) {
  using L = physics::Sm1StateLayout;
  const mission::Mission& m = *bench::ArdMission();
  parasim::StatusOr<physics::Sm2Parameters> parameters = sim::MakeSm2Parameters(m);
  if (!parameters.ok()) {
    state.SkipWithError(parameters.status().ToString().c_str());
    return;
  }
  const physics::Sm2Model model(std::move(parameters).value());
  int drogue = -1;
  for (size_t i = 0; i < m.parachutes.size(); ++i) {
    if (m.parachutes[i].name == "drogue") drogue = static_cast<int>(i);
  }
  if (drogue < 0 || m.parachutes.size() < 2) {
    state.SkipWithError("the ARD mission should have a drogue and a main");
    return;
  }
  const mission::Parachute& chute = m.parachutes[static_cast<size_t>(drogue)];

  // The mode some 20 s after mortar fire: drogue in its last stage, fill ended (open), riser and
  // every bridle taut; the main stowed.
  physics::Sm1Mode mode = sim::MakeInitialMode(m);
  physics::ParachuteMode& p = mode.parachutes[static_cast<size_t>(drogue)];
  p.status = physics::CanopyStatus::kOpen;
  p.stage = static_cast<int>(chute.stages.size()) - 1;
  p.fill = physics::StageFill{9.34, 0.5, chute.stages.front().fraction, 1.0,
                              chute.stages.back().exponent};
  p.taut = true;
  p.taut_elements = 0;
  for (int e = 0; e < 1 + p.bridles_left; ++e) physics::Sm2Model::SetElementTaut(&p, e, true);

  // The state: the mission's initial attitude and velocity moved down to 10.5 km (inside a
  // layer of the atmosphere), the drogue placed at line stretch with every element 5 cm
  // too short (so stretched and loaded) and 0.5 m/s slower than the payload.
  const physics::Sm1Model sm1(sim::MakeSm1Parameters(m));
  std::vector<double> y = sim::MakeGivenInitialState(m, sm1);
  y.resize(static_cast<size_t>(model.layout().size()), 0.0);
  y[L::kDown] = -10500;
  y[L::kPath] = 3500;
  const double t_s = 20;
  model.InitializeAtLineStretch(y.data(), mode, drogue, 0.5, -0.05);
  const std::vector<double> yp(y.size(), 0.0);
  std::vector<double> r(y.size(), 0.0);
  physics::Sm2Quantities scratch;

  model.ComputeQuantities(t_s, y.data(), mode, &scratch);
  if (!(scratch.payload.parachutes[static_cast<size_t>(drogue)].riser_force_N > 0) ||
      !(scratch.payload.riser_force_B_N.norm() > 0)) {
    state.SkipWithError("the benchmark state should load the drogue riser and bridles");
    return;
  }

  bench::TimeResidual(
      state, [&] { model.Residual(t_s, y.data(), yp.data(), mode, &scratch, r.data()); }, r);
}
BENCHMARK(BM_Sm2Residual);

// The whole ARD mission (engine_bench.cc).
void BM_ArdMissionSm2(benchmark::State& state) { bench::RunArdMission(state, kSpec); }
BENCHMARK(BM_ArdMissionSm2)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

int main(int argc, char** argv) { return bench::EngineBenchMain(argc, argv, kSpec); }
