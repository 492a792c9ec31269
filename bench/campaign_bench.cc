// Monte Carlo campaigns (bench/README.md, "Campaigns"): runs per hour of `parasim campaign` on
// the ARD campaign (config/campaigns/ard_dispersions.yaml) for SM1 and SM2 with 1 and 2 jobs, and
// what the campaign machinery costs against the runs alone. For each model, interleaved (the
// order rotating) and repeated:
//   runs alone  the campaign's sampled missions, built before the clock starts, simulated one
//               after another on one thread with no output: the single-run speed of one core
//   jobs 1, 2   app::RunCampaign as `parasim campaign --jobs J --quiet` runs it: sampling, the
//               mission's YAML dispersed, emitted and loaded (its tables read), the run, the
//               outcomes, runs.csv, runs.h5 and summary.md written
// The machinery's cost is 1 - (runs alone CPU s) / (jobs 1 CPU s). Target: under 5 %.
//
//   parasim_campaign_bench [--runs 1000] [--models sm1,sm2] [--repetitions 2] [--campaign FILE]
//   parasim_campaign_bench --only alone|campaign --model sm1 --runs 20 [--jobs 1]
//       one kind of measurement, once, with callgrind's instrumentation on around it alone: for
//       instruction counts, `valgrind --tool=callgrind --instr-atstart=no` (bench/README.md)
// The campaign's outputs go to a temporary folder under $TMPDIR (else /tmp), removed after.
#include <time.h>
#include <unistd.h>
#include <valgrind/callgrind.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/campaign_command.h"
#include "bench_cli.h"
#include "campaign/campaign.h"
#include "common/text_file.h"
#include "mission/mission_loader.h"
#include "sim/simulation.h"

#ifndef PARASIM_SOURCE_DIR
#error "PARASIM_SOURCE_DIR must name the source tree (see bench/CMakeLists.txt)"
#endif

namespace {

namespace fs = std::filesystem;
namespace sim = parasim::sim;
using Clock = std::chrono::steady_clock;

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Times {
  double wall_s = 0, cpu_s = 0;
};

// A copy of the campaign file in `dir` with `runs` replaced and the mission's path made absolute
// (it is relative to the campaign file); removed by the caller.
std::string CampaignWithRuns(const std::string& path, int runs, const std::string& dir) {
  YAML::Node doc = YAML::LoadFile(path);
  doc["runs"] = runs;
  const fs::path mission(doc["mission"].as<std::string>());
  if (mission.is_relative()) {
    doc["mission"] = (fs::absolute(path).parent_path() / mission).lexically_normal().string();
  }
  const std::string copy = dir + ".campaign.yaml";
  YAML::Emitter out;
  out << doc;
  FILE* f = std::fopen(copy.c_str(), "w");
  if (f == nullptr || std::fputs(out.c_str(), f) < 0 || std::fclose(f) != 0) {
    std::fprintf(stderr, "cannot write %s\n", copy.c_str());
    std::exit(1);
  }
  return copy;
}

// The campaign's missions as RunCampaign builds them (campaign_command.cc, RunOne), built once.
std::vector<std::shared_ptr<const parasim::mission::Mission>> SampledMissions(
    const std::string& campaign_path, int* refused) {
  const parasim::campaign::Campaign campaign = parasim::campaign::LoadCampaign(campaign_path);
  const YAML::Node base = YAML::Load(parasim::ReadRegularTextFile(
      campaign.mission_path, parasim::kMaxMissionFileBytes, "mission file"));
  const std::string base_dir = fs::path(campaign.mission_path).parent_path().string();
  std::vector<std::shared_ptr<const parasim::mission::Mission>> missions;
  *refused = 0;
  for (int i = 0; i < campaign.runs; ++i) {
    try {
      std::vector<double> values;
      const YAML::Node doc = parasim::campaign::ApplyRun(
          campaign, base, parasim::campaign::SampleRun(campaign, static_cast<std::uint64_t>(i)),
          &values);
      YAML::Emitter emitter;
      emitter.SetDoublePrecision(17);
      emitter << doc;
      missions.push_back(std::make_shared<const parasim::mission::Mission>(
          parasim::mission::LoadMissionFromString(emitter.c_str(), "run", base_dir)));
    } catch (const std::exception&) {
      ++*refused;  // the campaign records it as failed; nothing to simulate
    }
  }
  return missions;
}

Times RunAlone(const std::vector<std::shared_ptr<const parasim::mission::Mission>>& missions,
               sim::ModelKind model, bool callgrind) {
  const auto wall0 = Clock::now();
  const double cpu0 = ProcessCpuSeconds();
  if (callgrind) CALLGRIND_START_INSTRUMENTATION;
  double simulated_s = 0;
  for (const auto& m : missions) {
    sim::SimulationOptions options;
    options.model = model;
    sim::Simulation simulation(m, options);
    (void)simulation.Run([](const sim::Sample&) {});
    simulated_s += simulation.current().time_s;
  }
  if (callgrind) CALLGRIND_STOP_INSTRUMENTATION;
  Times t{std::chrono::duration<double>(Clock::now() - wall0).count(), ProcessCpuSeconds() - cpu0};
  if (simulated_s <= 0) std::fprintf(stderr, "no time simulated\n");
  return t;
}

Times RunCampaign(const std::string& campaign_path, const std::string& model, int jobs,
                  const std::string& dir, bool callgrind) {
  parasim::app::CampaignOptions o;
  o.campaign_path = campaign_path;
  o.out_dir = dir;
  o.model = model;
  o.jobs = jobs;
  o.quiet = true;
  std::ostringstream out, err;
  const auto wall0 = Clock::now();
  const double cpu0 = ProcessCpuSeconds();
  if (callgrind) CALLGRIND_START_INSTRUMENTATION;
  const int code = parasim::app::RunCampaign(o, out, err);
  if (callgrind) CALLGRIND_STOP_INSTRUMENTATION;
  Times t{std::chrono::duration<double>(Clock::now() - wall0).count(), ProcessCpuSeconds() - cpu0};
  if (code != 0 && code != 3) {  // 3: some runs failed, as a campaign may
    std::fprintf(stderr, "campaign exited %d: %s\n", code, err.str().c_str());
    std::exit(1);
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return t;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each model's lines as they come, into a file too
  int runs = 1000, repetitions = 2, jobs = 1;
  std::vector<std::string> model_list = {"sm1", "sm2"};
  std::string only,
      campaign = std::string(PARASIM_SOURCE_DIR) + "/config/campaigns/ard_dispersions.yaml";
  CLI::App app{
      "Monte Carlo campaigns: runs per hour of `parasim campaign` on the ARD campaign, and what\n"
      "the campaign machinery costs against the runs alone (bench/README.md, \"Campaigns\")."};
  app.add_option("--runs", runs, "Runs of the campaign")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_option("--models,--model", model_list, "Models, in this order")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::IsMember({"sm1", "sm2"}));
  app.add_option("--repetitions", repetitions, "Rounds of the interleaved comparison")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--campaign", campaign, "The campaign file")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_option("--only", only,
                 "One kind of measurement, once, with callgrind's instrumentation on around it "
                 "alone (the first model of --models)")
      ->check(CLI::IsMember({"alone", "campaign"}));
  app.add_option("--jobs", jobs, "Jobs of the campaign run, with --only campaign")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = std::string(tmp != nullptr && *tmp ? tmp : "/tmp") +
                          "/parasim_campaign_bench_" + std::to_string(getpid());
  const std::string path = CampaignWithRuns(campaign, runs, dir);
  struct Remove {
    std::string path;
    ~Remove() { std::remove(path.c_str()); }
  } remove_copy{path};

