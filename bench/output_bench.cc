// The cost of writing the 100 Hz time history (bench/README.md): the ARD mission run to the
// ground as `parasim run` runs it, without a time history, with one written as `--out` writes it
// (app::BackgroundCsvWriter: formatted and written on a thread of its own) and with one written
// on the simulation's thread (sim::CsvWriter, as the server's recordings are), to a fresh file
// each time; interleaved, the order rotating, several times. Then the rows alone, formatted from
// samples kept in memory and written to /dev/null. Target: `--out` at least 80 % of the speed
// without it (writing under 20 % of the run's wall time).
//
//   parasim_output_bench [--model sm1|sm2|both] [--repetitions 6] [--dir DIR]
//   parasim_output_bench --model sm1 --only none|out|inline|rows   one kind of run (rows: the
//                           rows alone, --repetitions times), e.g. for instruction counts
// DIR (default $TMPDIR, else /tmp) receives the time history of each run, removed after it.
#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/background_csv_writer.h"
#include "bench_cli.h"
#include "mission/mission_loader.h"
#include "sim/results.h"
#include "sim/simulation.h"

#ifndef PARASIM_SOURCE_DIR
#error "PARASIM_SOURCE_DIR must name the source tree (see bench/CMakeLists.txt)"
#endif

namespace {

namespace sim = parasim::sim;
using Clock = std::chrono::steady_clock;

constexpr double kOutputInterval_s = 0.01;  // 100 Hz, as the reference run

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Times {
  double wall_s = 0, cpu_s = 0;
  double simulated_s = 0;
  std::size_t rows = 0;
  std::uint64_t bytes = 0;
};

struct Setup {
  std::shared_ptr<const parasim::mission::Mission> mission;
  sim::ModelKind model = sim::ModelKind::kSm1;
  const char* label = "SM1";
  std::string dir;
};

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "error: %s\n", what.c_str());
  std::exit(1);
}

bool Geodetic(const Setup& s) {
  return s.mission->environment.earth.model != parasim::mission::EarthModel::kFlat;
}

enum class Output { kNone, kBackground, kInline };

// One run to the ground, as `parasim run` does it (Initialize, then Advance sample by sample);
// with an output, every sample also goes to a new file there, flushed and closed within the
// timing. `keep` (if given) receives the samples, `names` the parachute names.
Times RunOnce(const Setup& setup, Output output, std::vector<sim::Sample>* keep = nullptr,
              std::vector<std::string>* names = nullptr) {
  sim::SimulationOptions options;
  options.output_interval_s = kOutputInterval_s;
  options.model = setup.model;
  const std::string path = setup.dir + "/parasim_output_bench_" + std::to_string(getpid()) + ".csv";
  Times t;
  const Clock::time_point start = Clock::now();
  const double cpu_start = ThreadCpuSeconds();
  sim::Simulation simulation(setup.mission, options);
  if (parasim::Status s = simulation.Initialize(); !s.ok()) Fail(s.ToString());
  if (names) *names = simulation.parachute_names();
  int fd = -1;
  std::unique_ptr<parasim::app::BackgroundCsvWriter> background;
  std::unique_ptr<sim::CsvWriter> inline_writer;
  if (output != Output::kNone) {
    fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) Fail(path + ": " + std::strerror(errno));
    const bool sm2 = setup.model == sim::ModelKind::kSm2;
    if (output == Output::kBackground) {
      background = std::make_unique<parasim::app::BackgroundCsvWriter>(
          fd, simulation.parachute_names(), sm2, Geodetic(setup));
    } else {
      inline_writer =
          std::make_unique<sim::CsvWriter>(fd, simulation.parachute_names(), sm2, Geodetic(setup));
    }
  }
  // No clock read around the writer's calls: two a row cost as much as a twentieth of the run.
  auto on_sample = [&](const sim::Sample& sample) {
    ++t.rows;
    if (keep) keep->push_back(sample);
    if (output == Output::kNone) return;
    if (background ? !background->Write(sample) : !inline_writer->Write(sample)) {
      Fail(path + ": " + std::strerror(background ? background->error() : inline_writer->error()));
    }
  };
  on_sample(simulation.current());
  for (;;) {
    parasim::StatusOr<bool> more = simulation.Advance();
    if (!more.ok()) Fail(more.status().ToString());
    if (!*more) break;
    on_sample(simulation.current());
  }
  if (output != Output::kNone) {
    if (background && !background->Finish()) Fail(path + ": " + std::strerror(background->error()));
    if (inline_writer && !inline_writer->Flush()) {
      Fail(path + ": " + std::strerror(inline_writer->error()));
    }
    background.reset();
    inline_writer.reset();
    if (::close(fd) != 0) Fail(path + ": " + std::strerror(errno));
  }
  t.cpu_s = ThreadCpuSeconds() - cpu_start;
  t.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  t.simulated_s = simulation.current().time_s;
  if (output != Output::kNone) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) t.bytes = static_cast<std::uint64_t>(st.st_size);
    ::unlink(path.c_str());
  }
  return t;
}

