// Campaign sessions (session/campaign_session.h) in the manager: their runs give the rows of
// `parasim campaign` (the CLI's own output is the reference), in slices of one output sample
// when the slice is used up, through PAUSE and RESUME; DELETE and shutdown cancel them; the other
// commands are refused; a bad campaign is an error reply naming its line and field.
#include "session/campaign_session.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/campaign_command.h"
#include "session/session_manager.h"
#include "test_utilities/text_files.h"

namespace parasim::session {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kMissionsDir = fs::path(PARASIM_SOURCE_DIR "/config/missions").string();

// Three dispersions of the ballistic check mission: `runs` runs (6 unless told) of about 5000
// output samples each.
std::string Dispersions(int runs = 6) {
  return "runs: " + std::to_string(runs) +
         "\nseed: 7\ndispersions:\n"
         "  - {path: vehicle.mass.mass_kg, normal: {sigma: 10, truncate_sigma: 3}}\n"
         "  - {path: initial_state.flight_path_angle_deg, uniform: {min: 5, max: 15}}\n"
         "  - {path: initial_state.airspeed_m_s, triangular: {min: -5, mode: 0, max: 10}}\n";
}

std::string ServerCampaign(int runs = 6) {
  return std::string("mission: ballistic.yaml\n") + Dispersions(runs);
}

using parasim::test::Lines;
using parasim::test::ReadFile;
using parasim::test::Split;

// What the manager publishes, kept for the test to wait on.
struct RecordingSink : ManagerSink {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<SessionEvent> events;
  std::vector<SessionInfoView> infos;
  std::vector<CampaignProgressView> progress;
  std::vector<std::string> deleted;
  int states = 0;

  void OnState(const std::string&, uint32_t, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    ++states;
  }
  void OnEvent(const SessionInfoView&, const SessionEvent& event, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(event);
    changed.notify_all();
  }
  void OnInfo(const SessionInfoView& info, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    infos.push_back(info);
    changed.notify_all();
  }
  void OnDeleted(const std::string& id, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    deleted.push_back(id);
    changed.notify_all();
  }
  void OnCampaignProgress(const CampaignProgressView& p, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    progress.push_back(p);
    changed.notify_all();
  }
  std::vector<SessionEvent> RunEvents() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<SessionEvent> out;
    for (const SessionEvent& e : events) {
      if (e.kind == EventKind::kRunFinished) out.push_back(e);
    }
    return out;
  }
  template <typename Predicate>
  bool WaitFor(Predicate done, std::chrono::seconds timeout = std::chrono::seconds(120)) {
    std::unique_lock<std::mutex> lock(mutex);
    return changed.wait_for(lock, timeout, [&] { return done(*this); });
  }
  // The campaign "mc"'s latest catalog entry has `status`.
  bool HasStatus(SessionStatus status) const {
    for (auto it = infos.rbegin(); it != infos.rend(); ++it) {
      if (it->session_id == "mc") return it->status == status;
    }
    return false;
  }
  size_t RunsFinished() const {
    size_t n = 0;
    for (const SessionEvent& e : events) n += e.kind == EventKind::kRunFinished;
    return n;
  }
};

class CampaignSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("campaign_session_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The CLI's runs.csv for the same campaign (its mission by absolute path), and with `only`
  // the time history of that run alone.
  std::string CliRows(std::optional<long> only = std::nullopt, int runs = 6) {
    const fs::path file = dir_ / "cli.yaml";
    std::ofstream(file) << "mission: " << kMissionsDir << "/ballistic.yaml\n" << Dispersions(runs);
    app::CampaignOptions o;
    o.campaign_path = file.string();
    o.out_dir = (dir_ / "cli").string();
    o.jobs = 2;
    o.quiet = true;
    o.only = only;
    std::ostringstream out, err;
    EXPECT_EQ(app::RunCampaign(o, out, err), 0) << err.str();
    return ReadFile(fs::path(o.out_dir) /
                    (only ? "run-" + std::to_string(*only) + "-row.csv" : std::string("runs.csv")));
  }

  ManagerOptions Options() {
    ManagerOptions o;
    o.missions_dir = kMissionsDir;
    o.data_dir = (dir_ / "data").string();
    o.worker_threads = 2;
    o.bulk_threads = 1;
    return o;
  }

  static CommandRequest Request(CommandKind kind, const std::string& id) {
    CommandRequest r;
    r.kind = kind;
    r.session_id = id;
    return r;
  }

  static CommandRequest Create(const std::string& id, const std::string& text) {
    CommandRequest r = Request(CommandKind::kCreate, id);
    r.campaign_yaml = text;
    return r;
  }

  // The campaign's runs.csv in its recording folder.
  std::string RecordedRows(const std::string& id, int run_count = 6) {
    const fs::path session_folder = dir_ / "data" / id;
    std::vector<fs::path> runs;
    for (const auto& e : fs::directory_iterator(session_folder)) runs.push_back(e.path());
    EXPECT_EQ(runs.size(), 1u);
    if (runs.empty()) return "";
    EXPECT_EQ(ReadFile(runs[0] / "campaign.yaml"), ServerCampaign(run_count));
    return ReadFile(runs[0] / "runs.csv");
  }

  fs::path dir_;
};

