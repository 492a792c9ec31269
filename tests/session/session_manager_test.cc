#include "session/session_manager.h"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "mission/mission_loader.h"
#include "sim/results.h"
#include "sim/simulation.h"
#include "test_utilities/text_files.h"

namespace parasim::session {
namespace {

struct CountingSink : ManagerSink {
  std::mutex mutex;
  std::map<std::string, int> states, infos;
  std::vector<std::string> deleted;
  std::map<std::string, SessionStatus> last_status;
  void OnState(const std::string& session_id, uint32_t, const std::vector<std::string>&,
               const sim::Sample&, uint64_t, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    ++states[session_id];
  }
  void OnEvent(const SessionInfoView&, const SessionEvent&, int64_t) override {}
  void OnInfo(const SessionInfoView& info, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    ++infos[info.session_id];
    last_status[info.session_id] = info.status;
  }
  void OnDeleted(const std::string& id, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    deleted.push_back(id);
  }
};

using parasim::test::ReadFile;

// The run folders of a session's recording folder, in name order (that is, in start order).
std::vector<std::string> RunFolders(const std::string& session_folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(session_folder, ec)) {
    out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every path below `folder`, recursively (symbolic links not followed).
std::vector<std::string> Tree(const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(folder, ec)) {
    out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

int DataLines(const std::string& csv) {
  std::istringstream lines(ReadFile(csv));
  std::string line;
  int count = -1;  // the header
  while (std::getline(lines, line)) ++count;
  return count;
}

// Keeps every event of every session.
struct EventSink : ManagerSink {
  std::mutex mutex;
  std::vector<SessionEvent> events;
  void OnState(const std::string&, uint32_t, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {}
  void OnEvent(const SessionInfoView&, const SessionEvent& event, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(event);
  }
  void OnInfo(const SessionInfoView&, int64_t) override {}
  void OnDeleted(const std::string&, int64_t) override {}
  std::vector<SessionEvent> Named(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<SessionEvent> out;
    for (const SessionEvent& e : events) {
      if (e.name == name) out.push_back(e);
    }
    return out;
  }
  bool SeqIncreasesByOne() {
    std::lock_guard<std::mutex> lock(mutex);
    for (size_t i = 1; i < events.size(); ++i) {
      if (events[i].seq != events[i - 1].seq + 1) return false;
    }
    return true;
  }
};

ManagerOptions Options(const std::string& data_dir = "") {
  ManagerOptions o;
  o.missions_dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  o.data_dir = data_dir;
  o.max_sessions = 3;
  return o;
}

CommandRequest Create(const std::string& id, ClockMode mode = ClockMode::kLockstep) {
  CommandRequest r;
  r.kind = CommandKind::kCreate;
  r.session_id = id;
  r.mission_name = "ard";
  r.clock_mode = mode;
  return r;
}

CommandRequest Simple(CommandKind kind, const std::string& id) {
  CommandRequest r;
  r.kind = kind;
  r.session_id = id;
  return r;
}

TEST(SessionManagerTest, CreateListGetDeleteWithCanonicalCodes) {
  CountingSink sink;
  SessionManager manager(Options(), &sink);
  CommandResult a = manager.Execute(Create("a"));
  ASSERT_TRUE(a.status.ok()) << a.status.ToString();
  EXPECT_EQ(a.session_id, "a");
  ASSERT_EQ(a.sessions.size(), 1u);
  EXPECT_EQ(a.sessions[0].mission_name, "ARD");
  EXPECT_EQ(a.sessions[0].status, SessionStatus::kCreated);
  EXPECT_EQ(manager.Execute(Create("a")).status.code(), StatusCode::kAlreadyExists);
  CommandResult automatic = manager.Execute(Create(""));
  ASSERT_TRUE(automatic.status.ok());
  EXPECT_EQ(automatic.session_id, "s1");
  ASSERT_TRUE(manager.Execute(Create("c")).status.ok());
  const CommandResult full = manager.Execute(Create("d"));
  EXPECT_EQ(full.status.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(full.status.message().find("maximum of 3"), std::string::npos);
  EXPECT_EQ(manager.Execute(Simple(CommandKind::kList, "")).sessions.size(), 3u);
  const CommandResult got = manager.Execute(Simple(CommandKind::kGet, "a"));
  ASSERT_TRUE(got.status.ok());
  ASSERT_TRUE(got.state.has_value());
  EXPECT_DOUBLE_EQ(got.state->altitude_m, 13994);
  EXPECT_EQ(manager.Execute(Simple(CommandKind::kGet, "zz")).status.code(), StatusCode::kNotFound);
  ASSERT_TRUE(manager.Execute(Simple(CommandKind::kDelete, "a")).status.ok());
  EXPECT_EQ(sink.deleted, std::vector<std::string>{"a"});
  EXPECT_EQ(manager.Execute(Simple(CommandKind::kGet, "a")).status.code(), StatusCode::kNotFound);
  EXPECT_EQ(manager.session_count(), 2u);
}

// The hil role's rule (docs/security.md): a sender with own_sessions_only commands only the
// sessions its principal created; LIST and GET are not refused; without the flag (an operator,
// or security off) every session may be commanded.
TEST(SessionManagerTest, OwnSessionsOnlyCommandsOnlySessionsOfTheSamePrincipal) {
  CountingSink sink;
  SessionManager manager(Options(), &sink);
  auto as = [](CommandRequest r, const std::string& principal, bool own_only) {
    r.principal = principal;
    r.own_sessions_only = own_only;
    return r;
  };
  ASSERT_TRUE(manager.Execute(as(Create("op"), "operator-key", false)).status.ok());
  ASSERT_TRUE(manager.Execute(as(Create("hil"), "hil-key", true)).status.ok());
  // The hil on the operator's session: refused before it is queued; the session is untouched.
  for (CommandKind kind : {CommandKind::kStart, CommandKind::kStep, CommandKind::kSet,
                           CommandKind::kReset, CommandKind::kDelete}) {
    const CommandResult r = manager.Execute(as(Simple(kind, "op"), "hil-key", true));
    EXPECT_EQ(r.status.code(), StatusCode::kPermissionDenied) << IdlName(kind);
    EXPECT_NE(r.status.message().find("created by another identity"), std::string::npos);
    EXPECT_EQ(r.session_id, "op");
  }
  const CommandResult got = manager.Execute(as(Simple(CommandKind::kGet, "op"), "hil-key", true));
  ASSERT_TRUE(got.status.ok());
  ASSERT_EQ(got.sessions.size(), 1u);
  EXPECT_EQ(got.sessions[0].status, SessionStatus::kCreated);
  EXPECT_EQ(manager.Execute(as(Simple(CommandKind::kList, ""), "hil-key", true)).sessions.size(),
            2u);
  // Another principal with the same restriction may not command the hil's session either, and
  // an empty principal matches nothing (not even a session created without one).
  EXPECT_EQ(manager.Execute(as(Simple(CommandKind::kStart, "hil"), "hil2-key", true)).status.code(),
            StatusCode::kPermissionDenied);
  ASSERT_TRUE(manager.Execute(Create("anon")).status.ok());
  EXPECT_EQ(manager.Execute(as(Simple(CommandKind::kStart, "anon"), "", true)).status.code(),
            StatusCode::kPermissionDenied);
  // Its own session: everything; a session that does not exist is NOT_FOUND, as for anyone.
  EXPECT_TRUE(manager.Execute(as(Simple(CommandKind::kStart, "hil"), "hil-key", true)).status.ok());
  EXPECT_EQ(manager.Execute(as(Simple(CommandKind::kStart, "zz"), "hil-key", true)).status.code(),
            StatusCode::kNotFound);
  // Without the restriction the hil's session is anybody's to command.
  EXPECT_TRUE(
      manager.Execute(as(Simple(CommandKind::kDelete, "hil"), "operator-key", false)).status.ok());
  EXPECT_TRUE(manager.Execute(Simple(CommandKind::kStart, "op")).status.ok());
}

// The ARD mission's text with its capsule table path replaced by `table`.
std::string ArdWithCapsuleTable(const std::string& table) {
  std::string text = ReadFile(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml");
  const std::string from = "table: ../aero/ard_capsule.csv";
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  return text.replace(at, from.size(), "table: " + table);
}

TEST(SessionManagerTest, InlineMissionsReadTablesOnlyFromTheServersFolders) {
  ManagerOptions options = Options();
  options.table_dirs = {std::string(PARASIM_SOURCE_DIR) + "/config/aero"};
  SessionManager manager(options, nullptr);
  CommandRequest r = Create("inline");
  r.mission_name = "mine";
  // The shipped mission as text: its tables lie in the configured folders.
  r.mission_yaml = ArdWithCapsuleTable("../aero/ard_capsule.csv");
  const CommandResult inside = manager.Execute(r);
  EXPECT_TRUE(inside.status.ok()) << inside.status.ToString();

  const std::string allowed =
      options.missions_dir + ", " + std::string(PARASIM_SOURCE_DIR) + "/config/aero";
  auto refused = [&](const std::string& table) {
    CommandRequest c = Create("x");
    c.mission_name = "mine";
    c.mission_yaml = ArdWithCapsuleTable(table);
    const CommandResult result = manager.Execute(c);
    EXPECT_EQ(result.status.code(), StatusCode::kInvalidArgument);
    return result.status.message();
  };
  const std::string passwd = refused("/etc/passwd");
  const std::string missing = refused("/etc/no_such_file_here");
  const std::string tail =
      "` is outside the folders this server reads missions from; allowed: "
      "files under " +
      allowed;
  EXPECT_NE(passwd.find("mine.yaml:"), std::string::npos) << passwd;
  EXPECT_NE(passwd.find("vehicle.aerodynamics.table: table path `/etc/passwd" + tail),
            std::string::npos)
      << passwd;
  // The same bytes whether the file exists or not, and nothing of its content.
  EXPECT_EQ(passwd.substr(passwd.find("` is outside")),
            missing.substr(missing.find("` is outside")));
  EXPECT_EQ(passwd.find("root"), std::string::npos) << passwd;
  // `..` out of the folders, and a sibling folder of the source tree.
  EXPECT_NE(refused("../../CMakeLists.txt").find("table path `../../CMakeLists.txt" + tail),
            std::string::npos);
  EXPECT_NE(refused("../validation/../../README.md").find(tail), std::string::npos);
  EXPECT_EQ(manager.session_count(), 1u);
}

TEST(SessionManagerTest, BadMissionsAreInvalidArgumentOrNotFound) {
  SessionManager manager(Options(), nullptr);
  CommandRequest r = Create("x");
  r.mission_name = "no_such_mission";
  const CommandResult missing = manager.Execute(r);
  EXPECT_EQ(missing.status.code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status.message().find("known: "), std::string::npos);
  EXPECT_NE(missing.status.message().find("ard"), std::string::npos);
  r.mission_name = "../etc/passwd";
  EXPECT_EQ(manager.Execute(r).status.code(), StatusCode::kInvalidArgument);
  r.mission_name = "mine";
  r.mission_yaml = "name: broken\nvehicle: {mass: {mass_kg: -1}}\n";
  const CommandResult bad = manager.Execute(r);
  EXPECT_EQ(bad.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status.message().find("mine.yaml:"), std::string::npos) << bad.status.message();
  r.mission_yaml = ReadFile(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ballistic.yaml");
  EXPECT_TRUE(manager.Execute(r).status.ok());  // inline text works
  r.session_id = "bad id!";
  EXPECT_EQ(manager.Execute(r).status.code(), StatusCode::kInvalidArgument);
  // A name the wire cannot carry (string<64>) is refused, with the words of the client's check,
  // rather than cut in every catalog entry.
  r.session_id = "long_name";
  const std::string long_name(70, 'n');
  r.mission_yaml.replace(r.mission_yaml.find("name: ballistic"), 15, "name: " + long_name);
  const CommandResult too_long = manager.Execute(r);
  EXPECT_EQ(too_long.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(too_long.status.message().find(
                "the mission's name is 70 characters long; the wire type allows at most 64"),
            std::string::npos)
      << too_long.status.message();
  EXPECT_EQ(manager.session_count(), 1u);
}

TEST(SessionManagerTest, StartPhasesOfAnyBurstAreSpreadOverThePeriod) {
  // Any n consecutive STARTs (wherever the sequence is) leave no gap wider than 3/n between
  // neighbouring phases around the period: sessions started together do not tick together.
  for (uint64_t first : {uint64_t{0}, uint64_t{1}, uint64_t{12345}}) {
    for (int n : {2, 3, 10, 100, 500, 1000}) {
      std::vector<double> phases;
      for (int i = 0; i < n; ++i) {
        const double p = SpreadPhase(first + static_cast<uint64_t>(i));
        ASSERT_GE(p, 0.0);
        ASSERT_LT(p, 1.0);
        phases.push_back(p);
      }
      std::sort(phases.begin(), phases.end());
      double widest = 1.0 - phases.back() + phases.front();  // the gap across 1 -> 0
      for (int i = 1; i < n; ++i) widest = std::max(widest, phases[i] - phases[i - 1]);
      EXPECT_LT(widest, 3.0 / n) << n << " starts from the " << first << "th";
    }
  }
}

TEST(SessionManagerTest, SchedulerRunsRealTimeSessionsConcurrently) {
  CountingSink sink;
  ManagerOptions options = Options();
  SessionManager manager(options, &sink);
  manager.StartScheduler();
  std::chrono::steady_clock::time_point a_started;
  for (const char* id : {"a", "b"}) {
    CommandRequest r = Create(id, ClockMode::kRealTime);
    r.time_scale = 10;
    ASSERT_TRUE(manager.Execute(r).status.ok());
    if (std::string(id) == "a") a_started = std::chrono::steady_clock::now();
    ASSERT_TRUE(manager.Execute(Simple(CommandKind::kStart, id)).status.ok());
  }
  ASSERT_TRUE(manager.Execute(Create("lock")).status.ok());  // lockstep: does not move
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const CommandResult a = manager.Execute(Simple(CommandKind::kGet, "a"));
  const double a_elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - a_started).count();
  const CommandResult b = manager.Execute(Simple(CommandKind::kGet, "b"));
  const CommandResult l = manager.Execute(Simple(CommandKind::kGet, "lock"));
  // At 10x: ten times the wall time since its START, never ahead of it (generous lower bound
  // for a loaded machine).
  EXPECT_GT(a.state->time_s, 3.0);
  EXPECT_LT(a.state->time_s, 10 * a_elapsed_s + 0.05);
  EXPECT_GT(b.state->time_s, 3.0);
  EXPECT_EQ(l.state->time_s, 0.0);
  ASSERT_TRUE(manager.Execute(Simple(CommandKind::kPause, "a")).status.ok());
  const double frozen = manager.Execute(Simple(CommandKind::kGet, "a")).state->time_s;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(manager.Execute(Simple(CommandKind::kGet, "a")).state->time_s, frozen);
  EXPECT_GT(manager.Execute(Simple(CommandKind::kGet, "b")).state->time_s, b.state->time_s);
  manager.Stop();
}

TEST(SessionManagerTest, RecordsEverySampleAndEventToTheDataDirectory) {
  const std::string dir = ::testing::TempDir() + "/parasim_recording_test";
  std::filesystem::remove_all(dir);
  {
    SessionManager manager(Options(dir), nullptr);
    ASSERT_TRUE(manager.Execute(Create("rec")).status.ok());
    CommandRequest step = Simple(CommandKind::kStep, "rec");
    step.step_samples = 500;
    ASSERT_TRUE(manager.Execute(step).status.ok());
    manager.Stop();
  }
  const std::vector<std::string> runs = RunFolders(dir + "/rec");
  ASSERT_EQ(runs.size(), 1u);
  const std::string run = runs[0];
  EXPECT_NE(run.find("-run-1"), std::string::npos) << run;
  const std::string state = ReadFile(run + "/state.csv");
  std::istringstream lines(state);
  std::string line;
  int count = 0;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("time_s,north_m", 0), 0u);
  while (std::getline(lines, line)) ++count;
  EXPECT_EQ(count, 501);  // t = 0 and 500 samples at 100 Hz, whatever the stream rate
  const std::string events = ReadFile(run + "/events.csv");
  EXPECT_NE(events.find("drogue_snatch"), std::string::npos);
  EXPECT_NE(events.find("cover_separation"), std::string::npos);
  // Each event with its kind and parachute (the drogue is snatched at 3.34 s, its stage 1
  // filled by 3.8 s).
  EXPECT_EQ(events.rfind("seq,sim_time_s,wall_time_ns,name,kind,parachute,altitude_m,", 0), 0u);
  EXPECT_NE(events.find("\"drogue.deployed\",parachute_deployed,\"drogue\","), std::string::npos)
      << events;
  EXPECT_NE(events.find("\"drogue.stage1_peak_load\",peak_load,\"drogue\","), std::string::npos);
  EXPECT_NE(events.find("\"cover_separation\",timeline,\"\","), std::string::npos);
  EXPECT_NE(ReadFile(run + "/session.yaml").find("mission: \"ARD\""), std::string::npos);
  EXPECT_EQ(state.back(), '\n');  // closed on a whole row
}

// With checkpoints by configuration, the run folder holds the latest one (checkpoint.txt,
// replaced whole): restored onto the mission, it goes on exactly as the session did, row for row
// of the recording.
TEST(SessionManagerTest, PeriodicCheckpointsNextToTheRecordingContinueItExactly) {
  const std::string dir = ::testing::TempDir() + "/parasim_checkpoint_test";
  std::filesystem::remove_all(dir);
  ManagerOptions options = Options(dir);
  options.limits.checkpoint_interval_s = 10;
  {
    SessionManager manager(options, nullptr);
    ASSERT_TRUE(manager.Execute(Create("ck")).status.ok());
    CommandRequest step = Simple(CommandKind::kStep, "ck");
    step.step_samples = 2550;  // 25.5 s: checkpoints at 10 and 20 s
    const CommandResult r = manager.Execute(step);
    ASSERT_TRUE(r.status.ok()) << r.status.ToString();
    manager.Stop();
  }
  const std::vector<std::string> runs = RunFolders(dir + "/ck");
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(runs[0] + "/.checkpoint.txt.tmp"));
  const std::string blob = ReadFile(runs[0] + "/checkpoint.txt");
  const StatusOr<sim::SimulationState> state = sim::DecodeCheckpoint(blob);
  ASSERT_TRUE(state.ok()) << state.status().ToString();
  EXPECT_NEAR(state->t_s, 20.0, 1e-9);  // the latest
  auto mission = std::make_shared<const mission::Mission>(
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
  StatusOr<std::unique_ptr<sim::Simulation>> restored = sim::Simulation::Restore(mission, blob);
  ASSERT_TRUE(restored.ok()) << restored.status().ToString();
  const sim::TimeHistory recorded = sim::ReadTimeHistoryCsv(runs[0] + "/state.csv");
  ASSERT_EQ(recorded.samples.size(), 2551u);
  size_t row = 2000;
  ASSERT_EQ(recorded.samples[row].time_s, (*restored)->current().time_s);
  while (++row < recorded.samples.size()) {
    ASSERT_TRUE((*restored)->Advance().ok());
    const sim::Sample& a = recorded.samples[row];
    const sim::Sample& b = (*restored)->current();
    ASSERT_EQ(a.time_s, b.time_s);
    ASSERT_EQ(a.altitude_m, b.altitude_m) << a.time_s;
    ASSERT_EQ(a.q_deg_s, b.q_deg_s) << a.time_s;
    ASSERT_EQ(a.parachutes[0].riser_force_N, b.parachutes[0].riser_force_N) << a.time_s;
  }
}

TEST(SessionManagerTest, HostileSessionIdsAreRefusedAndNothingIsWrittenOutsideTheDataDirectory) {
  const std::string top = ::testing::TempDir() + "/parasim_hostile_ids";
  std::filesystem::remove_all(top);
  const std::string dir = top + "/data";
  std::filesystem::create_directories(dir);
  {
    SessionManager manager(Options(dir), nullptr);
    using namespace std::string_literals;
    for (const std::string& id :
         std::vector<std::string>{"..", ".", "...", "../x", "a/b", "a\\b", ".hidden", "a\0b"s,
                                  std::string(65, 'a'), "s\xc3\xa9", "/etc", "~"}) {
      const CommandResult r = manager.Execute(Create(id));
      EXPECT_EQ(r.status.code(), StatusCode::kInvalidArgument) << r.status.ToString();
      EXPECT_NE(r.status.message().find("invalid session id"), std::string::npos)
          << r.status.message();
    }
    EXPECT_EQ(manager.session_count(), 0u);
    manager.Stop();
  }
  EXPECT_EQ(Tree(top), std::vector<std::string>{dir});
}

TEST(SessionManagerTest, ASymlinkedSessionFolderIsNotFollowedAndTheSessionRunsUnrecorded) {
  const std::string top = ::testing::TempDir() + "/parasim_symlinked_session";
  std::filesystem::remove_all(top);
  const std::string dir = top + "/data", outside = top + "/outside";
  std::filesystem::create_directories(dir);
  std::filesystem::create_directories(outside);
  std::filesystem::create_directory_symlink(outside, dir + "/evil");
  EventSink sink;
  {
    SessionManager manager(Options(dir), &sink);
    ASSERT_TRUE(manager.Execute(Create("evil")).status.ok());
    CommandRequest step = Simple(CommandKind::kStep, "evil");
    step.step_samples = 10;
    EXPECT_TRUE(manager.Execute(step).status.ok());
    manager.Stop();
  }
  EXPECT_TRUE(Tree(outside).empty());
  const std::vector<SessionEvent> failed = sink.Named("recording_failed");
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].kind, EventKind::kSessionFault);
  EXPECT_NE(failed[0].message.find("not a plain folder"), std::string::npos) << failed[0].message;
  EXPECT_TRUE(sink.SeqIncreasesByOne());
}

TEST(SessionManagerTest, TwoServerLifetimesWithTheSameSessionIdsKeepBothRecordings) {
  const std::string dir = ::testing::TempDir() + "/parasim_two_lifetimes";
  std::filesystem::remove_all(dir);
  // The same wall clock for both lifetimes: the run folders' names collide and must not clash.
  ManagerOptions options = Options(dir);
  options.clock = [] { return int64_t{1766351642} * 1000000000; };  // 2025-12-21T21:14:02Z
  for (int lifetime = 1; lifetime <= 2; ++lifetime) {
    SessionManager manager(options, nullptr);
    ASSERT_TRUE(manager.Execute(Create("rec")).status.ok());
    ASSERT_TRUE(manager.Execute(Create("")).status.ok());  // the automatic "s1"
    CommandRequest step = Simple(CommandKind::kStep, "rec");
    step.step_samples = 10 * lifetime;
    ASSERT_TRUE(manager.Execute(step).status.ok());
    manager.Stop();
  }
  // The second lifetime numbers its runs above the first's (rec 1, s1 2): 3 and 4.
  const std::vector<std::string> runs = RunFolders(dir + "/rec");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0], dir + "/rec/20251221T211402Z-run-1");
  EXPECT_EQ(runs[1], dir + "/rec/20251221T211402Z-run-3");
  EXPECT_EQ(DataLines(runs[0] + "/state.csv"), 11);  // t = 0 and 10 samples
  EXPECT_EQ(DataLines(runs[1] + "/state.csv"), 21);
  EXPECT_EQ(RunFolders(dir + "/s1"),
            (std::vector<std::string>{dir + "/s1/20251221T211402Z-run-2",
                                      dir + "/s1/20251221T211402Z-run-4"}));
}

TEST(SessionManagerTest, ARunFolderNameThatIsTakenGetsTheNextFreeName) {
  // Run numbers do not repeat, so only another writer (a second server on the same data
  // directory) can have taken a name: the exclusive mkdir then moves on to the next.
  const std::string dir = ::testing::TempDir() + "/parasim_taken_run_folder";
  std::filesystem::remove_all(dir);
  const auto mission = std::make_shared<const mission::Mission>(
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
  StatusOr<std::unique_ptr<Session>> session = Session::Create(
      "rec", mission, SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, {}, nullptr, 0);
  ASSERT_TRUE(session.ok()) << session.status().ToString();
  const int64_t wall_ns = int64_t{1766351642} * 1000000000;  // 2025-12-21T21:14:02Z
  for (int i = 0; i < 3; ++i) {
    Recorder recorder;
    ASSERT_TRUE(recorder.Open(dir, **session, 7, wall_ns).ok());
    ASSERT_TRUE(recorder.Finish().ok());
  }
  EXPECT_EQ(RunFolders(dir + "/rec"), (std::vector<std::string>{
                                          dir + "/rec/20251221T211402Z-run-7",
                                          dir + "/rec/20251221T211402Z-run-7-2",
                                          dir + "/rec/20251221T211402Z-run-7-3",
                                      }));
  EXPECT_EQ(HighestRecordedRun(dir), 7u);
}

TEST(SessionManagerTest, RunFolderNamesParseToTheirRunNumber) {
  EXPECT_EQ(RunOfFolderName("20251221T211402Z-run-1"), 1u);
  EXPECT_EQ(RunOfFolderName("20251221T211402Z-run-42-3"), 42u);
  EXPECT_EQ(RunOfFolderName("unknown-time-run-9"), 9u);
  EXPECT_EQ(RunOfFolderName("run-5"), 5u);  // older servers
  EXPECT_EQ(RunOfFolderName("20251221T211402Z-run-4294967295"), 4294967295u);
  for (const char* not_a_run :
       {"", "run-", "20251221T211402Z-run-", "20251221T211402Z-run-x", "20251221T211402Z-run-1-",
        "20251221T211402Z-run-1-x", "20251221T211402Z-run-4294967296", "state.csv", "s1"}) {
    EXPECT_EQ(RunOfFolderName(not_a_run), std::nullopt) << not_a_run;
  }
}

TEST(SessionManagerTest, HighestRecordedRunReadsEverySessionFolderAndNothingElse) {
  const std::string top = ::testing::TempDir() + "/parasim_highest_run";
  std::filesystem::remove_all(top);
  const std::string dir = top + "/data";
  EXPECT_EQ(HighestRecordedRun(dir), 0u);  // no data directory yet
  EXPECT_EQ(HighestRecordedRun(""), 0u);
  for (const char* run : {"a/20251221T211402Z-run-3", "a/20251221T211403Z-run-12-2",
                          "b/20251221T211404Z-run-7", "b/notes", "c"}) {
    std::filesystem::create_directories(dir + "/" + run);
  }
  std::ofstream(dir + "/stray-run-99") << "a file at the top is no session folder\n";
  // A linked session folder is refused by the recorder: what it points to is not counted.
  std::filesystem::create_directories(top + "/elsewhere/20251221T211402Z-run-500");
  std::filesystem::create_directory_symlink(top + "/elsewhere", dir + "/linked");
  EXPECT_EQ(HighestRecordedRun(dir), 12u);
}

// Keeps the run, seq and wall time of every state the sink was given.
struct StreamSink : ManagerSink {
  struct Streamed {
    std::string session_id;
    uint32_t run;
    uint64_t seq;
    int64_t wall_ns;
    sim::Sample sample;
  };
  std::mutex mutex;
  std::vector<Streamed> states;
  std::vector<SessionEvent> events;
  void OnState(const std::string& session_id, uint32_t run, const std::vector<std::string>&,
               const sim::Sample& sample, uint64_t seq, int64_t wall_ns) override {
    std::lock_guard<std::mutex> lock(mutex);
    states.push_back({session_id, run, seq, wall_ns, sample});
  }
  void OnEvent(const SessionInfoView& info, const SessionEvent& event, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(info.run, event.run) << event.name;
    events.push_back(event);
  }
  void OnInfo(const SessionInfoView&, int64_t) override {}
  void OnDeleted(const std::string&, int64_t) override {}
  Streamed Last() {
    std::lock_guard<std::mutex> lock(mutex);
    return states.back();
  }
  size_t count() {
    std::lock_guard<std::mutex> lock(mutex);
    return states.size();
  }
};

TEST(SessionManagerTest, RunNumbersNeverRepeatForASessionIdAndSeqRestartsWithEachSession) {
  const std::string dir = ::testing::TempDir() + "/parasim_run_numbers";
  std::filesystem::remove_all(dir);
  StreamSink sink;
  CommandRequest step = Simple(CommandKind::kStep, "s1");
  step.step_samples = 10;
  std::vector<uint32_t> runs;
  uint64_t seq_before_reset = 0;
  {
    SessionManager manager(Options(dir), &sink);
    EXPECT_EQ(manager.last_run(), 0u);
    // CREATE s1, STEP, DELETE, CREATE s1 again, STEP, RESET.
    for (int lifetime = 0; lifetime < 2; ++lifetime) {
      const CommandResult created = manager.Execute(Create("s1"));
      ASSERT_TRUE(created.status.ok()) << created.status.ToString();
      ASSERT_EQ(created.sessions.size(), 1u);
      runs.push_back(created.sessions[0].run);
      EXPECT_EQ(created.state_run, runs.back());
      EXPECT_EQ(created.state_seq, 1u) << "seq starts at 1 with every CREATE";
      const CommandResult stepped = manager.Execute(step);
      ASSERT_TRUE(stepped.status.ok()) << stepped.status.ToString();
      EXPECT_EQ(stepped.state_run, runs.back());
      EXPECT_GT(stepped.state_seq, 1u);
      seq_before_reset = stepped.state_seq;
      if (lifetime == 0) {
        ASSERT_TRUE(manager.Execute(Simple(CommandKind::kDelete, "s1")).status.ok());
      }
    }
    const CommandResult reset = manager.Execute(Simple(CommandKind::kReset, "s1"));
    ASSERT_TRUE(reset.status.ok()) << reset.status.ToString();
    runs.push_back(reset.sessions[0].run);
    EXPECT_EQ(reset.state_run, runs.back());
    EXPECT_GT(reset.state_seq, seq_before_reset) << "seq goes on across a RESET";
    EXPECT_EQ(manager.last_run(), runs.back());
    manager.Stop();
  }
  // A restart on the same data directory goes on above them.
  {
    SessionManager manager(Options(dir), &sink);
    EXPECT_EQ(manager.last_run(), runs.back());
    const CommandResult created = manager.Execute(Create("s1"));
    ASSERT_TRUE(created.status.ok()) << created.status.ToString();
    runs.push_back(created.sessions[0].run);
    EXPECT_EQ(created.state_seq, 1u);
    manager.Stop();
  }
  EXPECT_EQ(runs, (std::vector<uint32_t>{1, 2, 3, 4}));
  // Every streamed state and event carries the run it belongs to, and (run, seq) only grows.
  for (size_t i = 1; i < sink.states.size(); ++i) {
    const StreamSink::Streamed& a = sink.states[i - 1];
    const StreamSink::Streamed& b = sink.states[i];
    EXPECT_TRUE(b.run > a.run || (b.run == a.run && b.seq == a.seq + 1))
        << "state " << i << ": run " << a.run << " seq " << a.seq << " -> run " << b.run << " seq "
        << b.seq;
  }
  for (size_t i = 1; i < sink.events.size(); ++i) {
    const SessionEvent& a = sink.events[i - 1];
    const SessionEvent& b = sink.events[i];
    EXPECT_TRUE(b.run > a.run || (b.run == a.run && b.seq == a.seq + 1))
        << b.name << ": run " << a.run << " seq " << a.seq << " -> run " << b.run << " seq "
        << b.seq;
  }
  // One recording folder per run, named with it, and its session.yaml says which.
  const std::vector<std::string> folders = RunFolders(dir + "/s1");
  ASSERT_EQ(folders.size(), 4u);
  for (size_t i = 0; i < folders.size(); ++i) {
    const std::string suffix = "-run-" + std::to_string(runs[i]);
    EXPECT_EQ(folders[i].substr(folders[i].size() - suffix.size()), suffix) << folders[i];
    EXPECT_NE(
        ReadFile(folders[i] + "/session.yaml").find("\nrun: " + std::to_string(runs[i]) + "\n"),
        std::string::npos)
        << folders[i];
  }
}

TEST(SessionManagerTest, WithoutADataDirectoryRunsStillNeverRepeatWithinAServer) {
  SessionManager manager(Options(), nullptr);
  std::vector<uint32_t> runs;
  for (int i = 0; i < 3; ++i) {
    const CommandResult created = manager.Execute(Create("s1"));
    ASSERT_TRUE(created.status.ok()) << created.status.ToString();
    runs.push_back(created.sessions[0].run);
    ASSERT_TRUE(manager.Execute(Simple(CommandKind::kDelete, "s1")).status.ok());
  }
  // Another session in between takes a number of its own.
  ASSERT_TRUE(manager.Execute(Create("other")).status.ok());
  const CommandResult again = manager.Execute(Create("s1"));
  runs.push_back(again.sessions[0].run);
  EXPECT_EQ(runs, (std::vector<uint32_t>{1, 2, 3, 5}));
  manager.Stop();
}

TEST(SessionManagerTest, AReplysStateIsTheStreamsLatestSampleWithItsWallTime) {
  StreamSink sink;
  ManagerOptions options = Options();
  // A wall clock that moves on at every reading: a reply stamped at its own time would differ.
  auto wall_ns = std::make_shared<std::atomic<int64_t>>(int64_t{1766351642} * 1000000000);
  options.clock = [wall_ns] { return wall_ns->fetch_add(1000000) + 1000000; };
  SessionManager manager(options, &sink);
  ASSERT_TRUE(manager.Execute(Create("g")).status.ok());
  CommandRequest step = Simple(CommandKind::kStep, "g");
  step.step_samples = 7;
  const CommandResult stepped = manager.Execute(step);
  ASSERT_TRUE(stepped.status.ok());
  const StreamSink::Streamed last = sink.Last();
  const size_t streamed = sink.count();
  for (const CommandResult& r : {stepped, manager.Execute(Simple(CommandKind::kGet, "g")),
                                 manager.Execute(Simple(CommandKind::kGet, "g"))}) {
    ASSERT_TRUE(r.status.ok()) << r.status.ToString();
    ASSERT_TRUE(r.state.has_value());
    EXPECT_EQ(r.state_run, last.run);
    EXPECT_EQ(r.state_seq, last.seq);
    EXPECT_EQ(r.state_wall_time_ns, last.wall_ns);
    EXPECT_EQ(r.state->time_s, last.sample.time_s);
    EXPECT_EQ(r.state->altitude_m, last.sample.altitude_m);
    EXPECT_EQ(r.state->v_down_m_s, last.sample.v_down_m_s);
  }
  EXPECT_EQ(sink.count(), streamed) << "a GET publishes nothing";
  EXPECT_NEAR(last.sample.time_s, 0.07, 1e-9);
  // A refused command carries the stream's latest too, and publishes nothing.
  CommandRequest deploy = Simple(CommandKind::kDeploy, "g");
  deploy.parachute = "nothing";
  const CommandResult refused = manager.Execute(deploy);
  EXPECT_EQ(refused.status.code(), StatusCode::kNotFound);
  ASSERT_TRUE(refused.state.has_value());
  EXPECT_EQ(refused.state_seq, last.seq);
  EXPECT_EQ(refused.state_wall_time_ns, last.wall_ns);
  EXPECT_EQ(sink.count(), streamed);
  manager.Stop();
}

TEST(SessionManagerTest, EveryRunOfASessionHasItsOwnFolder) {
  const std::string dir = ::testing::TempDir() + "/parasim_runs";
  std::filesystem::remove_all(dir);
  {
    SessionManager manager(Options(dir), nullptr);
    ASSERT_TRUE(manager.Execute(Create("r")).status.ok());
    ASSERT_TRUE(manager.Execute(Simple(CommandKind::kReset, "r")).status.ok());
    manager.Stop();
  }
  const std::vector<std::string> runs = RunFolders(dir + "/r");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_NE(runs[0].find("-run-1"), std::string::npos) << runs[0];
  EXPECT_NE(runs[1].find("-run-2"), std::string::npos) << runs[1];
}

TEST(SessionManagerTest, ARecordingThatCannotBeOpenedIsReportedAndTheSessionRunsOn) {
  // A data directory under a regular file: no folder can be made there, even by root.
  const std::string top = ::testing::TempDir() + "/parasim_unrecordable";
  std::filesystem::remove_all(top);
  std::filesystem::create_directories(top);
  std::ofstream(top + "/file") << "a regular file\n";
  EventSink sink;
  SessionManager manager(Options(top + "/file/data"), &sink);
  ASSERT_TRUE(manager.Execute(Create("u")).status.ok());
  CommandRequest step = Simple(CommandKind::kStep, "u");
  step.step_samples = 20;
  const CommandResult stepped = manager.Execute(step);
  ASSERT_TRUE(stepped.status.ok()) << stepped.status.ToString();
  EXPECT_NEAR(stepped.state->time_s, 0.2, 1e-9);
  const std::vector<SessionEvent> failed = sink.Named("recording_failed");
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].kind, EventKind::kSessionFault);
  EXPECT_NE(failed[0].message.find(top + "/file/data"), std::string::npos) << failed[0].message;
  EXPECT_NE(failed[0].message.find("keeps running"), std::string::npos) << failed[0].message;
  EXPECT_TRUE(sink.SeqIncreasesByOne());
  // A RESET tries again (and fails again, and says so again).
  ASSERT_TRUE(manager.Execute(Simple(CommandKind::kReset, "u")).status.ok());
  EXPECT_EQ(sink.Named("recording_failed").size(), 2u);
  manager.Stop();
}

// A round Earth's session records the geodetic columns as `parasim run --out` writes them, and
// every number reads back as the identical double (the last row is the reply's state).
TEST(SessionManagerTest, ARoundEarthRecordingHasTheGeodeticColumnsAndReadsBackExactly) {
  const std::string dir = ::testing::TempDir() + "/parasim_geodetic_recording";
  std::filesystem::remove_all(dir);
  CommandResult stepped;
  {
    SessionManager manager(Options(dir), nullptr);
    CommandRequest create = Create("geo");
    create.mission_name.clear();
    create.mission_yaml = ReadFile(std::string(PARASIM_SOURCE_DIR) +
                                   "/config/validation/nesc_06_sphere_with_drag.yaml");
    ASSERT_TRUE(manager.Execute(create).status.ok());
    CommandRequest step = Simple(CommandKind::kStep, "geo");
    step.step_samples = 20;
    stepped = manager.Execute(step);
    manager.Stop();
  }
  ASSERT_TRUE(stepped.status.ok()) << stepped.status.ToString();
  ASSERT_TRUE(stepped.state.has_value());
  const std::vector<std::string> runs = RunFolders(dir + "/geo");
  ASSERT_EQ(runs.size(), 1u);
  const sim::TimeHistory h = sim::ReadTimeHistoryCsv(runs[0] + "/state.csv");
  ASSERT_EQ(h.samples.size(), 21u);  // t = 0 and 20 samples
  const sim::Sample& last = h.samples.back();
  EXPECT_TRUE(last.has_geodetic);
  for (const auto& [got, want] : {std::pair{last.time_s, stepped.state->time_s},
                                  std::pair{last.altitude_m, stepped.state->altitude_m},
                                  std::pair{last.v_down_m_s, stepped.state->v_down_m_s},
                                  std::pair{last.latitude_deg, stepped.state->latitude_deg},
                                  std::pair{last.longitude_deg, stepped.state->longitude_deg}}) {
    EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << got << " read, " << want << " sent";
  }
  EXPECT_NE(last.longitude_deg, 0.0);  // the Earth turns under the falling sphere
}

TEST(SessionManagerTest, AFailingWriteIsReportedAndTheRecordingEndsOnAWholeRow) {
  // A file size limit makes writes fail with EFBIG whoever runs the test (root included).
  const std::string dir = ::testing::TempDir() + "/parasim_write_failure";
  std::filesystem::remove_all(dir);
  constexpr rlim_t kLimitBytes = 64 * 1024;
  rlimit before{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
  if (before.rlim_max != RLIM_INFINITY && before.rlim_max < kLimitBytes) GTEST_SKIP();
  EventSink sink;
  CommandResult stepped;
  {
    SessionManager manager(Options(dir), &sink);
    ASSERT_TRUE(manager.Execute(Create("w")).status.ok());
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = before;
    limited.rlim_cur = kLimitBytes;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
    CommandRequest step = Simple(CommandKind::kStep, "w");
    step.step_samples = 2000;  // far more than 64 KiB of rows
    stepped = manager.Execute(step);
    manager.Stop();
    setrlimit(RLIMIT_FSIZE, &before);
    std::signal(SIGXFSZ, old_handler);
  }
  ASSERT_TRUE(stepped.status.ok()) << stepped.status.ToString();
  EXPECT_NEAR(stepped.state->time_s, 20, 1e-9);
  const std::vector<SessionEvent> failed = sink.Named("recording_failed");
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_NE(failed[0].message.find("state.csv"), std::string::npos) << failed[0].message;
  EXPECT_NE(failed[0].message.find(std::strerror(EFBIG)), std::string::npos) << failed[0].message;
  const std::vector<std::string> runs = RunFolders(dir + "/w");
  ASSERT_EQ(runs.size(), 1u);
  const std::string state = ReadFile(runs[0] + "/state.csv");
  ASSERT_FALSE(state.empty());
  EXPECT_EQ(state.back(), '\n');  // the rows that made it are whole
  EXPECT_LE(state.size(), kLimitBytes);
}

// Which runs a restarted server offers back (docs/checkpoints.md): the newest run of each session
// id with a checkpoint, unless it ended (finished, faulted, reset, deleted, declined); a stop of
// the server ends nothing. Offered ids are not free until RESTOREd or DELETEd.
TEST(SessionManagerTest, OnlyRunsCutOffByTheServersEndAreOfferedBack) {
  const std::string dir = ::testing::TempDir() + "/parasim_offers_test";
  std::filesystem::remove_all(dir);
  ManagerOptions options = Options(dir);
  options.max_sessions = 8;
  options.limits.checkpoint_interval_s = 1;
  auto step = [](const std::string& id, int samples) {
    CommandRequest r = Simple(CommandKind::kStep, id);
    r.step_samples = samples;
    return r;
  };
  uint32_t cut_run = 0;
  {
    SessionManager manager(options, nullptr);
    for (const char* id : {"cut", "reset", "deleted", "done", "never"}) {
      ASSERT_TRUE(manager.Execute(Create(id)).status.ok()) << id;
    }
    cut_run = manager.Execute(step("cut", 250)).sessions.at(0).run;
    ASSERT_TRUE(manager.Execute(step("reset", 250)).status.ok());
    ASSERT_TRUE(
        manager.Execute(Simple(CommandKind::kReset, "reset")).status.ok());  // no checkpoint yet
    ASSERT_TRUE(manager.Execute(step("deleted", 250)).status.ok());
    ASSERT_TRUE(manager.Execute(Simple(CommandKind::kDelete, "deleted")).status.ok());
    CommandRequest ground = Simple(CommandKind::kRunUntil, "done");
    ground.until.kind = protocol::UntilKind::kAltitude;
    ground.until.value = -1e9;
    ASSERT_TRUE(manager.Execute(ground).status.ok());
    manager.Stop();  // "never" never reached a checkpoint
  }
  SessionManager restarted(options, nullptr);
  std::vector<SessionInfoView> listed = restarted.List();
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].session_id, "cut");
  EXPECT_EQ(listed[0].status, SessionStatus::kOffered);
  EXPECT_EQ(listed[0].run, cut_run);
  EXPECT_NEAR(listed[0].sim_time_s, 2.0, 1e-9);  // the latest of the checkpoints at 1 and 2 s
  EXPECT_EQ(restarted.Execute(Create("cut")).status.code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(restarted.Execute(step("cut", 1)).status.code(), StatusCode::kFailedPrecondition);
  const CommandResult get = restarted.Execute(Simple(CommandKind::kGet, "cut"));
  EXPECT_TRUE(get.status.ok());
  EXPECT_FALSE(get.state.has_value());
  // An automatic id skips it.
  CommandRequest automatic = Create("");
  const CommandResult a = restarted.Execute(automatic);
  ASSERT_TRUE(a.status.ok());
  EXPECT_NE(a.session_id, "cut");
  // Taken back: a new run, PAUSED at 2 s, that steps on.
  CommandRequest restore = Simple(CommandKind::kRestore, "cut");
  const CommandResult r = restarted.Execute(restore);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_EQ(r.sessions.at(0).status, SessionStatus::kPaused);
  EXPECT_GT(r.sessions.at(0).run, cut_run);
  ASSERT_TRUE(r.state.has_value());
  EXPECT_NEAR(r.state->time_s, 2.0, 1e-9);
  EXPECT_NEAR(restarted.Execute(step("cut", 10)).state->time_s, 2.1, 1e-9);
  EXPECT_EQ(restarted.Execute(restore).status.code(), StatusCode::kAlreadyExists);
  restarted.Stop();
  // The journal names the runs that ended, and why.
  std::ifstream journal(dir + "/ended_runs.txt");
  std::stringstream text;
  text << journal.rdbuf();
  for (const char* why : {" reset reset", " deleted deleted", " done finished"}) {
    EXPECT_NE(text.str().find(why), std::string::npos) << why << " in:\n" << text.str();
  }
}

// The hil rule for offers (docs/security.md): a run offered back after a restart keeps the
// principal that created its session (session.yaml's owner), and only that principal, or a client
// without the restriction (an operator), may RESTORE or DELETE it. The restored session stays the
// owner's, whoever took it back, across further restarts.
TEST(SessionManagerTest, AnOfferedRunIsItsOwnersUnderTheHilRule) {
  const std::string dir = ::testing::TempDir() + "/parasim_offer_owner_test";
  std::filesystem::remove_all(dir);
  ManagerOptions options = Options(dir);
  options.max_sessions = 8;
  options.limits.checkpoint_interval_s = 1;
  auto as = [](CommandRequest r, const std::string& principal, bool own_only) {
    r.principal = principal;
    r.own_sessions_only = own_only;
    return r;
  };
  auto step = [](const std::string& id) {
    CommandRequest r = Simple(CommandKind::kStep, id);
    r.step_samples = 150;  // past the checkpoint at 1 s
    return r;
  };
  uint32_t op_run = 0, hil_run = 0;
  {
    SessionManager manager(options, nullptr);
    ASSERT_TRUE(manager.Execute(as(Create("hil"), "hil-key", true)).status.ok());
    ASSERT_TRUE(manager.Execute(as(Create("op"), "operator-key", false)).status.ok());
    ASSERT_TRUE(manager.Execute(Create("anon")).status.ok());
    hil_run = manager.Execute(as(step("hil"), "hil-key", true)).sessions.at(0).run;
    op_run = manager.Execute(as(step("op"), "operator-key", false)).sessions.at(0).run;
    ASSERT_TRUE(manager.Execute(step("anon")).status.ok());
    manager.Stop();  // ends no run: all three are offered back
  }
  // The owner is in the run's session.yaml; a session created without a principal has none.
  StatusOr<RecordedRun> recorded = FindRecordedRun(dir, hil_run);
  ASSERT_TRUE(recorded.ok()) << recorded.status().ToString();
  EXPECT_EQ(recorded->owner, "hil-key");
  EXPECT_NE(ReadFile(recorded->folder + "/session.yaml").find("owner: \"hil-key\"\n"),
            std::string::npos);
  ASSERT_TRUE(FindRecordedRun(dir, op_run).ok());
  EXPECT_EQ(FindRecordedRun(dir, op_run)->owner, "operator-key");

  uint32_t restored_run = 0;
  {
    SessionManager restarted(options, nullptr);
    ASSERT_EQ(restarted.List().size(), 3u);
    // Another hil may neither take nor decline the hil's offer, nor one of no known owner; GET
    // is anybody's. Refused offers stay OFFERED.
    for (CommandKind kind : {CommandKind::kRestore, CommandKind::kDelete}) {
      for (const char* id : {"hil", "anon", "op"}) {
        const CommandResult r = restarted.Execute(as(Simple(kind, id), "hil2-key", true));
        EXPECT_EQ(r.status.code(), StatusCode::kPermissionDenied) << IdlName(kind) << " " << id;
        EXPECT_EQ(r.session_id, id);
      }
    }
    const CommandResult anon =
        restarted.Execute(as(Simple(CommandKind::kDelete, "anon"), "", true));
    EXPECT_EQ(anon.status.code(), StatusCode::kPermissionDenied);
    EXPECT_NE(anon.status.message().find("no identity known"), std::string::npos)
        << anon.status.message();
    EXPECT_TRUE(
        restarted.Execute(as(Simple(CommandKind::kGet, "hil"), "hil2-key", true)).status.ok());
    for (const SessionInfoView& v : restarted.List()) {
      EXPECT_EQ(v.status, SessionStatus::kOffered) << v.session_id;
    }
    // A hil may not restore another identity's run by its number either (under a new id).
    CommandRequest by_run = as(Simple(CommandKind::kRestore, "copy"), "hil-key", true);
    by_run.restore_run = op_run;
    const CommandResult copied = restarted.Execute(by_run);
    EXPECT_EQ(copied.status.code(), StatusCode::kPermissionDenied) << copied.status.ToString();
    EXPECT_EQ(restarted.Execute(Simple(CommandKind::kGet, "copy")).status.code(),
              StatusCode::kNotFound);
    // Its owner takes it back, and it is still the owner's; the operator takes its own.
    const CommandResult mine =
        restarted.Execute(as(Simple(CommandKind::kRestore, "hil"), "hil-key", true));
    ASSERT_TRUE(mine.status.ok()) << mine.status.ToString();
    restored_run = mine.sessions.at(0).run;
    EXPECT_TRUE(restarted.Execute(as(step("hil"), "hil-key", true)).status.ok());
    EXPECT_EQ(restarted.Execute(as(step("hil"), "hil2-key", true)).status.code(),
              StatusCode::kPermissionDenied);
    ASSERT_TRUE(restarted.Execute(as(Simple(CommandKind::kRestore, "op"), "operator-key", false))
                    .status.ok());
    restarted.Stop();
  }
  // Cut off again: the restored run is offered with the same owner; an operator takes it back
  // for it (the hil then commands it), and declines the offer of no known owner.
  SessionManager third(options, nullptr);
  ASSERT_EQ(third.Execute(Simple(CommandKind::kGet, "hil")).sessions.at(0).run, restored_run);
  EXPECT_EQ(third.Execute(as(Simple(CommandKind::kRestore, "hil"), "hil2-key", true)).status.code(),
            StatusCode::kPermissionDenied);
  ASSERT_TRUE(
      third.Execute(as(Simple(CommandKind::kRestore, "hil"), "operator-key", false)).status.ok());
  EXPECT_TRUE(third.Execute(as(step("hil"), "hil-key", true)).status.ok());
  EXPECT_EQ(third.Execute(as(step("hil"), "operator-key", true)).status.code(),
            StatusCode::kPermissionDenied);
  EXPECT_TRUE(
      third.Execute(as(Simple(CommandKind::kDelete, "anon"), "operator-key", false)).status.ok());
  EXPECT_EQ(third.Execute(Simple(CommandKind::kGet, "anon")).status.code(), StatusCode::kNotFound);
  third.Stop();
}

}  // namespace
}  // namespace parasim::session
