// The cost of one real-time tick along the mission: the wall time the engine takes to produce
// each 20 ms stream sample (50 Hz) of the ARD descent, for SM1 by default, run in this process
// without DDS. The costliest ticks are those with an event (a deployment, a snatch, a disreef:
// the integrator stops exactly there and restarts); sessions started together reach them in the
// same period, which is what the scaling benchmark's burst measures.
//
//   parasim_tick_cost_bench [--model sm1|sm2] [--rate 50] [--until 60] [--top 10]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "bench_cli.h"
#include "null_sink.h"
#include "percentile.h"
#include "session/session_manager.h"

namespace {

namespace session = parasim::session;
using Clock = std::chrono::steady_clock;

using parasim::bench::Percentile;

}  // namespace

int main(int argc, char** argv) {
  std::string model = "sm1";
  double rate_hz = 50, until_s = 60;
  int top = 10;
  CLI::App app{
      "The engine's cost of each real-time tick along the ARD descent, in this process without\n"
      "DDS, and the costliest ticks (bench/README.md, \"Server benchmarks\")."};
  app.add_option("--model", model, "The model")
      ->capture_default_str()
      ->check(CLI::IsMember({"sm1", "sm2"}));
  app.add_option("--rate", rate_hz, "Stream rate, Hz (one tick a sample)")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--until", until_s, "Simulated time to run, s")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--top", top, "How many of the costliest ticks to list")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  parasim::bench::NullSink sink;
  session::ManagerOptions o;
  o.missions_dir = PARASIM_MISSIONS_DIR;
  o.max_commands_per_s_per_client = 0;
  session::SessionManager manager(o, &sink);
  session::CommandRequest create;
  create.kind = session::CommandKind::kCreate;
  create.session_id = "tick";
  create.mission_name = "ard";
  create.model = model;
  create.clock_mode = session::ClockMode::kLockstep;
  create.stream_rate_hz = rate_hz;
  const session::CommandResult created = manager.Execute(create);
  if (!created.status.ok()) {
    std::fprintf(stderr, "create failed: %s\n", created.status.message().c_str());
    return 1;
  }
  session::CommandRequest step;
  step.kind = session::CommandKind::kStep;
  step.session_id = "tick";
  step.step_duration_s = 1.0 / rate_hz;
  struct Tick {
    double sim_time_s, us;
  };
  std::vector<Tick> ticks;
  double sim_time_s = 0;
  while (sim_time_s < until_s) {
    const auto t0 = Clock::now();
    const session::CommandResult r = manager.Execute(step);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (!r.status.ok() || !r.state) break;
    sim_time_s = r.state->time_s;
    ticks.push_back({sim_time_s, us});
  }
  std::vector<double> us;
  double total = 0;
  for (const Tick& t : ticks) {
    us.push_back(t.us);
    total += t.us;
  }
  std::printf("%s ARD, one tick = %.0f ms of simulated time, %zu ticks to %.1f s\n", model.c_str(),
              1e3 / rate_hz, ticks.size(), sim_time_s);
  std::printf("  per tick: mean %.1f us, p50 %.1f, p99 %.1f, max %.1f\n",
              total / static_cast<double>(ticks.size()), Percentile(us, 0.5), Percentile(us, 0.99),
              *std::max_element(us.begin(), us.end()));
  std::sort(ticks.begin(), ticks.end(), [](const Tick& a, const Tick& b) { return a.us > b.us; });
  std::printf("  the %d costliest ticks (ending at simulated time):\n", top);
  for (int i = 0; i < top && i < static_cast<int>(ticks.size()); ++i) {
    std::printf("    t = %8.2f s  %9.1f us\n", ticks[i].sim_time_s, ticks[i].us);
  }
  return 0;
}