TEST_F(CampaignSessionTest, RunsGiveTheCliRowsWhilePublishingProgressAndEachRunsOutcome) {
  const std::string cli = CliRows();
  RecordingSink sink;
  {
    ManagerOptions o = Options();
    o.slice_wall_s = 0.0005;  // many slices per run: each run is cut and taken up again
    SessionManager manager(o, &sink);
    manager.StartScheduler();
    const CommandResult created = manager.Execute(Create("mc", ServerCampaign()));
    ASSERT_TRUE(created.status.ok()) << created.status.ToString();
    ASSERT_EQ(created.sessions.size(), 1u);
    EXPECT_EQ(created.sessions[0].status, SessionStatus::kCreated);
    EXPECT_EQ(created.sessions[0].mission_name, "ballistic");
    EXPECT_FALSE(created.state.has_value());  // a campaign has no state stream
    // CREATED: nothing runs before START.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(sink.RunEvents().size(), 0u);
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "mc")).status.ok());
    ASSERT_TRUE(
        sink.WaitFor([](RecordingSink& s) { return s.HasStatus(SessionStatus::kFinished); }));
    // LIST shows it, FINISHED.
    const std::vector<SessionInfoView> list = manager.List();
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].status, SessionStatus::kFinished);
  }
  EXPECT_EQ(sink.states, 0);
  EXPECT_EQ(RecordedRows("mc"), cli);  // byte for byte

  // One RUN_FINISHED per run, in run order, with the row's landing point and touchdown.
  const std::vector<std::string> rows = Lines(cli);
  const std::vector<std::string> header = Split(rows[0]);
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::vector<SessionEvent> runs = sink.RunEvents();
  ASSERT_EQ(runs.size(), 6u);
  double north_sum = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::vector<std::string> cells = Split(rows[i + 1]);
    EXPECT_EQ(runs[i].name, "run_" + std::to_string(i));
    EXPECT_EQ(runs[i].sim_time_s, std::strtod(cells[column("ground_time_s")].c_str(), nullptr));
    EXPECT_EQ(runs[i].airspeed_m_s,
              std::strtod(cells[column("touchdown_airspeed_m_s")].c_str(), nullptr));
    EXPECT_EQ(runs[i].load_factor_g,
              std::strtod(cells[column("peak_load_factor_g")].c_str(), nullptr));
    const std::string message = runs[i].message;
    EXPECT_EQ(message.rfind("run=" + std::to_string(i) + " ", 0), 0u) << message;
    EXPECT_NE(message.find(" ground_north_m=" + cells[column("ground_north_m")] + " "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(" ground_east_m=" + cells[column("ground_east_m")] + " "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(" status=ok"), std::string::npos) << message;
    north_sum += std::strtod(cells[column("ground_north_m")].c_str(), nullptr);
  }
  // The last progress: all done, the mean landing point of the rows.
  std::lock_guard<std::mutex> lock(sink.mutex);
  ASSERT_FALSE(sink.progress.empty());
  const CampaignProgressView& last = sink.progress.back();
  EXPECT_EQ(last.status, SessionStatus::kFinished);
  EXPECT_EQ(last.runs_total, 6u);
  EXPECT_EQ(last.runs_done, 6u);
  EXPECT_EQ(last.runs_not_ok, 0u);
  EXPECT_EQ(last.runs_on_ground, 6u);
  EXPECT_EQ(last.current_run, -1);
  EXPECT_NEAR(last.ground_north_mean_m, north_sum / 6, 1e-9 * (1 + std::abs(north_sum)));
  EXPECT_GT(last.ground_north_sigma_m, 0);
  EXPECT_GT(last.ellipse_semi_major_m, 0);
  EXPECT_GT(last.elapsed_wall_s, 0);
  for (size_t k = 1; k < sink.progress.size(); ++k) {
    EXPECT_GT(sink.progress[k].seq, sink.progress[k - 1].seq);
    EXPECT_GE(sink.progress[k].runs_done, sink.progress[k - 1].runs_done);
  }
}

