// A Monte Carlo campaign inside the real parasim-server, created, started and watched by real
// parasim-ctl processes over DDS on loopback (a domain of this test process's own): each run's
// outcome and the recorded runs.csv are those of `parasim campaign` for the same file, and a bad
// campaign file is an error reply naming its line and field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "test_utilities/text_files.h"

namespace parasim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kCtlExe = PARASIM_CTL_EXE;
const std::string kParasimExe = PARASIM_EXE;
const std::string kSource = PARASIM_SOURCE_DIR;

// 6 runs of the ballistic check mission (a few hundred ms each).
constexpr char kDispersions[] =
    "runs: 6\nseed: 20261224\ndispersions:\n"
    "  - {path: vehicle.mass.mass_kg, normal: {sigma: 10, truncate_sigma: 3}}\n"
    "  - {path: initial_state.flight_path_angle_deg, uniform: {min: 5, max: 15}}\n"
    "  - {path: initial_state.airspeed_m_s, triangular: {min: -5, mode: 0, max: 10}}\n";

using parasim::test::Lines;
using parasim::test::ReadFile;
using parasim::test::Split;

// The text of a JSON member's value in a one-line object (numbers, or a string's contents).
std::string Member(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  const size_t at = json.find(tag);
  if (at == std::string::npos) return "";
  size_t from = at + tag.size();
  if (json[from] == '"') {
    const size_t end = json.find('"', from + 1);
    return json.substr(from + 1, end - from - 1);
  }
  const size_t end = json.find_first_of(",}", from);
  return json.substr(from, end - from);
}

class CampaignServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("parasim_campaign_it_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    id_ = "mc" + std::to_string(getpid());
    domain_ = testing::TestDomain(0);
    server_ = std::make_unique<testing::Process>(
        std::vector<std::string>{kServerExe, "--loopback", "--domain", std::to_string(domain_),
                                 "--server-id", id_, "--data-dir", (dir_ / "data").string(),
                                 "--log-level", "info"},
        (dir_ / "server.log").string());
    ASSERT_TRUE(server_->WaitForLog("ready", 20s)) << server_->Log();
  }
  void TearDown() override {
    if (server_) {
      server_->Terminate();
      const std::optional<int> code = server_->Wait(20s);
      EXPECT_TRUE(code.has_value()) << server_->Log();
      if (code) {
        EXPECT_EQ(*code, 0) << server_->Log();
      }
    }
    fs::remove_all(dir_);
  }

  std::vector<std::string> Ctl(std::vector<std::string> args) {
    std::vector<std::string> argv = {kCtlExe,    "--loopback", "--domain",  std::to_string(domain_),
                                     "--server", id_,          "--timeout", "10"};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  // Runs parasim-ctl to its end: its exit code and output.
  int RunCtl(const std::vector<std::string>& args, const std::string& name, std::string* log) {
    testing::Process p(Ctl(args), (dir_ / (name + ".log")).string());
    const std::optional<int> code = p.Wait(60s);
    *log = p.Log();
    return code ? *code : -1;
  }

  fs::path dir_;
  std::string id_;
  int domain_ = 0;
  std::unique_ptr<testing::Process> server_;
};