  if (!only.empty()) {
    const sim::ModelKind model =
        model_list.front() == "sm2" ? sim::ModelKind::kSm2 : sim::ModelKind::kSm1;
    Times t;
    if (only == "alone") {
      int refused = 0;
      const auto missions = SampledMissions(path, &refused);
      t = RunAlone(missions, model, true);
    } else {  // campaign
      t = RunCampaign(path, model_list.front(), jobs, dir, true);
    }
    std::printf("%s %s, %d runs: %.3f s wall, %.3f s CPU\n", only.c_str(),
                model_list.front().c_str(), runs, t.wall_s, t.cpu_s);
    return 0;
  }

  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::printf(
      "campaign %s, %d runs per measurement, %d repetition(s), interleaved; "
      "load average at the start %.2f\n",
      campaign.c_str(), runs, repetitions, load[0]);
  std::printf("%-5s %-10s %10s %10s %12s %14s\n", "model", "kind", "wall s", "CPU s", "runs/h",
              "runs/CPU-h");
  for (const std::string& m : model_list) {
    const sim::ModelKind model = m == "sm2" ? sim::ModelKind::kSm2 : sim::ModelKind::kSm1;
    // The campaign file's model is overridden, as --model does; the missions are the same.
    int refused = 0;
    const auto missions = SampledMissions(path, &refused);
    std::map<std::string, std::vector<double>> wall, cpu;
    const char* kinds[] = {"alone", "jobs 1", "jobs 2"};
    for (int r = 0; r < repetitions; ++r) {
      for (int k = 0; k < 3; ++k) {
        const int kind = (k + r) % 3;  // the order rotates
        Times t =
            kind == 0 ? RunAlone(missions, model, false) : RunCampaign(path, m, kind, dir, false);
        wall[kinds[kind]].push_back(t.wall_s);
        cpu[kinds[kind]].push_back(t.cpu_s);
      }
    }
    for (const char* kind : kinds) {
      const double w = Median(wall[kind]), c = Median(cpu[kind]);
      std::printf("%-5s %-10s %10.2f %10.2f %12.0f %14.0f\n", m.c_str(), kind, w, c,
                  runs / w * 3600.0, runs / c * 3600.0);
    }
    const double alone_cpu = Median(cpu["alone"]), one_cpu = Median(cpu["jobs 1"]);
    const double one_wall = Median(wall["jobs 1"]), two_wall = Median(wall["jobs 2"]);
    std::printf(
        "%-5s machinery: %.1f %% of jobs 1's CPU time (target < 5 %%); per core %.1f %% "
        "of the runs alone; 1 -> 2 jobs: %.2fx the runs per hour (%d of %d runs "
        "refused by the mission loader, not simulated alone)\n",
        m.c_str(), 100.0 * (1.0 - alone_cpu / one_cpu), 100.0 * alone_cpu / one_cpu,
        one_wall / two_wall, refused, runs);
  }
  getloadavg(load, 3);
  std::printf("load average at the end %.2f\n", load[0]);
  return 0;
}