TEST_F(CampaignSessionTest, ASliceUsedUpAdvancesOneOutputSampleAndTheRowsStayTheCliRows) {
  const std::string cli = CliRows();
  // Run 0's time history from the CLI (--only 0): its output samples.
  const std::string only_row = CliRows(0);
  const std::vector<std::string> history = Lines(ReadFile(dir_ / "cli" / "run-0.csv"));
  ASSERT_GT(history.size(), 100u);
  const size_t samples = history.size() - 1;  // without the header

  mission::FileAccess access;
  access.allowed_folders = {kMissionsDir};
  StatusOr<std::unique_ptr<CampaignSession>> made =
      CampaignSession::Create("mc", ServerCampaign(), "campaign.yaml", kMissionsDir, access, "", 1);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  CampaignSession& c = **made;
  ASSERT_TRUE(c.OpenRecording((dir_ / "data").string(), ServerCampaign(), 0).ok());
  ASSERT_TRUE(c.Start(Clock::now()).ok());
  // A deadline already passed: each call does the least it can, one integrator output.
  std::vector<campaign::RunOutcome> finished;
  size_t calls = 0;
  while (finished.empty()) {
    ASSERT_TRUE(c.Continue(Clock::time_point{}, &finished).ok());
    ++calls;
    ASSERT_LT(calls, 10 * samples);
  }
  // The initial sample comes with the first output; the last call finds the end of the run.
  EXPECT_EQ(calls, samples);
  EXPECT_EQ(campaign::RowOf(c.prepared().campaign, finished[0]), Lines(only_row)[1] + "\n");
  // Paused between two samples of run 1, and resumed: the same rows.
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(c.Continue(Clock::time_point{}, &finished).ok());
  ASSERT_TRUE(c.Pause(Clock::now()).ok());
  EXPECT_FALSE(c.wants_slice());
  ASSERT_TRUE(c.Continue(Clock::now() + std::chrono::seconds(1), &finished).ok());
  EXPECT_EQ(finished.size(), 1u);  // paused: nothing more ran
  ASSERT_TRUE(c.Resume(Clock::now()).ok());
  while (c.status() == SessionStatus::kRunning) {
    ASSERT_TRUE(c.Continue(Clock::now() + std::chrono::seconds(1), &finished).ok());
  }
  EXPECT_EQ(c.status(), SessionStatus::kFinished);
  ASSERT_EQ(finished.size(), 6u);
  ASSERT_TRUE(c.CloseRecording().ok());
  EXPECT_EQ(RecordedRows("mc"), cli);
  EXPECT_FALSE(c.Start(Clock::now()).ok());  // FINISHED
}

TEST_F(CampaignSessionTest, PauseStopsTheRunsAndResumeGoesOnToTheSameRows) {
  // 60 runs: with 6, on a loaded machine all ran to their end between the first's event and
  // the PAUSE.
  constexpr int kRuns = 60;
  const std::string cli = CliRows(std::nullopt, kRuns);
  RecordingSink sink;
  {
    SessionManager manager(Options(), &sink);
    manager.StartScheduler();
    ASSERT_TRUE(manager.Execute(Create("mc", ServerCampaign(kRuns))).status.ok());
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "mc")).status.ok());
    ASSERT_TRUE(sink.WaitFor([](RecordingSink& s) { return s.RunsFinished() >= 1; }));
    const CommandResult paused = manager.Execute(Request(CommandKind::kPause, "mc"));
    ASSERT_TRUE(paused.status.ok()) << paused.status.ToString();
    EXPECT_EQ(paused.sessions.at(0).status, SessionStatus::kPaused);
    const size_t at_pause = sink.RunEvents().size();
    ASSERT_LT(at_pause, static_cast<size_t>(kRuns))
        << "the campaign ended before its PAUSE: make it longer";
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(sink.RunEvents().size(), at_pause);  // no run ran while PAUSED
    EXPECT_EQ(manager.Execute(Request(CommandKind::kPause, "mc")).status.code(),
              StatusCode::kFailedPrecondition);
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kResume, "mc")).status.ok());
    ASSERT_TRUE(
        sink.WaitFor([](RecordingSink& s) { return s.HasStatus(SessionStatus::kFinished); }));
    // The status events: RUNNING, PAUSED, RUNNING, FINISHED.
    std::vector<std::string> statuses;
    for (const SessionEvent& e : sink.events) {
      if (e.kind == EventKind::kSessionStatusChanged) statuses.push_back(e.message);
    }
    EXPECT_EQ(statuses, (std::vector<std::string>{"CREATED -> RUNNING", "RUNNING -> PAUSED",
                                                  "PAUSED -> RUNNING", "RUNNING -> FINISHED"}));
    for (size_t k = 1; k < sink.events.size(); ++k) {
      EXPECT_EQ(sink.events[k].seq, sink.events[k - 1].seq + 1);
    }
  }
  EXPECT_EQ(RecordedRows("mc", kRuns), cli);
}