// The rows alone: samples kept in memory, formatted and written to /dev/null.
Times RowsOnly(const Setup& setup, const std::vector<sim::Sample>& samples,
               const std::vector<std::string>& parachute_names) {
  const int fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (fd < 0) Fail(std::string("/dev/null: ") + std::strerror(errno));
  Times t;
  const Clock::time_point start = Clock::now();
  const double cpu_start = ThreadCpuSeconds();
  {
    sim::CsvWriter writer(fd, parachute_names, setup.model == sim::ModelKind::kSm2,
                          Geodetic(setup));
    for (const sim::Sample& s : samples) {
      if (!writer.Write(s)) Fail(std::string("/dev/null: ") + std::strerror(writer.error()));
    }
    if (!writer.Flush()) Fail(std::string("/dev/null: ") + std::strerror(writer.error()));
    t.bytes = writer.whole_row_bytes();
  }
  t.cpu_s = ThreadCpuSeconds() - cpu_start;
  t.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  t.rows = samples.size();
  ::close(fd);
  return t;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void Compare(const Setup& setup, int repetitions) {
  std::printf("%s, ARD mission to the ground, 100 Hz samples; %d interleaved rounds\n", setup.label,
              repetitions);
  std::printf(
      "  round  without: wall s  cpu s | --out: wall s  cpu s  speed | inline: wall s  "
      "cpu s  speed    (speed: against without, wall)\n");
  std::vector<double> speed_out, speed_inline, cpu_out, cpu_inline, wall[3];
  Times last_out;
  for (int i = 0; i < repetitions; ++i) {
    Times t[3];
    for (int k = 0; k < 3; ++k) {  // rotate the order: a drift of the machine's speed cancels
      const int kind = (i + k) % 3;
      t[kind] = RunOnce(setup, static_cast<Output>(kind));
      wall[kind].push_back(t[kind].wall_s);
    }
    last_out = t[1];
    speed_out.push_back(t[0].wall_s / t[1].wall_s);
    speed_inline.push_back(t[0].wall_s / t[2].wall_s);
    cpu_out.push_back(t[0].cpu_s / t[1].cpu_s);
    cpu_inline.push_back(t[0].cpu_s / t[2].cpu_s);
    std::printf("  %5d  %14.3f  %5.3f | %12.3f  %5.3f  %5.2f | %13.3f  %5.3f  %5.2f\n", i + 1,
                t[0].wall_s, t[0].cpu_s, t[1].wall_s, t[1].cpu_s, speed_out.back(), t[2].wall_s,
                t[2].cpu_s, speed_inline.back());
  }
  std::printf("  median wall: without %.3f s, --out %.3f s, inline %.3f s\n", Median(wall[0]),
              Median(wall[1]), Median(wall[2]));
  std::printf(
      "  median speed against without: --out %.2f (target >= 0.80), inline %.2f; the "
      "simulation thread's cpu: --out %.2f, inline %.2f\n",
      Median(speed_out), Median(speed_inline), Median(cpu_out), Median(cpu_inline));
  std::printf("  time history: %zu rows, %.1f MB (%.0f bytes a row)\n", last_out.rows,
              static_cast<double>(last_out.bytes) / 1e6,
              static_cast<double>(last_out.bytes) / static_cast<double>(last_out.rows));
}

void Rows(const Setup& setup, int repetitions) {
  std::vector<sim::Sample> samples;
  std::vector<std::string> names;
  RunOnce(setup, Output::kNone, &samples, &names);
  std::vector<double> ns_per_row;
  Times t;
  for (int i = 0; i < repetitions; ++i) {
    t = RowsOnly(setup, samples, names);
    ns_per_row.push_back(1e9 * t.cpu_s / static_cast<double>(t.rows));
  }
  std::printf(
      "  the rows alone (from memory to /dev/null): %zu rows, %.1f MB; median %.0f ns a "
      "row (cpu), %.0f ns a row (min)\n\n",
      t.rows, static_cast<double>(t.bytes) / 1e6, Median(ns_per_row),
      *std::min_element(ns_per_row.begin(), ns_per_row.end()));
}

}  // namespace

