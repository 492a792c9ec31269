#include "session/session_manager.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace parasim::session {
namespace {

struct CountingSink : ManagerSink {
  std::mutex mutex;
  std::map<std::string, int> states, infos;
  std::vector<std::string> deleted;
  std::map<std::string, SessionStatus> last_status;
  void OnState(const std::string& session_id, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {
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

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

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
  EXPECT_EQ(manager.session_count(), 1u);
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
  const std::string run = dir + "/rec/run-1";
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
  EXPECT_NE(ReadFile(run + "/session.yaml").find("mission: ARD"), std::string::npos);
}

}  // namespace
}  // namespace parasim::session