TEST_F(CampaignSessionTest, DeleteCancelsMidRunAndKeepsTheFinishedRows) {
  // 60 runs: on a fast machine 6 ran to their end between the second's event and the DELETE.
  constexpr int kRuns = 60;
  const std::vector<std::string> cli = Lines(CliRows(std::nullopt, kRuns));
  RecordingSink sink;
  SessionManager manager(Options(), &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("mc", ServerCampaign(kRuns))).status.ok());
  ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "mc")).status.ok());
  ASSERT_TRUE(sink.WaitFor([](RecordingSink& s) { return s.RunsFinished() >= 2; }));
  const CommandResult deleted = manager.Execute(Request(CommandKind::kDelete, "mc"));
  ASSERT_TRUE(deleted.status.ok()) << deleted.status.ToString();
  const size_t at_delete = sink.RunEvents().size();
  {
    std::lock_guard<std::mutex> lock(sink.mutex);
    EXPECT_EQ(sink.deleted, std::vector<std::string>{"mc"});
  }
  EXPECT_EQ(manager.session_count(), 0u);
  EXPECT_EQ(manager.Execute(Request(CommandKind::kGet, "mc")).status.code(), StatusCode::kNotFound);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(sink.RunEvents().size(), at_delete);  // nothing ran after the DELETE
  const std::vector<std::string> recorded = Lines(RecordedRows("mc", kRuns));
  ASSERT_EQ(recorded.size(), at_delete + 1);  // the header and the finished runs
  ASSERT_LT(recorded.size(), cli.size());
  for (size_t k = 0; k < recorded.size(); ++k) EXPECT_EQ(recorded[k], cli[k]);
}

TEST_F(CampaignSessionTest, ShutdownCancelsARunningCampaignCleanly) {
  RecordingSink sink;
  {
    SessionManager manager(Options(), &sink);
    manager.StartScheduler();
    ASSERT_TRUE(manager.Execute(Create("mc", ServerCampaign())).status.ok());
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "mc")).status.ok());
    ASSERT_TRUE(sink.WaitFor([](RecordingSink& s) { return s.RunsFinished() >= 1; }));
    manager.Stop();
    EXPECT_EQ(manager.Execute(Request(CommandKind::kGet, "mc")).status.code(),
              StatusCode::kUnavailable);
  }
  // Whole rows only: the header and those of the runs finished before the stop.
  const std::vector<std::string> recorded = Lines(RecordedRows("mc"));
  EXPECT_EQ(recorded.size(), sink.RunEvents().size() + 1);
  const std::string text = RecordedRows("mc");
  EXPECT_EQ(text.back(), '\n');
}