TEST_F(CampaignServerTest, ACampaignRunsInTheServerToTheRowsOfTheCli) {
  // The same campaign for the CLI (its mission by path) and for the server (by its missions
  // folder, config/missions).
  const fs::path cli_file = dir_ / "cli.yaml";
  std::ofstream(cli_file) << "mission: " << kSource << "/config/missions/ballistic.yaml\n"
                          << kDispersions;
  const fs::path server_file = dir_ / "mc.yaml";
  std::ofstream(server_file) << "mission: ballistic.yaml\n" << kDispersions;
  {
    testing::Process cli(
        {kParasimExe, "campaign", cli_file.string(), "--out", (dir_ / "cli").string(), "-q"},
        (dir_ / "cli.log").string());
    const std::optional<int> code = cli.Wait(120s);
    ASSERT_TRUE(code.has_value()) << cli.Log();
    ASSERT_EQ(*code, 0) << cli.Log();
  }
  const std::string cli_rows = ReadFile(dir_ / "cli" / "runs.csv");
  const std::vector<std::string> rows = Lines(cli_rows);
  ASSERT_EQ(rows.size(), 7u);

  std::string log;
  ASSERT_EQ(RunCtl({"create", "--campaign", server_file.string(), "--id", "mc"}, "create", &log), 0)
      << log;
  EXPECT_NE(log.find("CREATED"), std::string::npos) << log;
  // A campaign takes no simulation command: refused with the reason.
  EXPECT_EQ(RunCtl({"step", "mc"}, "step", &log), 1) << log;
  EXPECT_NE(log.find("FAILED_PRECONDITION"), std::string::npos) << log;
  EXPECT_NE(log.find("'mc' is a campaign (6 runs of mission 'ballistic')"), std::string::npos)
      << log;

  // A second client process watches it from before the START to its end.
  testing::Process watch(Ctl({"--json", "progress", "mc", "--wait", "--runs"}),
                         (dir_ / "watch.log").string());
  ASSERT_TRUE(watch.WaitForLog("\"stream\":\"progress\"", 20s)) << watch.Log();
  ASSERT_EQ(RunCtl({"start", "mc"}, "start", &log), 0) << log;
  const std::optional<int> watched = watch.Wait(180s);
  ASSERT_TRUE(watched.has_value()) << watch.Log();
  ASSERT_EQ(*watched, 0) << watch.Log();

  // Every run's outcome as it finished: the CLI's row's landing point and touchdown, exactly.
  const std::vector<std::string> header = Split(rows[0]);
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::vector<std::string> progress, runs;
  for (const std::string& line : Lines(watch.Log())) {
    if (line.find("\"stream\":\"progress\"") != std::string::npos) progress.push_back(line);
    if (line.find("\"kind\":\"RUN_FINISHED\"") != std::string::npos) runs.push_back(line);
  }
  ASSERT_EQ(runs.size(), 6u) << watch.Log();
  std::vector<bool> seen(6, false);
  for (const std::string& run : runs) {
    const long index = std::atol(Member(run, "run_index").c_str());
    ASSERT_GE(index, 0);
    ASSERT_LT(index, 6);
    seen[static_cast<size_t>(index)] = true;
    const std::vector<std::string> cells = Split(rows[static_cast<size_t>(index) + 1]);
    for (const char* name : {"ground_north_m", "ground_east_m", "touchdown_v_down_m_s",
                             "touchdown_airspeed_m_s", "ground_time_s", "peak_load_factor_g"}) {
      EXPECT_EQ(std::strtod(Member(run, name).c_str(), nullptr),
                std::strtod(cells[column(name)].c_str(), nullptr))
          << name << " of run " << index << ": " << run;
    }
    EXPECT_EQ(Member(run, "status"), "ok");
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), 6);
  ASSERT_FALSE(progress.empty());
  const std::string& last = progress.back();
  EXPECT_EQ(Member(last, "status"), "FINISHED") << last;
  EXPECT_EQ(Member(last, "runs_done"), "6");
  EXPECT_EQ(Member(last, "runs_total"), "6");
  EXPECT_EQ(Member(last, "runs_not_ok"), "0");
  double north_mean = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    north_mean += std::strtod(Split(rows[i])[column("ground_north_m")].c_str(), nullptr) / 6;
  }
  EXPECT_NEAR(std::strtod(Member(last, "ground_north_mean_m").c_str(), nullptr), north_mean,
              1e-9 * (1 + std::abs(north_mean)));

  // The recording: runs.csv byte for byte the CLI's, and the campaign file sent.
  const fs::path session_folder = dir_ / "data" / "mc";
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(session_folder)) folders.push_back(e.path());
  ASSERT_EQ(folders.size(), 1u);
  EXPECT_EQ(ReadFile(folders[0] / "runs.csv"), cli_rows);
  EXPECT_EQ(ReadFile(folders[0] / "campaign.yaml"), ReadFile(server_file));
  // summary.md (and runs.h5) from it: the CLI's --merge of the run folder gives the CLI's own.
  {
    testing::Process merge({kParasimExe, "campaign", cli_file.string(), "--out",
                            (dir_ / "merged").string(), "--merge", folders[0].string(), "-q"},
                           (dir_ / "merge.log").string());
    const std::optional<int> code = merge.Wait(60s);
    ASSERT_TRUE(code.has_value()) << merge.Log();
    ASSERT_EQ(*code, 0) << merge.Log();
    EXPECT_EQ(ReadFile(dir_ / "merged" / "summary.md"), ReadFile(dir_ / "cli" / "summary.md"));
    EXPECT_EQ(ReadFile(dir_ / "merged" / "runs.csv"), cli_rows);
  }

  // LIST shows it FINISHED; DELETE removes it.
  ASSERT_EQ(RunCtl({"list"}, "list", &log), 0) << log;
  EXPECT_NE(log.find("FINISHED"), std::string::npos) << log;
  ASSERT_EQ(RunCtl({"delete", "mc"}, "delete", &log), 0) << log;
}

TEST_F(CampaignServerTest, ABadCampaignFileIsAnErrorReplyNamingItsLineAndField) {
  const fs::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "mission: ballistic.yaml\nruns: 4\nseed: 1\ndispersions:\n"
                     << "  - {path: vehicle.mass.mass_kg, normal: {sigma: -1}}\n";
  std::string log;
  EXPECT_EQ(RunCtl({"create", "--campaign", bad.string()}, "bad", &log), 1) << log;
  EXPECT_NE(log.find("INVALID_ARGUMENT"), std::string::npos) << log;
  EXPECT_NE(log.find("bad.yaml:5: dispersions[0].normal.sigma: must be >= 0"), std::string::npos)
      << log;
  // A base mission outside the server's folders: one message, whether or not the file exists.
  const fs::path outside = dir_ / "outside.yaml";
  std::ofstream(outside) << "mission: " << kSource << "/CMakeLists.txt\nruns: 4\nseed: 1\n"
                         << "dispersions:\n  - {path: a, normal: {sigma: 1}}\n";
  EXPECT_EQ(RunCtl({"create", "--campaign", outside.string()}, "outside", &log), 1) << log;
  EXPECT_NE(log.find("outside.yaml:1: mission: "), std::string::npos) << log;
  EXPECT_NE(log.find("is outside the folders this server reads missions from"), std::string::npos)
      << log;
  // The server is still there and holds no session.
  ASSERT_EQ(RunCtl({"list"}, "list", &log), 0) << log;
  EXPECT_NE(log.find("no sessions"), std::string::npos) << log;
}

}  // namespace
}  // namespace parasim