int main(int argc, char** argv) {
  std::string model = "both", only;
  int repetitions = 6;
  const char* tmp = std::getenv("TMPDIR");
  std::string dir = tmp && *tmp ? tmp : "/tmp";
  CLI::App app{
      "The cost of writing the 100 Hz time history: the ARD mission without one, with `--out`'s\n"
      "writer and with the recordings' writer, interleaved (bench/README.md)."};
  app.add_option("--model", model, "Which model's runs")
      ->capture_default_str()
      ->check(CLI::IsMember({"sm1", "sm2", "both"}));
  app.add_option("--repetitions", repetitions, "Rounds of the comparison")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--dir", dir, "Folder for the time histories (each removed after its run)")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  app.add_option("--only", only,
                 "One kind of run (rows: the rows alone, --repetitions times), e.g. for "
                 "instruction counts")
      ->check(CLI::IsMember({"none", "out", "inline", "rows"}));
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  const std::string mission_path = std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml";
  Setup base;
  base.dir = dir;
  try {
    base.mission = std::make_shared<const parasim::mission::Mission>(
        parasim::mission::LoadMission(mission_path));
  } catch (const std::exception& e) {
    Fail(e.what());
  }
  std::vector<Setup> setups;
  if (model == "sm1" || model == "both") setups.push_back(base);
  if (model == "sm2" || model == "both") {
    Setup s = base;
    s.model = sim::ModelKind::kSm2;
    s.label = "SM2";
    setups.push_back(s);
  }
  if (setups.empty()) Fail("--model " + model + ": sm1, sm2 or both");
  for (const Setup& s : setups) {
    if (only == "none" || only == "out" || only == "inline") {
      const Times t = RunOnce(s, only == "none"  ? Output::kNone
                                 : only == "out" ? Output::kBackground
                                                 : Output::kInline);
      std::printf("%s %s: %.3f s wall, %.3f s cpu, %zu rows\n", s.label, only.c_str(), t.wall_s,
                  t.cpu_s, t.rows);
    } else if (only == "rows") {
      std::vector<sim::Sample> samples;
      std::vector<std::string> names;
      RunOnce(s, Output::kNone, &samples, &names);
      for (int i = 0; i < repetitions; ++i) {
        const Times t = RowsOnly(s, samples, names);
        std::printf("%s rows: %.3f s cpu, %zu rows\n", s.label, t.cpu_s, t.rows);
      }
    } else if (only.empty()) {
      Compare(s, repetitions);
      Rows(s, repetitions);
    } else {
      Fail("--only " + only + ": none, out, inline or rows");
    }
  }
  return 0;
}