TEST_F(CampaignSessionTest, OtherSessionsAreServedWhileACampaignRuns) {
  RecordingSink sink;
  ManagerOptions o = Options();
  o.worker_threads = 1;
  o.bulk_threads = 1;
  SessionManager manager(o, &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("mc", ServerCampaign())).status.ok());
  CommandRequest lockstep = Request(CommandKind::kCreate, "ls");
  lockstep.mission_name = "ballistic";
  lockstep.clock_mode = ClockMode::kLockstep;
  ASSERT_TRUE(manager.Execute(lockstep).status.ok());
  ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "mc")).status.ok());
  // Steps of the lockstep session while the campaign runs: each answered long before a run of
  // the campaign (hundreds of milliseconds) could end; the bound is loose for a loaded machine,
  // the design's is one slice (5 ms).
  double worst_s = 0;
  for (int k = 0; k < 50; ++k) {
    CommandRequest step = Request(CommandKind::kStep, "ls");
    step.step_samples = 1;
    const auto start = Clock::now();
    ASSERT_TRUE(manager.Execute(step).status.ok());
    worst_s = std::max(worst_s, std::chrono::duration<double>(Clock::now() - start).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::printf("[ latency  ] STEP 1 next to a running campaign: worst %.2f ms\n", worst_s * 1e3);
  EXPECT_LT(worst_s, 0.25);
  // The campaign ran meanwhile, and goes on to its end.
  ASSERT_TRUE(sink.WaitFor([](RecordingSink& s) { return s.HasStatus(SessionStatus::kFinished); }));
}

TEST_F(CampaignSessionTest, SimulationCommandsAreRefusedWithTheReason) {
  RecordingSink sink;
  SessionManager manager(Options(), &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("mc", ServerCampaign())).status.ok());
  for (CommandKind kind :
       {CommandKind::kStep, CommandKind::kRunUntil, CommandKind::kDeploy, CommandKind::kDisreef,
        CommandKind::kRelease, CommandKind::kCutBridle, CommandKind::kSet, CommandKind::kReset,
        CommandKind::kCheckpoint, CommandKind::kFire}) {
    CommandRequest r = Request(kind, "mc");
    r.step_samples = 1;
    r.parachute = "main";
    const CommandResult result = manager.Execute(r);
    EXPECT_EQ(result.status.code(), StatusCode::kFailedPrecondition) << protocol::IdlName(kind);
    EXPECT_NE(result.status.message().find("'mc' is a campaign (6 runs of mission 'ballistic')"),
              std::string::npos)
        << result.status.message();
    EXPECT_NE(result.status.message().find(protocol::IdlName(kind)), std::string::npos);
  }
  // Still CREATED, and GET answers with its catalog entry.
  const CommandResult got = manager.Execute(Request(CommandKind::kGet, "mc"));
  ASSERT_TRUE(got.status.ok());
  EXPECT_EQ(got.sessions.at(0).status, SessionStatus::kCreated);
  EXPECT_EQ(manager.Execute(Create("mc", ServerCampaign())).status.code(),
            StatusCode::kAlreadyExists);
}

TEST_F(CampaignSessionTest, ABadCampaignIsAnErrorReplyNamingItsLineAndField) {
  RecordingSink sink;
  ManagerOptions o = Options();
  o.max_mission_yaml_bytes = 4096;
  SessionManager manager(o, &sink);
  manager.StartScheduler();
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"mission: ballistic.yaml\nruns: 4\nseed: 1\ndispersions:\n"
       "  - {path: vehicle.mass.mass_kg, normal: {sigma: -1}}\n",
       "campaign.yaml:5: dispersions[0].normal.sigma: must be >= 0"},
      {"mission: ballistic.yaml\nruns: 4\nseed: 1\ndispersions:\n"
       "  - {path: vehicle.mass.nothing, normal: {sigma: 1}}\n",
       "campaign.yaml:5: path: 'vehicle.mass.nothing': the mission has no 'vehicle.mass.nothing'"},
      {"mission: ballistic.yaml\nrunz: 4\n",
       "campaign.yaml:2: runz: unknown key; allowed: mission, runs"},
      {"mission: [unclosed\n", "campaign.yaml:"},
      // Outside the server's folders, whether or not the file exists: one message.
      {"mission: ../../../../../../etc/hostname\nruns: 1\nseed: 1\ndispersions:\n"
       "  - {path: a, normal: {sigma: 1}}\n",
       "campaign.yaml:1: mission: '../../../../../../etc/hostname' is outside the folders this "
       "server reads missions from"},
      {"mission: /nonexistent/ard.yaml\nruns: 1\nseed: 1\ndispersions:\n"
       "  - {path: a, normal: {sigma: 1}}\n",
       "campaign.yaml:1: mission: '/nonexistent/ard.yaml' is outside the folders"},
      {"mission: ballistic.yaml\nruns: 1\nseed: 1\ndispersions:\n"
       "  - path: wind.profile\n    choice: {files: [../../../../../../etc/hostname]}\n",
       "is outside the folders this server reads missions from"},
      {"mission: nothing_here.yaml\nruns: 1\nseed: 1\ndispersions:\n"
       "  - {path: a, normal: {sigma: 1}}\n",
       "nothing_here.yaml"},
  };
  for (const Case& c : cases) {
    const CommandResult result = manager.Execute(Create("bad", c.text));
    EXPECT_EQ(result.status.code(), StatusCode::kInvalidArgument) << c.text;
    EXPECT_NE(result.status.message().find(c.expected), std::string::npos)
        << result.status.message();
    EXPECT_EQ(manager.session_count(), 0u);  // the id is free again
  }
  const CommandResult too_big = manager.Execute(Create("big", std::string(5000, '#')));
  EXPECT_EQ(too_big.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(too_big.status.message().find("campaign_yaml is 5000 bytes"), std::string::npos);
  EXPECT_TRUE(sink.infos.empty());  // nothing was published for them
}

}  // namespace
}  // namespace parasim::session
