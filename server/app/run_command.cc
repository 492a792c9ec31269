#include "app/run_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>

#include "app/progress.h"
#include "common/error.h"
#include "mission/mission_loader.h"
#include "sim/simulation.h"

#ifndef PARASIM_PLOT_SCRIPT
#define PARASIM_PLOT_SCRIPT ""
#endif

namespace parasim::app {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

std::string FindPlotScript() {
  if (const char* env = std::getenv("PARASIM_PLOT_SCRIPT")) return env;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/parasim/plot_run.py";
    if (fs::exists(installed)) return installed.string();
  }
  return PARASIM_PLOT_SCRIPT;
}

}  // namespace

int RenderPlots(const std::string& csv_path, const std::string& dir, std::ostream& err) {
  const std::string script = FindPlotScript();
  if (script.empty() || !std::filesystem::exists(script)) {
    err << "error: plotting script not found (set PARASIM_PLOT_SCRIPT)\n";
    return 1;
  }
  // Debian's interpreter first: it is the one python3-matplotlib is installed for.
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const pid_t pid = fork();
  if (pid == 0) {
    execlp(python, python, script.c_str(), csv_path.c_str(), dir.c_str(),
           static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    err << "error: plotting failed (" << python << " " << script
        << "); is python3-matplotlib installed?\n";
    return 1;
  }
  return 0;
}

int RunMission(const RunOptions& options, std::ostream& out, std::ostream& err) {
  const StatusOr<sim::ModelKind> model = sim::ParseModelName(options.model);
  if (!model.ok()) {
    err << "error: --model " << options.model << ": " << model.status().message() << "\n";
    return 2;
  }
  std::shared_ptr<const mission::Mission> mission;
  try {
    mission = std::make_shared<const mission::Mission>(mission::LoadMission(options.mission_path));
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
  sim::SimulationOptions sim_options;
  if (options.rate_hz) {
    if (!(*options.rate_hz > 0) || !std::isfinite(*options.rate_hz)) {
      err << "error: --rate " << *options.rate_hz << ": must be a positive number of Hz\n";
      return 2;
    }
    sim_options.output_interval_s = 1.0 / *options.rate_hz;
  }
  sim_options.stop_altitude_m = options.until_altitude_m;
  sim_options.model = *model;

  std::unique_ptr<std::FILE, FileCloser> csv_file;
  std::string csv_path = options.csv_path;
  if (csv_path.empty() && !options.plot_dir.empty()) {
    std::filesystem::create_directories(options.plot_dir);
    csv_path = (std::filesystem::path(options.plot_dir) / "run.csv").string();
  }
  if (!csv_path.empty()) {
    csv_file.reset(std::fopen(csv_path.c_str(), "w"));
    if (!csv_file) {
      err << "error: --out " << csv_path << ": cannot write: " << std::strerror(errno) << "\n";
      return 2;
    }
  }

  sim::Simulation simulation(mission, sim_options);
  const auto wall_start = std::chrono::steady_clock::now();
  if (Status s = simulation.Initialize(); !s.ok()) {
    // A mission the chosen model cannot run (SM2 without a canopy table, say) is bad input like a
    // loader error: exit 2. Anything else (the trim not converging) is a failed simulation.
    const std::string prefix = options.mission_path + ": ";
    err << "error: " << (s.message().rfind(prefix, 0) == 0 ? "" : prefix) << s.message() << "\n";
    return s.code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  std::unique_ptr<sim::CsvWriter> writer;
  if (csv_file)
    writer = std::make_unique<sim::CsvWriter>(
        csv_file.get(), simulation.parachute_names(), *model == sim::ModelKind::kSm2,
        mission->environment.earth.model != mission::EarthModel::kFlat);
  ProgressBar progress(stderr);
  const double h0 = simulation.current().altitude_m;
  const double h_end = options.until_altitude_m.value_or(mission->integrator.ground_altitude_m);
  // The time spent formatting and writing the time history, reported apart from the
  // simulation's: 100 Hz rows of 50-odd numbers cost more than integrating them.
  std::chrono::steady_clock::duration writing{0};
  const Status status = simulation.Run([&](const sim::Sample& sample) {
    if (writer) {
      const auto write_start = std::chrono::steady_clock::now();
      writer->Write(sample);
      writing += std::chrono::steady_clock::now() - write_start;
    }
    if (!progress.enabled()) return;  // piped: no bar, no label to format 80,000 times
    char label[64];
    std::snprintf(label, sizeof label, "t = %.1f s, h = %.0f m", sample.time_s, sample.altitude_m);
    progress.Update((h0 - sample.altitude_m) / std::max(1.0, h0 - h_end), label);
  });
  progress.Done();
  const auto flush_start = std::chrono::steady_clock::now();
  csv_file.reset();
  writing += std::chrono::steady_clock::now() - flush_start;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double writing_s = std::chrono::duration<double>(writing).count();

  for (const std::string& w : simulation.warnings()) err << "warning: " << w << "\n";
  if (!options.quiet) {
    out << "Mission " << mission->name << " (" << options.mission_path << "), model "
        << (*model == sim::ModelKind::kSm2 ? "SM2" : "SM1") << "\n\n";
    sim::PrintEventTable(out, simulation.events());
    out << "\n";
    sim::PrintPeaks(out, simulation.peaks(), simulation.parachute_names());
    const solver::IdaStats stats = simulation.solver_stats();
    const double t_end = simulation.current().time_s;
    char line[384];
    int length =
        std::snprintf(line, sizeof line,
                      "\nEnd: %s at t = %.2f s, h = %.1f m, airspeed %.2f m/s\n"
                      "Solver: %ld steps, %ld residual and %ld Jacobian evaluations, %ld restarts; "
                      "%.3f s wall, %.0f simulated s per wall s",
                      simulation.finish_reason().c_str(), t_end, simulation.current().altitude_m,
                      simulation.current().airspeed_m_s, stats.steps, stats.residual_evals,
                      stats.jacobian_evals, stats.restarts, wall_s, t_end / std::max(wall_s, 1e-9));
    if (writer && length > 0 && static_cast<size_t>(length) < sizeof line) {
      // The simulation alone, as the benchmarks measure it.
      const double simulating_s = std::max(wall_s - writing_s, 1e-9);
      std::snprintf(line + length, sizeof line - static_cast<size_t>(length),
                    " (%.3f s of it writing the time history; the simulation alone %.0f)",
                    writing_s, t_end / simulating_s);
    }
    out << line << "\n";
    if (!csv_path.empty()) out << "Time history: " << csv_path << "\n";
  }
  if (!status.ok()) {
    err << "error: simulation failed: " << status.message() << "\n";
    return 1;
  }
  if (!options.plot_dir.empty()) {
    out << std::flush;  // the tables before the plotting script's own output
    if (RenderPlots(csv_path, options.plot_dir, err) != 0) return 1;
    if (!options.quiet) out << "Figures: " << options.plot_dir << "\n";
  }
  return 0;
}

}  // namespace parasim::app
