#include "app/run_command.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "app/background_csv_writer.h"
#include "app/progress.h"
#include "app/stall_watch.h"
#include "common/error.h"
#include "mission/mission_loader.h"
#include "sim/simulation.h"

#ifndef PARASIM_PLOT_SCRIPT
#define PARASIM_PLOT_SCRIPT ""
#endif

namespace parasim::app {

namespace {

// The time history's file descriptor, closed on every way out (the normal one checks close).
class OutputFile {
 public:
  OutputFile() = default;
  ~OutputFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  bool Open(const std::string& path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    return fd_ >= 0;
  }
  int fd() const { return fd_; }
  /// close(2)'s result (-1 with errno set on failure).
  int Close() {
    const int fd = fd_;
    fd_ = -1;
    return ::close(fd);
  }

 private:
  int fd_ = -1;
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

/// A fresh folder under the system's temporary directory, removed with everything in it when
/// this object goes (the time history and the run description the figures are made from).
class TempDir {
 public:
  TempDir() {
    std::error_code ec;
    std::string pattern =
        (std::filesystem::temp_directory_path(ec) / "parasim-plot-XXXXXX").string();
    if (ec) pattern = "/tmp/parasim-plot-XXXXXX";
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  bool ok() const { return !path_.empty(); }
  std::string File(const char* name) const {
    return (std::filesystem::path(path_) / name).string();
  }

 private:
  std::string path_;
};

void PutJsonString(std::ostream& os, const std::string& s) {
  os << '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      os << '\\' << c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      os << escaped;
    } else {
      os << c;
    }
  }
  os << '"';
}

void PutJsonNumber(std::ostream& os, double value) {
  if (!std::isfinite(value)) {
    os << "null";  // JSON has no NaN or infinity
    return;
  }
  char text[32];
  os.write(text, std::to_chars(text, text + sizeof text, value).ptr - text);
}

/// What the figures need beyond the time history: the mission and model for their titles and
/// the events for their markers (the format is described in scripts/plot_run.py).
bool WriteRunInfo(const std::string& path, const std::string& mission_name,
                  const std::string& mission_path, const std::string& model,
                  const std::vector<sim::EventRecord>& events) {
  std::ofstream os(path);
  os << "{\"mission\": ";
  PutJsonString(os, mission_name);
  os << ", \"mission_file\": ";
  PutJsonString(os, mission_path);
  os << ", \"model\": ";
  PutJsonString(os, model);
  os << ",\n \"events\": [";
  bool first = true;
  for (const sim::EventRecord& e : events) {
    // The markers are the run's log, as in the event table (sim::IsRunLogKind).
    if (!sim::IsRunLogKind(e.kind)) continue;
    os << (first ? "\n  " : ",\n  ") << "{\"name\": ";
    first = false;
    PutJsonString(os, e.name);
    os << ", \"time_s\": ";
    PutJsonNumber(os, e.time_s);
    os << ", \"altitude_m\": ";
    PutJsonNumber(os, e.altitude_m);
    os << ", \"what\": ";
    PutJsonString(os, e.what);
    os << "}";
  }
  os << "]}\n";
  return static_cast<bool>(os.flush());
}

}  // namespace

int RenderPlots(const PlotInputs& inputs, std::ostream& err) {
  const std::string script = FindPlotScript();
  if (script.empty() || !std::filesystem::exists(script)) {
    err << "error: plotting script not found (set PARASIM_PLOT_SCRIPT)\n";
    return 1;
  }
  // Debian's interpreter first: it is the one python3-matplotlib is installed for.
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  // Quiet: the script's output (and anything matplotlib prints) goes to a log, shown only if the
  // plotting fails.
  const std::string log_path = inputs.quiet ? inputs.log_path : std::string();
  std::vector<std::string> args = {python, script, inputs.csv_path, inputs.dir};
  if (!inputs.run_info_path.empty()) args.insert(args.end(), {"--run", inputs.run_info_path});
  if (inputs.quiet) args.emplace_back("--quiet");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!log_path.empty()) {
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      if (fd < 0) _exit(126);
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execvp(python, argv.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (!log_path.empty()) {
      std::stringstream log;
      log << std::ifstream(log_path).rdbuf();
      err << log.str();
    }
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
  // The options first (a bad one costs no loading); numbers as CLI11 read them, NaN and
  // infinity included.
  if (options.rate_hz && (!(*options.rate_hz > 0) || !std::isfinite(*options.rate_hz))) {
    err << "error: --rate " << *options.rate_hz << ": must be a finite positive number of Hz\n";
    return 2;
  }
  if (options.until_altitude_m && !std::isfinite(*options.until_altitude_m)) {
    err << "error: --until-altitude " << *options.until_altitude_m
        << ": must be a finite altitude in m\n";
    return 2;
  }
  if (!options.plot_dir.empty()) {
    std::error_code ec;
    const auto status = std::filesystem::status(options.plot_dir, ec);
    if (std::filesystem::exists(status) && !std::filesystem::is_directory(status)) {
      err << "error: --plot " << options.plot_dir
          << ": exists and is not a folder; give a folder for the figures (created if missing)\n";
      return 2;
    }
  }
  std::shared_ptr<const mission::Mission> mission;
  try {
    mission = std::make_shared<const mission::Mission>(mission::LoadMission(options.mission_path));
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
  // The run ends when it descends through the altitude: at or above the start it never would.
  if (options.until_altitude_m && !(*options.until_altitude_m < mission->initial.altitude_m)) {
    err << "error: --until-altitude " << *options.until_altitude_m
        << ": must be below the mission's initial altitude (initial.altitude_m = "
        << mission->initial.altitude_m << " m), through which the run descends\n";
    return 2;
  }
  sim::SimulationOptions sim_options;
  if (options.rate_hz) {
    sim_options.output_interval_s = 1.0 / *options.rate_hz;
    const double samples = mission->integrator.max_time_s * *options.rate_hz;
    if (!(samples <= mission::kMaxOutputSamples)) {
      err << "error: --rate " << *options.rate_hz << ": " << samples
          << " output samples over the mission's integrator.max_time_s ("
          << mission->integrator.max_time_s << " s); at most " << mission::kMaxOutputSamples
          << " are allowed, so at most "
          << mission::kMaxOutputSamples / mission->integrator.max_time_s << " Hz\n";
      return 2;
    }
  }
  sim_options.stop_altitude_m = options.until_altitude_m;
  sim_options.model = *model;
  // A run whose simulated time per wall second collapses for kStallWall_s ends (exit 1).
  StallWatch<> stall;
  sim_options.progress_check = [&stall](double t_s) { return stall.Check(t_s); };
  const std::string model_name = *model == sim::ModelKind::kSm2 ? "SM2" : "SM1";

  OutputFile csv_file;
  std::string csv_path = options.csv_path;
  // The figures are made from files in a temporary folder (the time history too, unless --out
  // keeps it), removed when the run ends: nothing but the figures lands in the plot folder.
  std::unique_ptr<TempDir> plot_temp;
  if (!options.plot_dir.empty()) {
    plot_temp = std::make_unique<TempDir>();
    if (!plot_temp->ok()) {
      err << "error: --plot: cannot create a temporary folder: " << std::strerror(errno) << "\n";
      return 1;
    }
    if (csv_path.empty()) csv_path = plot_temp->File("run.csv");
  }
  if (!csv_path.empty()) {
    // A file size limit (ulimit -f) then fails the write with EFBIG, reported as any write
    // error with the file's name, instead of killing the process.
    std::signal(SIGXFSZ, SIG_IGN);
    if (!csv_file.Open(csv_path)) {
      err << "error: " << (options.csv_path.empty() ? "--plot: " : "--out ") << csv_path
          << ": cannot write: " << std::strerror(errno) << "\n";
      return options.csv_path.empty() ? 1 : 2;  // a temporary file is no input of the user's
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
  std::unique_ptr<BackgroundCsvWriter> writer;
  if (csv_file.fd() >= 0)
    writer = std::make_unique<BackgroundCsvWriter>(
        csv_file.fd(), simulation.parachute_names(), *model == sim::ModelKind::kSm2,
        mission->environment.earth.model != mission::EarthModel::kFlat);
  ProgressBar progress(stderr);
  const double h0 = simulation.current().altitude_m;
  const double h_end = options.until_altitude_m.value_or(mission->integrator.ground_altitude_m);
  // The time the run spends on the time history, reported apart from the simulation's: handing
  // the samples' batches to the writer's thread, waiting for it when it is behind, and at the
  // end (BackgroundCsvWriter::caller_wait: copying each row's values out is not timed).
  std::chrono::steady_clock::duration writing{0};
  // The run, sample by sample: a failed write ends it at once (a full disk, an I/O error).
  std::string write_error;
  const auto on_sample = [&](const sim::Sample& sample) {
    if (writer && !writer->Write(sample)) write_error = std::strerror(writer->error());
    if (!progress.enabled()) return;  // piped: no bar, no label to format 80,000 times
    char label[64];
    std::snprintf(label, sizeof label, "t = %.1f s, h = %.0f m", sample.time_s, sample.altitude_m);
    progress.Update((h0 - sample.altitude_m) / std::max(1.0, h0 - h_end), label);
  };
  Status status = OkStatus();
  on_sample(simulation.current());
  while (write_error.empty()) {
    StatusOr<bool> more = simulation.Advance();
    if (!more.ok()) {
      status = more.status();
      break;
    }
    if (!*more) break;
    on_sample(simulation.current());
  }
  progress.Done();
  const bool csv_written = writer != nullptr;
  if (writer) {
    // The rows still queued, and close(2)'s result, count like any write's.
    if (!writer->Finish() && write_error.empty()) write_error = std::strerror(writer->error());
    writing += writer->caller_wait();
    writer.reset();
    const auto close_start = std::chrono::steady_clock::now();
    if (csv_file.Close() != 0 && write_error.empty()) write_error = std::strerror(errno);
    writing += std::chrono::steady_clock::now() - close_start;
  }
  if (!write_error.empty()) {
    err << "error: " << (options.csv_path.empty() ? "--plot " : "--out ") << csv_path
        << ": write failed at t = " << simulation.current().time_s << " s: " << write_error
        << "; the time history is incomplete\n";
    return 1;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double writing_s = std::chrono::duration<double>(writing).count();

  for (const std::string& w : simulation.warnings()) err << "warning: " << w << "\n";
  if (!options.quiet) {
    out << "Mission " << mission->name << " (" << options.mission_path << "), model " << model_name
        << "\n\n";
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
    if (csv_written && length > 0 && static_cast<size_t>(length) < sizeof line) {
      // The simulation alone, as the benchmarks measure it.
      const double simulating_s = std::max(wall_s - writing_s, 1e-9);
      std::snprintf(line + length, sizeof line - static_cast<size_t>(length),
                    " (%.3f s of it writing the time history; the simulation alone %.0f)",
                    writing_s, t_end / simulating_s);
    }
    out << line << "\n";
    out << "Anomalies: " << simulation.anomalies().size()
        << (simulation.anomalies().empty() ? "" : " (see the event table; exit code 3)") << "\n";
    if (!options.csv_path.empty()) out << "Time history: " << csv_path << "\n";
  }
  if (!status.ok()) {
    const sim::Sample& at = simulation.current();
    err << "error: simulation failed: " << status.message() << " (last sample t = " << at.time_s
        << " s, h = " << at.altitude_m << " m)\n";
    return 1;
  }
  if (plot_temp) {
    PlotInputs plot;
    plot.csv_path = csv_path;
    plot.dir = options.plot_dir;
    plot.run_info_path = plot_temp->File("run.json");
    plot.log_path = plot_temp->File("plot.log");
    plot.quiet = options.quiet;
    if (!WriteRunInfo(plot.run_info_path, mission->name, options.mission_path, model_name,
                      simulation.events())) {
      err << "error: --plot: cannot write " << plot.run_info_path << "\n";
      return 1;
    }
    out << std::flush;  // the tables before the plotting script's own output
    if (RenderPlots(plot, err) != 0) return 1;
    if (!options.quiet) out << "Figures: " << options.plot_dir << "\n";
  }
  // A run that ended but whose results are physically implausible (a parachute that never
  // loaded, a riser stretched past any textile's breaking strain) must not pass for a good one.
  return simulation.anomalies().empty() ? 0 : 3;
}

}  // namespace parasim::app
