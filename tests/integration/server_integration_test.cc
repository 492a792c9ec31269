// The real parasim-server and real clients as separate processes over DDS on loopback, each run
// on a DDS domain of its own. The test process is one client (the client library); further
// clients are separate processes (parasim-ctl).
#include <sched.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "common/error.h"
#include "integration/client_support.h"
#include "mission/mission_loader.h"
#include "parasim/client/parasim_client.h"
#include "process.h"
#include "session/recorder.h"
#include "sim/results.h"
#include "sim/simulation.h"
#include "test_utilities/run_command.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ClientOptions;
using client::ClockMode;
using client::CreateRequest;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kReplayExe = PARASIM_REPLAY_EXE;
const std::string kCtlExe = PARASIM_CTL_EXE;
const std::string kSource = PARASIM_SOURCE_DIR;

struct Server {
  std::string id;
  int domain;
  std::string data_dir;
  std::unique_ptr<testing::Process> process;
};

// keep_data: a later lifetime of a server on the data directory of an earlier one; extra: more
// options for the server.
Server StartServer(const std::string& id, int domain, bool keep_data = false,
                   const std::vector<std::string>& extra = {}) {
  Server s;
  s.id = id;
  s.domain = domain;
  s.data_dir = ::testing::TempDir() + "/parasim_it_" + id;
  if (!keep_data) std::filesystem::remove_all(s.data_dir);
  std::vector<std::string> argv = {
      kServerExe, "--loopback", "--domain", std::to_string(domain), "--server-id",
      id,         "--data-dir", s.data_dir, "--log-level",          "info"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  s.process =
      std::make_unique<testing::Process>(argv, ::testing::TempDir() + "/parasim_it_" + id + ".log");
  EXPECT_TRUE(s.process->WaitForLog("ready", 20s)) << s.process->Log();
  return s;
}

// The run folders of a session folder of a data directory, in name (that is, start) order.
std::vector<std::string> RunFolders(const std::string& session_folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(session_folder, ec)) {
    out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The lines of a file, and whether its last one ended with '\n'.
std::vector<std::string> Lines(const std::string& path, bool* ends_with_newline) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  *ends_with_newline = !all.empty() && all.back() == '\n';
  std::vector<std::string> out;
  std::istringstream lines(all);
  std::string line;
  while (std::getline(lines, line)) out.push_back(line);
  return out;
}

using testing::Must;

std::unique_ptr<Client> MakeClient(const Server& server, const std::string& name = "it") {
  return testing::ConnectedClient(server.domain, server.id, name);
}

CreateRequest Lockstep(const std::string& id) {
  CreateRequest c;
  c.session_id = id;
  c.mission_name = "ard";
  c.clock_mode = ClockMode::kLockstep;
  return c;
}

class ServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new Server(StartServer("it" + std::to_string(getpid()), testing::TestDomain(0)));
    client_ = MakeClient(*server_).release();
  }
  static void TearDownTestSuite() {
    delete client_;
    client_ = nullptr;
    if (server_ == nullptr) return;  // SetUpTestSuite could not start it
    server_->process->Terminate();
    server_->process->Wait(20s);
    delete server_;
    server_ = nullptr;
  }
  static Server* server_;
  static Client* client_;
};
Server* ServerTest::server_ = nullptr;
Client* ServerTest::client_ = nullptr;

TEST_F(ServerTest, SeveralSessionsAtOnce) {
  Must(client_->Create(Lockstep("many1")));
  CreateRequest rt;
  rt.session_id = "many2";
  rt.mission_name = "ard";
  rt.clock_mode = ClockMode::kRealTime;
  rt.time_scale = 5;
  Must(client_->Create(rt));
  CreateRequest afap = rt;
  afap.session_id = "many3";
  afap.clock_mode = ClockMode::kAsFastAsPossible;
  Must(client_->Create(afap));
  Must(client_->Start("many2"));
  Must(client_->Start("many3"));
  Must(client_->Step("many1", 100));
  std::this_thread::sleep_for(1s);
  const client::ReplyResult list = Must(client_->List());
  std::set<std::string> ids;
  for (const auto& s : list.sessions) ids.insert(s.session_id);
  EXPECT_TRUE(ids.count("many1") && ids.count("many2") && ids.count("many3"));
  const double t1 = Must(client_->GetSession("many1")).result_state->sim_time_s;
  const double t2 = Must(client_->GetSession("many2")).result_state->sim_time_s;
  EXPECT_NEAR(t1, 1.0, 1e-9);
  EXPECT_GT(t2, 2.0);  // 5x real time for about a second
  EXPECT_LT(t2, 10.0);
  // As fast as possible: ahead of the 5x real-time session, far ahead soon, or on the ground.
  // (Polled, bounded: under a sanitizer on a loaded machine the simulation itself runs tens of
  // times slower, so a fixed second is not enough to be far ahead.)
  const auto far_ahead = [](const client::ReplyResult& r) {
    return r.result_state->sim_time_s > 50 ||
           r.sessions[0].status == client::SessionStatus::kFinished;
  };
  client::ReplyResult r3 = Must(client_->GetSession("many3"));
  const double t2_then = Must(client_->GetSession("many2")).result_state->sim_time_s;
  EXPECT_TRUE(r3.result_state->sim_time_s > t2_then || far_ahead(r3));
  for (int i = 0; i < 300 && !far_ahead(r3); ++i) {
    std::this_thread::sleep_for(100ms);
    r3 = Must(client_->GetSession("many3"));
  }
  EXPECT_TRUE(far_ahead(r3)) << "t = " << r3.result_state->sim_time_s;
  for (const char* id : {"many1", "many2", "many3"}) Must(client_->Delete(id));
}

TEST_F(ServerTest, LockstepStepReturnsTheStateAfterTheStepAndTheStreamAgrees) {
  Must(client_->Create(Lockstep("ls")));
  std::mutex mutex;
  std::vector<client::StateSample> streamed;
  client::SubscriptionCallbacks callbacks;
  callbacks.on_state = [&](const client::StateSample& s) {
    std::lock_guard<std::mutex> lock(mutex);
    streamed.push_back(s);
  };
  StatusOr<client::Subscription> sub =
      client_->Subscribe("parasim/" + server_->id + "/ls/state", callbacks);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  std::this_thread::sleep_for(500ms);
  for (int i = 1; i <= 20; ++i) {
    const client::ReplyResult r = Must(client_->Step("ls", 10));
    ASSERT_TRUE(r.result_state.has_value());
    EXPECT_NEAR(r.result_state->sim_time_s, i * 0.1, 1e-9);
    // The stream's newest sample is that state, exactly.
    const auto deadline = std::chrono::steady_clock::now() + 3s;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!streamed.empty() && streamed.back().sim_time_s == r.result_state->sim_time_s) break;
      }
      std::this_thread::sleep_for(2ms);
    }
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(streamed.empty());
    EXPECT_EQ(streamed.back().sim_time_s, r.result_state->sim_time_s);
    EXPECT_EQ(streamed.back().altitude_m, r.result_state->altitude_m);
    EXPECT_EQ(streamed.back().q_deg_s, r.result_state->q_deg_s);
    // The very sample: its run, seq and the wall time it was streamed with.
    EXPECT_EQ(streamed.back().run, r.result_state->run);
    EXPECT_EQ(streamed.back().seq, r.result_state->seq);
    EXPECT_EQ(streamed.back().wall_time_ns, r.result_state->wall_time_ns);
  }
  // A GET later carries that sample too, not one stamped with the GET's own time.
  std::this_thread::sleep_for(50ms);
  const client::ReplyResult got = Must(client_->GetSession("ls"));
  ASSERT_TRUE(got.result_state.has_value());
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(got.result_state->seq, streamed.back().seq);
    EXPECT_EQ(got.result_state->wall_time_ns, streamed.back().wall_time_ns);
    EXPECT_LT(got.result_state->wall_time_ns, got.wall_time_ns - 40000000);  // 40 ms before
  }
  Must(client_->Delete("ls"));
}

// An SM2 session streams the canopy's own attitude once the timeline's drogue snatch (3.34 s)
// has put the canopy in the air; before it the drogue's canopy fields are 0.
TEST_F(ServerTest, Sm2SessionStreamsTheCanopyAttitudeAfterTheDrogueSnatch) {
  CreateRequest sm2 = Lockstep("sm2");
  sm2.model = "sm2";
  const client::ReplyResult created = Must(client_->Create(sm2));
  ASSERT_EQ(created.sessions.size(), 1u);
  EXPECT_EQ(created.sessions[0].model, "sm2");
  std::mutex mutex;
  std::vector<client::StateSample> streamed;
  client::SubscriptionCallbacks callbacks;
  callbacks.on_state = [&](const client::StateSample& s) {
    std::lock_guard<std::mutex> lock(mutex);
    streamed.push_back(s);
  };
  StatusOr<client::Subscription> sub =
      client_->Subscribe("parasim/" + server_->id + "/sm2/state", callbacks);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  std::this_thread::sleep_for(500ms);

  const client::ReplyResult before = Must(client_->Step("sm2", 300));  // 3.0 s: still stowed
  ASSERT_TRUE(before.result_state.has_value());
  ASSERT_GE(before.result_state->parachutes.size(), 2u);
  const client::ParachuteState& stowed = before.result_state->parachutes[0];
  EXPECT_EQ(stowed.status, client::ParachuteStatus::kStowed);
  EXPECT_EQ(stowed.canopy_alpha_deg, 0.0);
  EXPECT_EQ(stowed.canopy_pitch_deg, 0.0);
  EXPECT_EQ(stowed.bridle_force_N, 0.0);

  const client::ReplyResult after = Must(client_->Step("sm2", 100));  // 4.0 s
  ASSERT_TRUE(after.result_state.has_value());
  EXPECT_NEAR(after.result_state->sim_time_s, 4.0, 1e-9);
  const client::ParachuteState& drogue = after.result_state->parachutes[0];
  EXPECT_EQ(drogue.name, "drogue");
  EXPECT_NE(drogue.status, client::ParachuteStatus::kStowed);
  EXPECT_TRUE(drogue.canopy_alpha_deg != 0 || drogue.canopy_pitch_deg != 0)
      << "alpha " << drogue.canopy_alpha_deg << " pitch " << drogue.canopy_pitch_deg;
  EXPECT_GE(drogue.canopy_alpha_deg, 0.0);
  EXPECT_LE(drogue.canopy_alpha_deg, 180.0);
  EXPECT_GT(drogue.bridle_force_N, 0.0);  // the drogue decelerates the capsule
  EXPECT_EQ(after.result_state->parachutes[1].canopy_pitch_deg, 0.0);  // the main: still stowed

  // The stream's newest sample is that state, the canopy fields exactly.
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!streamed.empty() && streamed.back().sim_time_s == after.result_state->sim_time_s) {
        break;
      }
    }
    std::this_thread::sleep_for(2ms);
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_FALSE(streamed.empty());
  const client::StateSample& last = streamed.back();
  ASSERT_EQ(last.sim_time_s, after.result_state->sim_time_s);
  ASSERT_GE(last.parachutes.size(), 1u);
  EXPECT_EQ(last.parachutes[0].canopy_alpha_deg, drogue.canopy_alpha_deg);
  EXPECT_EQ(last.parachutes[0].canopy_roll_deg, drogue.canopy_roll_deg);
  EXPECT_EQ(last.parachutes[0].canopy_pitch_deg, drogue.canopy_pitch_deg);
  EXPECT_EQ(last.parachutes[0].canopy_yaw_deg, drogue.canopy_yaw_deg);
  EXPECT_EQ(last.parachutes[0].bridle_force_N, drogue.bridle_force_N);
  Must(client_->Delete("sm2"));
}

TEST_F(ServerTest, LockstepIsDeterministicAcrossSessions) {
  Must(client_->Create(Lockstep("det_a")));
  Must(client_->Create(Lockstep("det_b")));
  client::ReplyResult a, b;
  for (int i = 0; i < 30; ++i) {
    a = Must(client_->Step("det_a", 17));
    b = Must(client_->Step("det_b", 17));
  }
  EXPECT_EQ(a.result_state->sim_time_s, b.result_state->sim_time_s);
  EXPECT_EQ(a.result_state->altitude_m, b.result_state->altitude_m);
  EXPECT_EQ(a.result_state->e1, b.result_state->e1);
  EXPECT_EQ(a.result_state->parachutes[0].riser_force_N,
            b.result_state->parachutes[0].riser_force_N);
  Must(client_->Delete("det_a"));
  Must(client_->Delete("det_b"));
}

// `parasim-ctl create --model sm2` as a separate process; the session then stepped in lockstep.
TEST_F(ServerTest, Sm2SessionCreatedWithCtlStepsInLockstep) {
  const std::string dir = ::testing::TempDir();
  const std::vector<std::string> ctl = {
      kCtlExe,    "--loopback", "--domain", std::to_string(server_->domain),
      "--server", server_->id,  "create",   "--mission",
      "ard",      "--clock",    "lockstep"};
  std::vector<std::string> create = ctl;
  for (const char* arg : {"--id", "sm2s", "--model", "sm2"}) create.push_back(arg);
  testing::Process created(create, dir + "/parasim_it_ctl_sm2.log");
  const std::optional<int> code = created.Wait(30s);
  ASSERT_TRUE(code.has_value()) << created.Log();
  ASSERT_EQ(*code, 0) << created.Log();

  const client::ReplyResult info = Must(client_->GetSession("sm2s"));
  ASSERT_EQ(info.sessions.size(), 1u);
  EXPECT_EQ(info.sessions[0].model, "sm2");
  EXPECT_EQ(info.sessions[0].clock_mode, ClockMode::kLockstep);
  client::ReplyResult step;
  for (int i = 1; i <= 5; ++i) {
    step = Must(client_->Step("sm2s", 10));
    ASSERT_TRUE(step.result_state.has_value());
    EXPECT_NEAR(step.result_state->sim_time_s, i * 0.1, 1e-9);
  }
  // The latest state sample on the bus is the state after the last step.
  StatusOr<client::GetResult> got = client_->Get("parasim/" + server_->id + "/sm2s/state", 5s);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->states.size(), 1u);
  EXPECT_EQ(got->states[0].sim_time_s, step.result_state->sim_time_s);
  EXPECT_EQ(got->states[0].altitude_m, step.result_state->altitude_m);
  EXPECT_LT(got->states[0].altitude_m, 13994.0);
  EXPECT_GT(got->states[0].airspeed_m_s, 0.0);

  // Another model name is refused by the server with the allowed values (ctl exit 1).
  std::vector<std::string> bad = ctl;
  for (const char* arg : {"--id", "sm3s", "--model", "sm3"}) bad.push_back(arg);
  testing::Process refused(bad, dir + "/parasim_it_ctl_sm3.log");
  const std::optional<int> bad_code = refused.Wait(30s);
  ASSERT_TRUE(bad_code.has_value()) << refused.Log();
  EXPECT_EQ(*bad_code, 1) << refused.Log();
  EXPECT_NE(refused.Log().find("INVALID_ARGUMENT"), std::string::npos) << refused.Log();
  EXPECT_NE(refused.Log().find("allowed: sm1, sm2"), std::string::npos) << refused.Log();
  Must(client_->Delete("sm2s"));
}

TEST_F(ServerTest, PauseFreezesSimulatedTime) {
  CreateRequest rt;
  rt.session_id = "pz";
  rt.mission_name = "ard";
  rt.clock_mode = ClockMode::kRealTime;
  Must(client_->Create(rt));
  Must(client_->Start("pz"));
  std::this_thread::sleep_for(400ms);
  const client::ReplyResult paused = Must(client_->Pause("pz"));
  const double t_pause = paused.result_state->sim_time_s;
  EXPECT_GT(t_pause, 0.2);
  std::this_thread::sleep_for(700ms);
  EXPECT_EQ(Must(client_->GetSession("pz")).result_state->sim_time_s, t_pause);
  Must(client_->Resume("pz"));
  std::this_thread::sleep_for(300ms);
  const double t_after = Must(client_->GetSession("pz")).result_state->sim_time_s;
  EXPECT_GT(t_after, t_pause + 0.15);
  EXPECT_LT(t_after, t_pause + 0.8);  // the paused 0.7 s did not count
  Must(client_->Delete("pz"));
}

TEST_F(ServerTest, DeployOpensTheParachuteAtTheCommandedTime) {
  Must(client_->Create(Lockstep("dep")));
  std::mutex mutex;
  std::vector<client::EventSample> events;
  client::SubscriptionCallbacks callbacks;
  callbacks.on_event = [&](const client::EventSample& e) {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(e);
  };
  auto sub = client_->Subscribe("parasim/" + server_->id + "/dep/events", callbacks);
  ASSERT_TRUE(sub.ok());
  Must(client_->Step("dep", 150));  // 1.5 s, before the timeline's snatch at 3.34 s
  const client::ReplyResult deployed = Must(client_->Deploy("dep", "drogue"));
  ASSERT_TRUE(deployed.result_state.has_value());
  EXPECT_NEAR(deployed.result_state->sim_time_s, 1.5, 1e-9);
  // The reply's state is the one right after the command.
  ASSERT_FALSE(deployed.result_state->parachutes.empty());
  EXPECT_EQ(deployed.result_state->parachutes[0].status, client::ParachuteStatus::kInflating);
  const client::ReplyResult later = Must(client_->Step("dep", 30));
  EXPECT_GT(later.result_state->parachutes[0].drag_area_m2, 0.0);
  EXPECT_EQ(later.result_state->parachutes[0].status, client::ParachuteStatus::kInflating);
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  bool seen = false, seen_deployed = false;
  while (!(seen && seen_deployed) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& e : events) {
      if (e.name == "command_deploy" && !seen) {
        seen = true;
        EXPECT_NEAR(e.sim_time_s, 1.5, 1e-9);
        EXPECT_EQ(e.kind, client::EventKind::kCommandApplied);
        EXPECT_EQ(e.parachute_name, "drogue");
      }
      // The parachute's own event, with its kind and name filled over DDS.
      if (e.kind == client::EventKind::kParachuteDeployed && !seen_deployed) {
        seen_deployed = true;
        EXPECT_EQ(e.parachute_name, "drogue");
        EXPECT_NEAR(e.sim_time_s, 1.5, 1e-9);
      }
    }
  }
  EXPECT_TRUE(seen) << "no command_deploy event on the stream";
  EXPECT_TRUE(seen_deployed) << "no PARACHUTE_DEPLOYED event on the stream";
  Must(client_->Delete("dep"));
}

// An inline mission cannot read or probe the server's files: a table outside its folders gets
// the same answer whether the file exists or not, and nothing of the file.
TEST_F(ServerTest, InlineMissionsCannotReadOrProbeTheServersFiles) {
  std::ifstream in(kSource + "/config/missions/ard.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string ard = text.str();
  auto with_table = [&](const std::string& table) {
    std::string yaml = ard;
    const std::string from = "table: ../aero/ard_capsule.csv";
    return yaml.replace(yaml.find(from), from.size(), "table: " + table);
  };
  auto answer = [&](const std::string& id, const std::string& table) {
    CreateRequest r = Lockstep(id);
    r.mission_name = "mine";
    r.mission_yaml = with_table(table);
    StatusOr<client::ReplyResult> reply = client_->Create(r);
    EXPECT_TRUE(reply.ok()) << reply.status().ToString();
    return reply.ok() ? *reply : client::ReplyResult{};
  };
  const client::ReplyResult passwd = answer("probe1", "/etc/passwd");
  const client::ReplyResult missing = answer("probe2", "/etc/no_such_file_here");
  EXPECT_EQ(passwd.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(missing.code, StatusCode::kInvalidArgument);
  EXPECT_NE(passwd.message.find("is outside the folders this server reads missions from"),
            std::string::npos)
      << passwd.message;
  EXPECT_EQ(passwd.message.find("root"), std::string::npos) << passwd.message;
  EXPECT_EQ(passwd.message.substr(passwd.message.find("` is outside")),
            missing.message.substr(missing.message.find("` is outside")));
  // The shipped mission's own tables (config/aero, a table_dirs entry) are fine.
  EXPECT_TRUE(answer("inline_ard", "../aero/ard_capsule.csv").ok());
}

TEST_F(ServerTest, BadCommandsGetTheirCodesAndTheServerKeepsServing) {
  auto code = [](StatusOr<client::ReplyResult> r) {
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? r->code : StatusCode::kInternal;
  };
  EXPECT_EQ(code(client_->Start("nobody")), StatusCode::kNotFound);
  CreateRequest bad;
  bad.session_id = "bad1";
  bad.mission_name = "no_such_mission";
  EXPECT_EQ(code(client_->Create(bad)), StatusCode::kNotFound);
  bad.mission_name = "inline";
  bad.mission_yaml = "name: x\nvehicle: {mass: {mass_kg: -5}}\n";
  EXPECT_EQ(code(client_->Create(bad)), StatusCode::kInvalidArgument);
  bad.mission_yaml.clear();
  bad.mission_name = "ard";
  bad.time_scale = 1000;
  EXPECT_EQ(code(client_->Create(bad)), StatusCode::kInvalidArgument);
  Must(client_->Create(Lockstep("bad2")));
  EXPECT_EQ(code(client_->Create(Lockstep("bad2"))), StatusCode::kAlreadyExists);
  EXPECT_EQ(code(client_->Resume("bad2")), StatusCode::kFailedPrecondition);
  EXPECT_EQ(code(client_->Deploy("bad2", "nothing")), StatusCode::kNotFound);
  EXPECT_EQ(code(client_->Set("bad2", "colour", "red")), StatusCode::kInvalidArgument);
  EXPECT_EQ(code(client_->Set("bad2", "time_scale", "-1")), StatusCode::kInvalidArgument);
  client::CommandRequest step0;
  step0.kind = client::CommandKind::kStep;
  step0.session_id = "bad2";
  EXPECT_EQ(code(client_->Call(step0)), StatusCode::kInvalidArgument);
  // And it still serves.
  EXPECT_NEAR(Must(client_->Step("bad2", 5)).result_state->sim_time_s, 0.05, 1e-9);
  Must(client_->Delete("bad2"));
}

TEST_F(ServerTest, AFaultedSessionStopsWithItsReasonAndTheOthersRunOn) {
  // The ARD mission with a timeline that releases the drogue at 1 s, before its snatch at
  // 3.34 s: an impossible action of the mission itself, which faults the session. (An early
  // DEPLOY no longer does: the command takes precedence over the timeline's snatch.)
  std::ifstream file(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml");
  std::stringstream text;
  text << file.rdbuf();
  std::string yaml = text.str();
  const size_t events_at = yaml.find("\nevents:\n");
  ASSERT_NE(events_at, std::string::npos);
  yaml.insert(
      events_at + 9,
      "  - name: release_too_soon\n    at: {time_s: 1}\n    actions: [{release: drogue}]\n");
  CreateRequest bad = Lockstep("f_bad");
  bad.mission_name = "ard_faulty";
  bad.mission_yaml = yaml;
  Must(client_->Create(bad));
  Must(client_->Create(Lockstep("f_good")));
  StatusOr<client::ReplyResult> failed = client_->Step("f_bad", 300);
  ASSERT_TRUE(failed.ok());
  EXPECT_EQ(failed->code, StatusCode::kSessionFaulted);
  EXPECT_NE(failed->message.find("faulted"), std::string::npos) << failed->message;
  const client::ReplyResult info = Must(client_->GetSession("f_bad"));
  ASSERT_EQ(info.sessions.size(), 1u);
  EXPECT_EQ(info.sessions[0].status, client::SessionStatus::kFaulted);
  EXPECT_NE(info.sessions[0].fault_reason.find("drogue"), std::string::npos);
  EXPECT_EQ(client_->Step("f_bad", 1)->code, StatusCode::kFailedPrecondition);
  // The other session, and the server, carry on.
  EXPECT_NEAR(Must(client_->Step("f_good", 500)).result_state->sim_time_s, 5.0, 1e-9);
  StatusOr<client::GetResult> catalog = client_->Get("parasim/" + server_->id + "/f_bad/info", 3s);
  ASSERT_TRUE(catalog.ok());
  ASSERT_EQ(catalog->sessions.size(), 1u);
  EXPECT_EQ(catalog->sessions[0].status, client::SessionStatus::kFaulted);
  Must(client_->Delete("f_bad"));
  Must(client_->Delete("f_good"));
}

TEST_F(ServerTest, LateJoinerGetsTheLatestOfEverySession) {
  Must(client_->Create(Lockstep("late_a")));
  Must(client_->Create(Lockstep("late_b")));
  const double ta = Must(client_->Step("late_a", 40)).result_state->sim_time_s;
  const double tb = Must(client_->Step("late_b", 70)).result_state->sim_time_s;
  auto late = MakeClient(*server_, "late");  // a new participant, after the fact
  StatusOr<client::GetResult> got = late->Get("parasim/" + server_->id + "/*/state", 5s);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  std::map<std::string, double> times;
  for (const auto& s : got->states) times[s.session_id] = s.sim_time_s;
  EXPECT_EQ(times["late_a"], ta);
  EXPECT_EQ(times["late_b"], tb);
  StatusOr<client::GetResult> info = late->Get("parasim/" + server_->id + "/late_a/info", 5s);
  ASSERT_TRUE(info.ok());
  ASSERT_EQ(info->sessions.size(), 1u);
  EXPECT_EQ(info->sessions[0].mission_name, "ARD");
  Must(client_->Delete("late_a"));
  Must(client_->Delete("late_b"));
}

// Two clients, each on its own participant, calling at the same time: each reply reader takes
// exactly the replies to its own requests (the content filter on client_id), none of the other's.
TEST_F(ServerTest, EachClientsReplyReaderReceivesOnlyItsOwnReplies) {
  auto a = MakeClient(*server_, "filter-a");
  auto b = MakeClient(*server_, "filter-b");
  constexpr int kCalls = 20;
  auto calls = [](Client& c) {
    for (int i = 0; i < kCalls; ++i) Must(c.List());
  };
  std::thread ta([&] { calls(*a); });
  std::thread tb([&] { calls(*b); });
  ta.join();
  tb.join();
  std::this_thread::sleep_for(300ms);  // a stray reply would have arrived by now
  for (Client* c : {a.get(), b.get()}) {
    const client::ClientStats stats = c->stats();
    EXPECT_EQ(stats.replies_received, static_cast<std::uint64_t>(kCalls)) << c->options().client_id;
    EXPECT_EQ(stats.replies_for_other_clients, 0u) << c->options().client_id;
    EXPECT_EQ(stats.replies_unmatched, 0u) << c->options().client_id;
  }
}

// `parasim-ctl fire ID CHANNEL` as a separate process: the channel fires at the session's step
// boundary, a second fire is OK and fires nothing (its reply says when it fired), an unknown
// channel is the server's NOT_FOUND (exit 1) naming the mission's channels.
TEST_F(ServerTest, CtlFireFiresAPyroChannelOnceAndSaysSoWhenFiredAgain) {
  CreateRequest create = Lockstep("ctlfire");
  create.mission_name = "ard_hil";
  Must(client_->Create(create));
  Must(client_->Step("ctlfire", 10));  // 0.1 s
  auto ctl = [&](const std::vector<std::string>& args, const std::string& name) {
    std::vector<std::string> argv = {kCtlExe,    "--loopback",
                                     "--domain", std::to_string(server_->domain),
                                     "--server", server_->id};
    argv.insert(argv.end(), args.begin(), args.end());
    testing::Process p(argv, ::testing::TempDir() + "/parasim_it_ctl_fire_" + name + ".log");
    const std::optional<int> code = p.Wait(30s);
    return std::make_pair(code.value_or(-1), p.Log());
  };
  const auto first = ctl({"fire", "ctlfire", "mortar"}, "first");
  ASSERT_EQ(first.first, 0) << first.second;
  EXPECT_NE(first.second.find("OK FIRE ctlfire\n"), std::string::npos) << first.second;
  const auto again = ctl({"fire", "ctlfire", "mortar"}, "again");
  ASSERT_EQ(again.first, 0) << again.second;
  EXPECT_NE(again.second.find("OK FIRE ctlfire: pyro channel 'mortar' already fired at t = 0.1 s"),
            std::string::npos)
      << again.second;
  const auto json = ctl({"--json", "fire", "ctlfire", "mortar"}, "json");
  ASSERT_EQ(json.first, 0) << json.second;
  EXPECT_NE(json.second.find("\"ok\":true"), std::string::npos) << json.second;
  EXPECT_NE(json.second.find("already fired"), std::string::npos) << json.second;
  const auto unknown = ctl({"fire", "ctlfire", "mortr"}, "unknown");
  EXPECT_EQ(unknown.first, 1) << unknown.second;
  EXPECT_NE(unknown.second.find("NOT_FOUND"), std::string::npos) << unknown.second;
  EXPECT_NE(unknown.second.find("no pyro channel 'mortr'"), std::string::npos) << unknown.second;
  const auto usage = ctl({"fire", "ctlfire"}, "usage");
  EXPECT_EQ(usage.first, 2) << usage.second;
  const auto help = ctl({"fire", "--help"}, "help");
  EXPECT_EQ(help.first, 0) << help.second;
  EXPECT_NE(help.second.find("CHANNEL"), std::string::npos) << help.second;
  // Fired once at 0.1 s: the drogue's line stretch at 0.1 + 3.34 s, one drogue.
  const client::ReplyResult before = Must(client_->Step("ctlfire", 333));  // to 3.43 s
  ASSERT_TRUE(before.result_state.has_value());
  EXPECT_NEAR(before.result_state->sim_time_s, 3.43, 1e-9);
  ASSERT_FALSE(before.result_state->parachutes.empty());
  EXPECT_EQ(before.result_state->parachutes[0].name, "drogue");
  EXPECT_EQ(before.result_state->parachutes[0].status, client::ParachuteStatus::kStowed);
  const client::ReplyResult after = Must(client_->Step("ctlfire", 2));  // to 3.45 s
  EXPECT_NE(after.result_state->parachutes[0].status, client::ParachuteStatus::kStowed);
  Must(client_->Delete("ctlfire"));
}

// parasim-ctl against an idle server: discovery, one LIST and exit. The 0.5 s figure is
// bench/ctl_latency_bench's; here only a bound that a loaded CI machine keeps.
TEST_F(ServerTest, CtlListAnswersQuicklyOnAnIdleServer) {
  std::vector<double> seconds;
  for (int i = 0; i < 8; ++i) {
    const auto start = std::chrono::steady_clock::now();
    testing::Process ctl({kCtlExe, "--loopback", "--domain", std::to_string(server_->domain),
                          "--server", server_->id, "list"},
                         ::testing::TempDir() + "/parasim_it_ctl_latency.log");
    const std::optional<int> code = ctl.Wait(20s);
    ASSERT_TRUE(code.has_value()) << ctl.Log();
    ASSERT_EQ(*code, 0) << ctl.Log();
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());
  const double p50 = seconds[seconds.size() / 2];
  std::printf("[ latency  ] parasim-ctl list x%zu: p50 %.3f s, max %.3f s\n", seconds.size(), p50,
              seconds.back());
  EXPECT_LT(p50, 2.0);
}

// Get asks the server: the state of a live session is the server's latest, a deleted session is
// nowhere, and the result says it is complete. A server that does not exist is named as the one
// that did not answer.
TEST_F(ServerTest, GetAsksTheServerAndSaysWhetherItIsComplete) {
  Must(client_->Create(Lockstep("get_live")));
  Must(client_->Create(Lockstep("get_gone")));
  Must(client_->Step("get_live", 100));  // 100 samples at the 100 Hz default: 1.0 s
  Must(client_->Step("get_gone", 10));
  Must(client_->Delete("get_gone"));
  auto late = MakeClient(*server_, "getter");
  for (const std::string& expr :
       {"parasim/" + server_->id + "/**", std::string("parasim/*/*/state")}) {
    StatusOr<client::GetResult> got = late->Get(expr, 5s);
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    EXPECT_TRUE(got->complete) << expr;
    EXPECT_TRUE(got->unanswered.empty()) << expr;
    EXPECT_EQ(got->servers_asked, std::vector<std::string>{server_->id}) << expr;
    std::map<std::string, double> times;
    for (const auto& st : got->states) times[st.session_id] = st.sim_time_s;
    EXPECT_EQ(times.count("get_gone"), 0u) << expr;
    ASSERT_EQ(times.count("get_live"), 1u) << expr;
    EXPECT_NEAR(times["get_live"], 1.0, 1e-9) << expr;
    for (const auto& info : got->sessions) EXPECT_NE(info.session_id, "get_gone") << expr;
  }
  const auto start = std::chrono::steady_clock::now();
  StatusOr<client::GetResult> nobody = late->Get("parasim/nobody/**", 1s);
  ASSERT_TRUE(nobody.ok()) << nobody.status().ToString();
  EXPECT_FALSE(nobody->complete);
  ASSERT_EQ(nobody->unanswered.size(), 1u);
  EXPECT_EQ(nobody->unanswered[0].server_id, "nobody");
  EXPECT_NE(nobody->unanswered[0].reason.find("nobody"), std::string::npos)
      << nobody->unanswered[0].reason;
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);
  Must(client_->Delete("get_live"));
}

// A subscriber that joins a finished session gets one state sample, the last one, and then
// nothing: keep-last 1 on both sides, transient-local.
TEST_F(ServerTest, ALateSubscriberToAFinishedSessionGetsExactlyTheLatestSample) {
  CreateRequest afap;
  afap.session_id = "done";
  afap.mission_name = "ard";
  afap.clock_mode = ClockMode::kAsFastAsPossible;
  Must(client_->Create(afap));
  Must(client_->Start("done"));
  client::ReplyResult last;
  const auto give_up = std::chrono::steady_clock::now() + 120s;
  do {
    std::this_thread::sleep_for(200ms);
    last = Must(client_->GetSession("done"));
    ASSERT_EQ(last.sessions.size(), 1u);
  } while (last.sessions[0].status != client::SessionStatus::kFinished &&
           std::chrono::steady_clock::now() < give_up);
  ASSERT_EQ(last.sessions[0].status, client::SessionStatus::kFinished);
  ASSERT_TRUE(last.result_state.has_value());

  for (int round = 0; round < 3; ++round) {
    auto late = MakeClient(*server_, "finished" + std::to_string(round));
    std::mutex mutex;
    std::vector<client::StateSample> got;
    client::SubscriptionCallbacks callbacks;
    callbacks.on_state = [&](const client::StateSample& st) {
      std::lock_guard<std::mutex> lock(mutex);
      got.push_back(st);
    };
    StatusOr<client::Subscription> sub =
        late->Subscribe("parasim/" + server_->id + "/done/state", callbacks);
    ASSERT_TRUE(sub.ok()) << sub.status().ToString();
    std::this_thread::sleep_for(1500ms);
    client::Subscription live = std::move(sub).value();
    live.Stop();
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_EQ(got.size(), 1u) << "round " << round << ": first seq "
                              << (got.empty() ? 0 : got.front().seq);
    EXPECT_EQ(got[0].seq, last.result_state->seq);
    EXPECT_EQ(got[0].sim_time_s, last.result_state->sim_time_s);
  }
  Must(client_->Delete("done"));
}

TEST_F(ServerTest, WildcardsHaveZenohSemanticsOnLiveStreams) {
  Must(client_->Create(Lockstep("wa")));
  Must(client_->Create(Lockstep("wb")));
  Must(client_->Step("wa", 3));
  Must(client_->Step("wb", 3));
  const std::string s = server_->id;
  struct Row {
    std::string pattern;
    std::set<std::string> sessions;  // expected sessions among {wa, wb}
  };
  const std::vector<Row> table = {
      {"parasim/" + s + "/*/state", {"wa", "wb"}},
      {"parasim/" + s + "/wa/state", {"wa"}},
      {"parasim/*/wb/state", {"wb"}},
      {"parasim/**/state", {"wa", "wb"}},
      {"parasim/" + s + "/**", {"wa", "wb"}},
      {"parasim/" + s + "/wa/*", {"wa"}},
      {"*/" + s + "/wa/state", {"wa"}},
      {"parasim/*/state", {}},             // one level only: fnmatch's '*' would take all
      {"parasim/" + s + "/*", {}},         // server-level keys only, no session state
      {"*/wa/state", {}},                  // three levels: no match
      {"parasim/" + s + "/w*/state", {}},  // invalid: rejected below
  };
  for (const Row& row : table) {
    StatusOr<client::GetResult> got = client_->Get(row.pattern, 3s);
    if (row.pattern.find("w*") != std::string::npos) {
      EXPECT_FALSE(got.ok()) << row.pattern;
      EXPECT_EQ(got.status().code(), StatusCode::kInvalidArgument);
      continue;
    }
    ASSERT_TRUE(got.ok()) << row.pattern << ": " << got.status().ToString();
    std::set<std::string> seen;
    for (const auto& st : got->states) {
      if (st.session_id == "wa" || st.session_id == "wb") seen.insert(st.session_id);
    }
    EXPECT_EQ(seen, row.sessions) << row.pattern;
  }
  Must(client_->Delete("wa"));
  Must(client_->Delete("wb"));
}

// `parasim-ctl sub` as a separate monitoring process, printing JSON lines of one session's state.
std::unique_ptr<testing::Process> Monitor(const Server& server, const std::string& session,
                                          int count, const std::string& log, int duration_s = 30) {
  return std::make_unique<testing::Process>(
      std::vector<std::string>{kCtlExe, "--loopback", "--domain", std::to_string(server.domain),
                               "--server", server.id, "--json", "sub",
                               "parasim/" + server.id + "/" + session + "/state", "--count",
                               std::to_string(count), "--duration", std::to_string(duration_s)},
      log);
}

std::vector<std::string> JsonLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '{') lines.push_back(line);
  }
  return lines;
}

// A lockstep session streaming one sample per step (stream rate = the 100 Hz output rate).
CreateRequest OneSamplePerStep(const std::string& id) {
  CreateRequest c = Lockstep(id);
  c.stream_rate_hz = 100;
  return c;
}

TEST_F(ServerTest, TwoMonitorsSeeIdenticalStreams) {
  Must(client_->Create(OneSamplePerStep("mon")));
  Must(client_->Step("mon", 1));
  const std::string dir = ::testing::TempDir();
  auto a = Monitor(*server_, "mon", 100000, dir + "/parasim_it_mon_a.log", 6);
  auto b = Monitor(*server_, "mon", 100000, dir + "/parasim_it_mon_b.log", 6);
  std::this_thread::sleep_for(1500ms);  // both matched; each first gets the latest (t = 0.01 s)
  for (int i = 0; i < 20; ++i) {
    Must(client_->Step("mon", 1));
    std::this_thread::sleep_for(30ms);  // a display's pace
  }
  ASSERT_TRUE(a->Wait(20s).has_value());
  ASSERT_TRUE(b->Wait(20s).has_value());
  const std::vector<std::string> la = JsonLines(a->Log()), lb = JsonLines(b->Log());
  // Each saw the stream up to its newest sample; a sample both saw is the same, field for field
  // (keep-last 1 lets a busy display skip one, never change one).
  ASSERT_GE(la.size(), 15u) << "monitor A got " << la.size() << " samples";
  ASSERT_GE(lb.size(), 15u) << "monitor B got " << lb.size() << " samples";
  auto seq_of = [](const std::string& line) {
    const size_t at = line.find("\"seq\":");
    return std::stoull(line.substr(at + 6));
  };
  std::map<unsigned long long, std::string> by_seq;
  for (const std::string& l : la) by_seq[seq_of(l)] = l;
  int common = 0;
  for (const std::string& l : lb) {
    auto it = by_seq.find(seq_of(l));
    if (it == by_seq.end()) continue;
    ++common;
    EXPECT_TRUE(it->second == l) << "sample seq " << it->first << " differs";
  }
  EXPECT_GE(common, 10);
  EXPECT_TRUE(la.back() == lb.back());
  EXPECT_NE(la.back().find("\"sim_time_s\":0.21"), std::string::npos) << la.back().substr(0, 160);
  Must(client_->Delete("mon"));
}

TEST_F(ServerTest, AClientKilledWithSigkillDisturbsNoOne) {
  Must(client_->Create(OneSamplePerStep("kl")));
  const std::string dir = ::testing::TempDir();
  auto victim = Monitor(*server_, "kl", 100000, dir + "/parasim_it_victim.log");
  auto witness = Monitor(*server_, "kl", 100000, dir + "/parasim_it_witness.log", 6);
  std::this_thread::sleep_for(1500ms);
  for (int i = 0; i < 10; ++i) {
    Must(client_->Step("kl", 1));
    std::this_thread::sleep_for(30ms);  // a display's pace: keep-last 1 keeps only the newest
  }
  victim->Kill();
  ASSERT_TRUE(victim->Wait(5s).has_value());
  // The server and the other client go on as if nothing happened.
  for (int i = 0; i < 20; ++i) {
    Must(client_->Step("kl", 1));
    std::this_thread::sleep_for(30ms);
  }
  ASSERT_TRUE(witness->Wait(20s).has_value());
  const std::vector<std::string> lines = JsonLines(witness->Log());
  // The witness followed the stream through the kill to its newest sample (a display reads the
  // latest value; on a loaded machine, under a sanitizer, it may skip some in between: keep-last
  // 1): samples kept arriving after the kill (t > 0.10 s), and the last is the newest.
  std::size_t after_kill = 0;
  for (const std::string& l : lines) {
    const std::size_t at = l.find("\"sim_time_s\":");
    if (at != std::string::npos && std::stod(l.substr(at + 13)) > 0.105) ++after_kill;
  }
  ASSERT_GE(after_kill, 5u) << "the witness got " << lines.size() << " samples, " << after_kill
                            << " after the kill";
  EXPECT_NE(lines.back().find("\"sim_time_s\":0.3"), std::string::npos)
      << lines.back().substr(0, 160);
  EXPECT_NE(lines.back().find("\"seq\":31,"), std::string::npos) << lines.back().substr(0, 160);
  EXPECT_NEAR(Must(client_->Step("kl", 1)).result_state->sim_time_s, 0.31, 1e-9);
  Must(client_->Delete("kl"));
}

TEST_F(ServerTest, ADisplayAsksForItsOwnLowerRate) {
  Must(client_->Create(OneSamplePerStep("rate")));  // 100 Hz stream
  std::mutex mutex;
  std::vector<double> full, slow;
  client::SubscriptionCallbacks all, few;
  all.on_state = [&](const client::StateSample& st) {
    std::lock_guard<std::mutex> lock(mutex);
    full.push_back(st.sim_time_s);
  };
  few.on_state = [&](const client::StateSample& st) {
    std::lock_guard<std::mutex> lock(mutex);
    slow.push_back(st.sim_time_s);
  };
  client::SubscribeOptions every;
  every.state_history_depth = 256;
  client::SubscribeOptions ten_hz = every;
  ten_hz.max_state_rate_hz = 10;
  const std::string key = "parasim/" + server_->id + "/rate/state";
  auto sub_all = client_->Subscribe(key, all, every);
  auto sub_few = client_->Subscribe(key, few, ten_hz);
  ASSERT_TRUE(sub_all.ok() && sub_few.ok());
  std::this_thread::sleep_for(800ms);
  for (int i = 0; i < 100; ++i) Must(client_->Step("rate", 1));  // 1 s of simulated time
  std::this_thread::sleep_for(800ms);
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(full.size(), 101u);  // the latest on joining, then every one of the 100
  ASSERT_GE(slow.size(), 10u);
  EXPECT_LE(slow.size(), 12u);
  for (size_t i = 1; i < slow.size(); ++i) EXPECT_GE(slow[i] - slow[i - 1], 0.1 - 1e-9);
  Must(client_->Delete("rate"));
}

TEST_F(ServerTest, DeletedSessionInfoIsDisposed) {
  Must(client_->Create(Lockstep("gone")));
  std::atomic<bool> disposed{false};
  client::SubscriptionCallbacks callbacks;
  callbacks.on_info = [](const client::SessionInfoSample&) {};
  callbacks.on_session_gone = [&](const client::SessionGone& g) {
    if (g.session_id == "gone" && g.disposed) disposed = true;
  };
  auto sub = client_->Subscribe("parasim/" + server_->id + "/gone/info", callbacks);
  ASSERT_TRUE(sub.ok());
  std::this_thread::sleep_for(500ms);
  Must(client_->Delete("gone"));
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (!disposed && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(disposed);
  StatusOr<client::GetResult> after = client_->Get("parasim/" + server_->id + "/gone/info", 1500ms);
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(after->sessions.empty());
}

// A server of its own: killed, or stopped with SIGTERM.
TEST(ServerLifecycleTest, SigtermShutsDownCleanlyWithCompleteRecordings) {
  Server server = StartServer("term" + std::to_string(getpid()), testing::TestDomain(50));
  {
    auto c = MakeClient(server);
    Must(c->Create(Lockstep("rec")));
    Must(c->Step("rec", 1234));
  }
  server.process->Terminate();
  const std::optional<int> code = server.process->Wait(20s);
  ASSERT_TRUE(code.has_value()) << "no exit within 20 s after SIGTERM";
  EXPECT_EQ(*code, 0) << server.process->Log();
  EXPECT_NE(server.process->Log().find("stopped cleanly"), std::string::npos);
  const std::vector<std::string> runs = RunFolders(server.data_dir + "/rec");
  ASSERT_EQ(runs.size(), 1u);
  std::ifstream state(runs[0] + "/state.csv");
  std::string line, last;
  int lines = 0;
  while (std::getline(state, line)) {
    ++lines;
    last = line;
  }
  EXPECT_EQ(lines, 1 + 1235);  // header, t = 0 and 1234 samples
  EXPECT_NEAR(std::strtod(last.c_str(), nullptr), 12.34, 1e-9) << last;  // the time column
}

TEST(ServerLifecycleTest, ARecordedSessionIsReplayedAsAStream) {
  Server server = StartServer("rep" + std::to_string(getpid()), testing::TestDomain(70));
  auto c = MakeClient(server);
  Must(c->Create(Lockstep("before")));  // takes run 1: the flight's is 2
  Must(c->Create(Lockstep("flight")));
  const client::ReplyResult last = Must(c->Step("flight", 300));  // 3 s at 100 Hz
  ASSERT_TRUE(last.result_state.has_value());
  EXPECT_EQ(last.result_state->run, 2u);
  c.reset();
  server.process->Terminate();
  ASSERT_TRUE(server.process->Wait(20s).has_value());
  // Replay the recording under another server id, 2x real time, at 20 Hz: a sample every
  // 25 ms of wall time (the state stream keeps only the latest sample, so a reader slowed down
  // by a loaded machine must not fall a sample behind; at 10x, every 5 ms, it sometimes did).
  // It starts after 3 s, time enough for the watcher to discover it.
  ClientOptions o;
  o.domain_id = server.domain;
  o.server_id = "replay" + std::to_string(getpid());
  o.loopback_only = true;
  Client watcher(o);
  std::mutex mutex;
  std::vector<client::StateSample> received;
  client::SubscriptionCallbacks callbacks;
  callbacks.on_state = [&](const client::StateSample& st) {
    std::lock_guard<std::mutex> lock(mutex);
    received.push_back(st);
  };
  auto sub = watcher.Subscribe("parasim/" + o.server_id + "/flight/state", callbacks);
  ASSERT_TRUE(sub.ok());
  const std::vector<std::string> runs = RunFolders(server.data_dir + "/flight");
  ASSERT_EQ(runs.size(), 1u);
  testing::Process replay(
      {kReplayExe, runs[0], "--loopback", "--domain", std::to_string(server.domain), "--server-id",
       o.server_id, "--time-scale", "2", "--rate", "20", "--start-delay", "3"},
      ::testing::TempDir() + "/parasim_it_replay.log");
  const std::optional<int> code = replay.Wait(30s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << replay.Log();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GE(received.size(), 55u) << "3 s at 20 Hz: 61 samples";
  for (size_t i = 1; i < received.size(); ++i) {
    EXPECT_NEAR(received[i].sim_time_s - received[i - 1].sim_time_s, 0.05, 1e-6);
  }
  // The end of the replay is the state the server stepped to (to the CSV's 9 digits), as the
  // run the recording's folder names.
  EXPECT_EQ(received.back().run, last.result_state->run);
  EXPECT_NEAR(received.back().sim_time_s, last.result_state->sim_time_s, 1e-6);
  EXPECT_NEAR(received.back().altitude_m, last.result_state->altitude_m,
              1e-8 * last.result_state->altitude_m);
  EXPECT_NEAR(received.back().airspeed_m_s, last.result_state->airspeed_m_s, 1e-6);
}

// Two lifetimes of a server on one data directory: the first killed, the second reusing the
// session id. The killed one's rows are whole and complete up to its last reply, and the second
// lifetime records next to it instead of over it.
TEST(ServerLifecycleTest, AKilledServersRecordingIsWholeAndARestartDoesNotOverwriteIt) {
  const std::string id = "life" + std::to_string(getpid());
  {
    Server first = StartServer(id, testing::TestDomain(80));
    auto c = MakeClient(first);
    Must(c->Create(Lockstep("rec")));
    Must(c->Step("rec", 1234));
    c.reset();
    first.process->Kill();
    ASSERT_TRUE(first.process->Wait(20s).has_value());
  }
  Server second = StartServer(id, testing::TestDomain(80), /*keep_data=*/true);
  {
    auto c = MakeClient(second);
    Must(c->Create(Lockstep("rec")));
    Must(c->Step("rec", 10));
  }
  second.process->Terminate();
  ASSERT_TRUE(second.process->Wait(20s).has_value());
  const std::vector<std::string> runs = RunFolders(second.data_dir + "/rec");
  ASSERT_EQ(runs.size(), 2u);
  bool whole = false;
  const std::vector<std::string> killed = Lines(runs[0] + "/state.csv", &whole);
  EXPECT_TRUE(whole);
  ASSERT_EQ(killed.size(), 1u + 1235u);  // header, t = 0 and 1234 samples: the step's reply came
  EXPECT_NEAR(std::strtod(killed.back().c_str(), nullptr), 12.34, 1e-9) << killed.back();
  const std::vector<std::string> restarted = Lines(runs[1] + "/state.csv", &whole);
  EXPECT_TRUE(whole);
  EXPECT_EQ(restarted.size(), 1u + 11u);
  // The restarted server numbers its runs above the killed one's, which it read from the data
  // directory: run 1, then run 2.
  EXPECT_EQ(runs[0].substr(runs[0].size() - 6), "-run-1") << runs[0];
  EXPECT_EQ(runs[1].substr(runs[1].size() - 6), "-run-2") << runs[1];
}

// docs/recording.md's durability policy under repeated SIGKILLs at pseudo-random moments (seeded,
// printed; PARASIM_KILL_SEED repeats a sequence): a server on one data directory, restarted after
// every kill, runs two real-time sessions (a slow one, whose rows the 200 ms flush writes out, and
// a fast one, whose rows the 128-row flush does) and a lockstep one stepped over and over. After
// each kill every recording of every lifetime is read by the project's own readers (those of
// parasim-replay and `parasim spectrum`: a torn last line is dropped with a warning, never an
// error) and must be whole rows in time order; the earlier lifetimes' files are untouched. The loss
// is measured against what the server streamed before it died (each sample carries the wall time
// the server gave it): every event it streamed is on disk; of the state, at most the rows of one
// flush period are missing, and the streamed samples that are on disk are there exactly. The
// server checkpoints its sessions too: every checkpoint.txt is whole and, restored, goes on
// exactly as the recording after it.
// parasim-replay's bad usage: exit 2 and a message naming the flag, before any DDS is set up
// (the ids are keys and, as the server's, must be identifiers; a folder's name need not be one).
TEST(ReplayCliTest, BadUsageExitsTwoNamingTheFlag) {
  const std::string folder = testing::TempPath("replay cli " + std::to_string(getpid()));
  std::filesystem::create_directories(folder);
  std::ofstream(folder + "/state.csv") << "";
  const std::string quoted = "'" + folder + "'";
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--domain 233 " + quoted, "--domain: Value 233 not in range 0 to 232"},
      {"--time-scale nan " + quoted,
       "--time-scale: `nan` is not allowed: a finite number, 0 or more"},
      {"--rate 0 " + quoted, "--rate: `0` is not allowed: a finite number greater than 0"},
      {"--session .. " + quoted, "--session: invalid session id '..'"},
      {"--session ok --server-id .x " + quoted, "--server-id: invalid server id '.x'"},
      {quoted, "invalid session id 'replay cli " + std::to_string(getpid()) +
                   "': it contains a space at character 7; allowed: 1 to 64 characters from "
                   "[A-Za-z0-9_.-], not starting with '.' (from the recording's folder name; "
                   "give --session ID)"},
      {"--no-such-flag " + quoted, "--no-such-flag"},
  };
  for (const Case& c : cases) {
    const testing::CommandResult r = testing::RunCommand(kReplayExe, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
  std::filesystem::remove_all(folder);
}

// The CPUs of a Cpus_allowed_list line of /proc/<pid>/task/<tid>/status ("0-1,4"), or of the
// process's own status.
std::vector<int> CpusAllowed(const std::string& status_path) {
  std::ifstream in(status_path);
  std::vector<int> cpus;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Cpus_allowed_list:", 0) != 0) continue;
    std::istringstream list(line.substr(line.find(':') + 1));
    for (std::string range; std::getline(list, range, ',');) {
      const size_t dash = range.find('-');
      const int first = std::stoi(range.substr(0, dash));
      const int last = dash == std::string::npos ? first : std::stoi(range.substr(dash + 1));
      for (int cpu = first; cpu <= last; ++cpu) cpus.push_back(cpu);
    }
  }
  return cpus;
}

// The server's threads: each one's /proc/<pid>/task/<tid> folder and its name (its comm).
std::vector<std::pair<std::filesystem::path, std::string>> Threads(pid_t pid) {
  std::vector<std::pair<std::filesystem::path, std::string>> out;
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& task : std::filesystem::directory_iterator(tasks)) {
    std::ifstream comm(task.path() / "comm");
    std::string name;
    std::getline(comm, name);
    out.emplace_back(task.path(), name);
  }
  return out;
}

// The /proc/<pid>/task/<tid> folders of the server's threads of one name.
std::vector<std::filesystem::path> ThreadsNamed(pid_t pid, const std::string& thread_name) {
  std::vector<std::filesystem::path> out;
  for (const auto& [task, name] : Threads(pid)) {
    if (name == thread_name) out.push_back(task);
  }
  return out;
}

// The CPUs each of the server's bulk threads (named parasim-bulk) may run on.
std::vector<std::vector<int>> BulkThreadsCpus(pid_t pid) {
  std::vector<std::vector<int>> out;
  for (const auto& task : ThreadsNamed(pid, "parasim-bulk")) {
    out.push_back(CpusAllowed((task / "status").string()));
  }
  return out;
}

// One numeric field of /proc/<pid>/task/<tid>/stat (proc(5): 19 the nice value, 41 the
// scheduling policy) for each of the server's threads of one name.
std::vector<int> ThreadStatField(pid_t pid, const std::string& thread_name, int number) {
  std::vector<int> out;
  for (const auto& task : ThreadsNamed(pid, thread_name)) {
    std::ifstream stat_file(task / "stat");
    std::string stat;
    std::getline(stat_file, stat);
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // from field 3, the state
    std::string field;
    for (int i = 3; i <= number; ++i) fields >> field;
    out.push_back(std::stoi(field));
  }
  return out;
}

// Calls `read` every 20 ms until `done` holds for what it returned or `timeout` has passed, and
// returns the last reading (the threads set themselves up as they start, maybe after "ready").
template <typename Read, typename Done>
auto PollUntil(Read read, Done done, std::chrono::milliseconds timeout = 5s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto value = read();
  while (!done(value) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    value = read();
  }
  return value;
}

// bulk_spare_cpu (--bulk-spare-cpu): the bulk threads keep off the lowest CPU the server may
// use, and only then; the lockstep benchmark measures what it buys (bench/README.md).
TEST(ServerLifecycleTest, BulkThreadsSpareTheLowestCpuWhenAsked) {
  const std::vector<int> mine = CpusAllowed("/proc/self/status");
  if (mine.size() < 2) GTEST_SKIP() << "needs two CPUs, this process may use " << mine.size();
  const std::vector<int> spared(mine.begin() + 1, mine.end());
  const int domain = testing::TestDomain(37);
  for (const bool spare : {false, true}) {
    const std::string id = std::string(spare ? "spare" : "nospare") + std::to_string(getpid());
    Server server = StartServer(
        id, domain, false,
        spare ? std::vector<std::string>{"--bulk-spare-cpu"} : std::vector<std::string>{});
    const std::vector<int>& expected = spare ? spared : mine;
    const std::vector<std::vector<int>> bulk =
        PollUntil([&] { return BulkThreadsCpus(server.process->pid()); },
                  [&](const auto& cpus) {
                    return cpus == std::vector{expected, expected};
                  });
    ASSERT_EQ(bulk.size(), 2u) << "the default two bulk threads, named";
    for (const std::vector<int>& cpus : bulk) EXPECT_EQ(cpus, spare ? spared : mine);
    server.process->Terminate();
    EXPECT_EQ(server.process->Wait(20s), std::optional<int>(0)) << server.process->Log();
  }
}

// With one CPU, bulk_spare_cpu cannot spare one, nor cpu_partition split them: the server says
// so (bulk_spare_cpu once, not once per bulk thread) and runs with the bulk threads where they
// were.
TEST(ServerLifecycleTest, OnOneCpuBulkSpareCpuIsSaidOnceAndChangesNothing) {
  const std::string cpu = std::to_string(CpusAllowed("/proc/self/status").front());
  const std::string id = "onecpu" + std::to_string(getpid());
  const std::string log = ::testing::TempDir() + "/parasim_it_" + id + ".log";
  testing::Process server(
      {"/usr/bin/taskset", "-c", cpu, kServerExe, "--loopback", "--domain",
       std::to_string(testing::TestDomain(39)), "--server-id", id, "--data-dir", "", "--log-level",
       "info", "--bulk-spare-cpu", "--cpu-partition", "always"},
      log);
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  // Both bulk threads are past their set-up once they have lowered their nice value (after the
  // CPU choice); their affinity is still the one CPU.
  ASSERT_EQ(PollUntil([&] { return ThreadStatField(server.pid(), "parasim-bulk", 19); },
                      [](const std::vector<int>& nice) { return nice == std::vector<int>(2, 10); }),
            std::vector<int>(2, 10));
  for (const std::vector<int>& cpus : BulkThreadsCpus(server.pid())) {
    EXPECT_EQ(cpus, std::vector<int>{std::stoi(cpu)});
  }
  const std::string text = server.Log();
  const std::string warning = "bulk_spare_cpu needs two or more CPUs, this process has 1";
  const size_t first = text.find(warning);
  ASSERT_NE(first, std::string::npos) << text;
  EXPECT_EQ(text.find(warning, first + 1), std::string::npos) << "said once:\n" << text;
  EXPECT_NE(text.find("cpu_partition needs two or more CPUs, this process has 1; every thread "
                      "runs on every CPU"),
            std::string::npos)
      << text;
  server.Terminate();
  EXPECT_EQ(server.Wait(20s), std::optional<int>(0)) << server.Log();
}

// Every thread of the server but the bulk ones ("<name> <tid>"), with the CPUs it may run on.
std::map<std::string, std::vector<int>> OtherThreadsCpus(pid_t pid) {
  std::map<std::string, std::vector<int>> out;
  for (const auto& [task, name] : Threads(pid)) {
    if (name == "parasim-bulk") continue;
    out[name + " " + task.filename().string()] = CpusAllowed((task / "status").string());
  }
  return out;
}

// cpu_partition (--cpu-partition): the bulk threads on every CPU but the lowest, every other
// thread of the server (its main thread, the workers, Fast DDS') on the lowest alone; the
// lockstep benchmark measures what it buys (bench/README.md).
TEST(ServerLifecycleTest, CpuPartitionPutsTheBulkThreadsApartFromEveryOtherThread) {
  const std::vector<int> mine = CpusAllowed("/proc/self/status");
  if (mine.size() < 2) GTEST_SKIP() << "needs two CPUs, this process may use " << mine.size();
  const std::vector<int> bulk_cpus(mine.begin() + 1, mine.end());
  const std::string id = "partition" + std::to_string(getpid());
  Server server = StartServer(id, testing::TestDomain(126), false, {"--cpu-partition", "always"});
  const std::vector<std::vector<int>> bulk =
      PollUntil([&] { return BulkThreadsCpus(server.process->pid()); },
                [&](const auto& cpus) {
                  return cpus == std::vector{bulk_cpus, bulk_cpus};
                });
  EXPECT_EQ(bulk, (std::vector{bulk_cpus, bulk_cpus})) << "the default two bulk threads";
  // A session created and stepped by a client: every thread that serves it has started.
  std::unique_ptr<Client> client = MakeClient(server);
  Must(client->Create(Lockstep("p1")));
  Must(client->Step("p1", 100));
  const std::map<std::string, std::vector<int>> others = OtherThreadsCpus(server.process->pid());
  EXPECT_GE(others.size(), 4u) << "the main thread, two workers, Fast DDS' threads";
  size_t workers = 0;
  for (const auto& [thread, cpus] : others) {
    EXPECT_EQ(cpus, std::vector<int>{mine.front()}) << thread;
    workers += thread.rfind("parasim-worker", 0) == 0;
  }
  EXPECT_EQ(workers, 2u);
  EXPECT_NE(server.process->Log().find("cpu_partition: the server's threads on CPU " +
                                       std::to_string(mine.front())),
            std::string::npos)
      << server.process->Log();
  server.process->Terminate();
  EXPECT_EQ(server.process->Wait(20s), std::optional<int>(0)) << server.process->Log();
}

// cpu_partition while_bulk, the default: while no bulk work runs every thread may use every
// CPU; while a client runs an SM2 session to the ground again and again (one bulk session, and
// no other load), the bulk threads move to every CPU but the lowest and every other thread to
// the lowest; once the runs have ended, every thread is back on every CPU. The lockstep
// benchmark measures what it buys (bench/README.md).
TEST(ServerLifecycleTest, WhileBulkSplitsTheCpusOnlyWhileBulkWorkRuns) {
  const std::vector<int> mine = CpusAllowed("/proc/self/status");
  if (mine.size() < 2) GTEST_SKIP() << "needs two CPUs, this process may use " << mine.size();
  const std::vector<int> bulk_cpus(mine.begin() + 1, mine.end());
  const std::vector<int> lowest{mine.front()};
  const std::string id = "whilebulk" + std::to_string(getpid());
  Server server = StartServer(id, testing::TestDomain(127));  // the shipped configuration
  const pid_t pid = server.process->pid();
  auto all_on = [](const auto& threads, const std::vector<int>& cpus) {
    for (const auto& t : threads) {
      if (t != cpus) return false;
    }
    return !threads.empty();
  };
  auto others_on = [&](const std::map<std::string, std::vector<int>>& threads,
                       const std::vector<int>& cpus) {
    std::vector<std::vector<int>> each;
    for (const auto& [name, t] : threads) each.push_back(t);
    return all_on(each, cpus);
  };
  std::unique_ptr<Client> client = MakeClient(server);
  Must(client->Create(Lockstep("idle")));
  Must(client->Step("idle", 10));
  EXPECT_TRUE(all_on(BulkThreadsCpus(pid), mine)) << "no bulk work yet";
  EXPECT_TRUE(others_on(OtherThreadsCpus(pid), mine)) << "no bulk work yet";
  EXPECT_NE(server.process->Log().find("cpu_partition while_bulk:"), std::string::npos)
      << server.process->Log();

  std::unique_ptr<Client> runner = MakeClient(server, "runner");
  CreateRequest busy = Lockstep("busy");
  busy.model = "sm2";
  Must(runner->Create(busy));
  std::atomic<bool> stop{false};
  std::thread bulk_client([&] {
    while (!stop) {
      (void)runner->RunUntilAltitude("busy", 0.0, 120s);
      (void)runner->Reset("busy");
    }
  });
  using Split = std::pair<std::vector<std::vector<int>>, std::map<std::string, std::vector<int>>>;
  const Split split = PollUntil(
      [&] {
        return Split{BulkThreadsCpus(pid), OtherThreadsCpus(pid)};
      },
      [&](const Split& now) {
        return all_on(now.first, bulk_cpus) && others_on(now.second, lowest);
      },
      20s);
  stop = true;
  Must(client->Reset("busy"));  // cancels the run in progress
  bulk_client.join();
  EXPECT_TRUE(all_on(split.first, bulk_cpus)) << "the bulk threads while the runs went on";
  for (const auto& [thread, cpus] : split.second) EXPECT_EQ(cpus, lowest) << thread;
  const Split joined = PollUntil(
      [&] {
        return Split{BulkThreadsCpus(pid), OtherThreadsCpus(pid)};
      },
      [&](const Split& now) { return all_on(now.first, mine) && others_on(now.second, mine); },
      10s);
  EXPECT_TRUE(all_on(joined.first, mine)) << "the bulk threads after the runs";
  for (const auto& [thread, cpus] : joined.second) EXPECT_EQ(cpus, mine) << thread;
  // The lockstep session still answers, as before.
  Must(client->Step("idle", 10));
  server.process->Terminate();
  EXPECT_EQ(server.process->Wait(20s), std::optional<int>(0)) << server.process->Log();
}

// bulk_policy (--bulk-policy idle): the bulk threads, and only they, run under SCHED_IDLE.
TEST(ServerLifecycleTest, BulkThreadsTakeTheIdlePolicyWhenAsked) {
  const int domain = testing::TestDomain(38);
  for (const bool idle : {false, true}) {
    const std::string id = std::string(idle ? "idle" : "nice") + std::to_string(getpid());
    Server server = StartServer(
        id, domain, false,
        idle ? std::vector<std::string>{"--bulk-policy", "idle"} : std::vector<std::string>{});
    const int bulk_policy = idle ? SCHED_IDLE : SCHED_OTHER;
    const std::vector<int> bulk =
        PollUntil([&] { return ThreadStatField(server.process->pid(), "parasim-bulk", 41); },
                  [&](const std::vector<int>& policies) {
                    return policies == std::vector<int>(2, bulk_policy);
                  });
    EXPECT_EQ(bulk, std::vector<int>(2, bulk_policy)) << "the default two bulk threads";
    EXPECT_EQ(ThreadStatField(server.process->pid(), "parasim-worker", 41),
              std::vector<int>(2, SCHED_OTHER))
        << "the workers keep the normal policy";
    server.process->Terminate();
    EXPECT_EQ(server.process->Wait(20s), std::optional<int>(0)) << server.process->Log();
  }
}

TEST(ServerLifecycleTest, RecordingsSurviveRepeatedKillsWithinTheFlushPolicy) {
  using session::Recorder;
  const auto test_start = std::chrono::steady_clock::now();
  uint64_t seed = std::random_device{}();
  if (const char* env = std::getenv("PARASIM_KILL_SEED"); env != nullptr && *env != '\0') {
    seed = std::strtoull(env, nullptr, 10);
  }
  std::printf("kill seed %llu (PARASIM_KILL_SEED=%llu repeats these kill times)\n",
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  // After the first streamed samples: from at once to a few seconds in.
  std::uniform_real_distribution<double> kill_after_s(0.0, 2.0);
  constexpr int kKills = 7;
  // The policy's figures (session/recorder.h) and the recording's sample interval (the mission's
  // output interval: the sessions ask for no faster stream than that).
  const double dt_s =
      mission::LoadMission(kSource + "/config/missions/ard.yaml").integrator.output_interval_s;
  const double flush_wall_s = Recorder::kFlushInterval_ms * 1e-3;
  const int flush_rows = Recorder::kFlushRows;
  struct Rt {
    const char* id;
    double time_scale;
  };
  // 128 rows take 0.64 s of wall time at 2x (the 200 ms flush comes first) and 51 ms at 25x (the
  // row count does).
  const Rt realtime[] = {{"slow", 2.0}, {"fast", 25.0}};
  // The server stamps a sample with the wall time just after recording its row: what a preemption
  // of the server between the two may add to the wall time the unflushed samples span.
  constexpr double kStampAllowance_s = 0.02;
  // The server also checkpoints every session (docs/checkpoints.md): each checkpoint.txt left by
  // a kill is whole, and restored onto the mission it goes on exactly as the recording did.
  constexpr int kCheckpointInterval_s = 4;
  const auto ard = std::make_shared<const mission::Mission>(
      mission::LoadMission(kSource + "/config/missions/ard.yaml"));
  int checkpoints_checked = 0;

  const std::string id = "crash" + std::to_string(getpid());
  const int domain = testing::TestDomain(100);
  std::map<std::string, std::string> earlier;  // file of an earlier lifetime -> its bytes
  int kills_measured = 0;
  double worst_rows = 0, worst_span_s = 0;
  for (int kill = 0; kill < kKills; ++kill) {
    Server server = StartServer(id, domain, /*keep_data=*/kill > 0,
                                {"--checkpoint-interval", std::to_string(kCheckpointInterval_s)});
    ASSERT_FALSE(server.process->Exited()) << server.process->Log();
    auto c = MakeClient(server);
    std::mutex mutex;
    std::map<uint32_t, std::vector<client::StateSample>> streamed;  // by run
    std::map<uint32_t, std::vector<client::EventSample>> events;
    client::SubscriptionCallbacks callbacks;
    callbacks.on_state = [&](const client::StateSample& s) {
      std::lock_guard<std::mutex> lock(mutex);
      streamed[s.run].push_back(s);
    };
    callbacks.on_event = [&](const client::EventSample& e) {
      std::lock_guard<std::mutex> lock(mutex);
      events[e.run].push_back(e);
    };
    client::SubscribeOptions every;
    every.state_history_depth = 256;
    auto sub = c->Subscribe("parasim/" + id + "/*/*", callbacks, every);
    ASSERT_TRUE(sub.ok()) << sub.status().ToString();
    // The killed lifetime's sessions are offered back at their last checkpoint
    // (docs/checkpoints.md); this test declines them, to run its sessions anew under their ids.
    const client::ReplyResult listed = Must(c->List());
    for (const client::SessionInfoSample& s : listed.sessions) {
      EXPECT_EQ(s.status, client::SessionStatus::kOffered) << s.session_id;
      EXPECT_TRUE(kill > 0) << "a fresh data directory offers nothing";
      Must(c->Delete(s.session_id));
    }
    std::map<std::string, uint32_t> run_of;
    for (const Rt& rt : realtime) {
      CreateRequest r;
      r.session_id = rt.id;
      r.mission_name = "ard";
      r.clock_mode = ClockMode::kRealTime;
      r.time_scale = rt.time_scale;
      run_of[rt.id] = Must(c->Create(r)).sessions.at(0).run;
    }
    run_of["ls"] = Must(c->Create(Lockstep("ls"))).sessions.at(0).run;
    for (const Rt& rt : realtime) Must(c->Start(rt.id));
    // The kill's moment counts from the first streamed sample of each real-time session (a new
    // session's stream is discovered anew, which a loaded machine may take a while for).
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    auto all_streaming = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return !streamed[run_of["slow"]].empty() && !streamed[run_of["fast"]].empty();
    };
    while (!all_streaming() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(5ms);
    }
    ASSERT_TRUE(all_streaming()) << "no state sample within 10 s";
    // The lockstep session: the state of the last STEP answered before the kill.
    std::atomic<bool> stop{false};
    std::optional<client::StateSample> last_step;
    std::thread stepper([&] {
      while (!stop) {
        StatusOr<client::ReplyResult> r = c->Step("ls", 3, 1000ms);
        if (!r.ok() || !r->ok() || !r->result_state) break;
        {
          std::lock_guard<std::mutex> lock(mutex);
          last_step = r->result_state;
        }
        std::this_thread::sleep_for(2ms);  // busy, not a core's worth: other tests run alongside
      }
    });
    const double after_s = kill_after_s(rng);
    std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
    server.process->Kill();
    const bool died = server.process->Wait(20s).has_value();
    stop = true;
    stepper.join();  // its STEP in flight fails within its 1 s timeout
    ASSERT_TRUE(died) << "still running 20 s after SIGKILL";
    std::this_thread::sleep_for(200ms);  // samples the server sent before it died, still on the way
    sub.value().Stop();

    // Every recording of every lifetime: readable, whole rows in time order.
    std::map<std::string, std::string> now;
    std::map<uint32_t, sim::TimeHistory> state_of_run;
    std::map<uint32_t, session::RecordedEvents> events_of_run;
    for (const auto& session_dir : std::filesystem::directory_iterator(server.data_dir)) {
      for (const std::string& run : RunFolders(session_dir.path().string())) {
        for (const char* file : {"state.csv", "events.csv"}) {
          const std::string path = run + "/" + file;
          std::ifstream in(path, std::ios::binary);
          std::stringstream bytes;
          bytes << in.rdbuf();
          now[path] = bytes.str();
          const bool whole = !now[path].empty() && now[path].back() == '\n';
          std::vector<std::string> warnings;
          std::vector<double> times;
          try {
            if (std::string(file) == "state.csv") {
              sim::TimeHistory h = sim::ReadTimeHistoryCsv(path);
              for (const sim::Sample& s : h.samples) times.push_back(s.time_s);
              warnings = h.warnings;
              if (const auto n = session::RunOfFolderName(std::filesystem::path(run).filename())) {
                state_of_run[*n] = std::move(h);
              }
            } else {
              session::RecordedEvents e = session::ReadEventsCsv(path);
              for (size_t i = 1; i < e.events.size(); ++i) {
                EXPECT_GT(e.events[i].seq, e.events[i - 1].seq) << path << " row " << i + 1;
              }
              warnings = e.warnings;
              if (const auto n = session::RunOfFolderName(std::filesystem::path(run).filename())) {
                events_of_run[*n] = std::move(e);
              }
            }
          } catch (const InputError& e) {
            ADD_FAILURE() << "kill " << kill << ": " << e.what();
            continue;
          }
          // A torn last line (a flush the kill cut short) is dropped with a warning; no other.
          EXPECT_LE(warnings.size(), 1u) << path;
          EXPECT_EQ(warnings.size(), whole ? 0u : 1u) << path;
          if (!warnings.empty()) std::printf("  %s\n", warnings[0].c_str());
          // One row per sample interval (a run that ended may have a shorter last one).
          for (size_t i = 1; i < times.size(); ++i) {
            EXPECT_GT(times[i], times[i - 1]) << path << " row " << i + 1;
            if (i + 1 < times.size()) {
              EXPECT_NEAR(times[i] - times[i - 1], dt_s, 1e-9) << path << " row " << i + 1;
            }
          }
          // A file of an earlier lifetime is never written to again.
          if (const auto it = earlier.find(path); it != earlier.end()) {
            EXPECT_TRUE(it->second == now[path]) << path << " changed after its server died";
          }
        }
        const std::string checkpoint = run + "/checkpoint.txt";
        if (!std::filesystem::exists(checkpoint)) continue;
        std::ifstream in(checkpoint, std::ios::binary);
        std::stringstream blob;
        blob << in.rdbuf();
        StatusOr<std::unique_ptr<sim::Simulation>> restored =
            sim::Simulation::Restore(ard, blob.str());
        ASSERT_TRUE(restored.ok()) << checkpoint << ": " << restored.status().ToString();
        const auto n = session::RunOfFolderName(std::filesystem::path(run).filename());
        ASSERT_TRUE(n && state_of_run.count(*n)) << run;
        const std::vector<sim::Sample>& rows = state_of_run[*n].samples;
        sim::Simulation& copy = **restored;
        auto row = std::find_if(rows.begin(), rows.end(), [&](const sim::Sample& r) {
          return r.time_s == copy.current().time_s;
        });
        // The rows up to the checkpoint were written out before it.
        ASSERT_TRUE(row != rows.end())
            << checkpoint << " at t = " << copy.current().time_s << " s is beyond the recording";
        while (++row != rows.end()) {
          ASSERT_TRUE(copy.Advance().ok());
          ASSERT_EQ(copy.current().time_s, row->time_s) << checkpoint;
          ASSERT_EQ(copy.current().altitude_m, row->altitude_m) << checkpoint << " " << row->time_s;
          ASSERT_EQ(copy.current().q_deg_s, row->q_deg_s) << checkpoint << " " << row->time_s;
        }
        ++checkpoints_checked;
      }
    }
    earlier = std::move(now);

    // The loss, against what the server streamed before the kill.
    std::lock_guard<std::mutex> lock(mutex);
    std::printf("kill %d after %.3f s:", kill, after_s);
    for (const auto& [session_id, run] : run_of) {
      ASSERT_EQ(state_of_run.count(run), 1u) << session_id << " run " << run << " not recorded";
      const std::vector<sim::Sample>& disk = state_of_run[run].samples;
      const double disk_last_s = disk.empty() ? -1 : disk.back().time_s;
      // A streamed sample at or before the last row on disk is that row, exactly.
      std::vector<const client::StateSample*> unflushed;
      for (const client::StateSample& s : streamed[run]) {
        if (s.sim_time_s <= disk_last_s) {
          const auto row =
              std::lower_bound(disk.begin(), disk.end(), s.sim_time_s,
                               [](const sim::Sample& d, double t) { return d.time_s < t; });
          ASSERT_TRUE(row != disk.end() && row->time_s == s.sim_time_s)
              << session_id << ": streamed t = " << s.sim_time_s << " is not on disk";
          EXPECT_EQ(row->altitude_m, s.altitude_m) << session_id << " t = " << s.sim_time_s;
          EXPECT_EQ(row->airspeed_m_s, s.airspeed_m_s) << session_id << " t = " << s.sim_time_s;
        } else {
          unflushed.push_back(&s);
        }
      }
      // Every event streamed is on disk (events are written out before they are streamed).
      const std::vector<session::RecordedEvent>& on_disk = events_of_run[run].events;
      for (const client::EventSample& e : events[run]) {
        const auto row =
            std::find_if(on_disk.begin(), on_disk.end(),
                         [&](const session::RecordedEvent& r) { return r.seq == e.seq; });
        ASSERT_TRUE(row != on_disk.end()) << session_id << ": event " << e.seq << " " << e.name
                                          << " was streamed but is not on disk";
        EXPECT_EQ(row->name, e.name);
        EXPECT_NEAR(row->sim_time_s, e.sim_time_s, 5e-7);
      }
      if (session_id == "ls") {
        // Lockstep: everything up to the last STEP answered (rows are written out before the
        // reply).
        if (last_step) {
          EXPECT_GE(disk_last_s, last_step->sim_time_s) << "a STEP's rows were lost";
        }
        std::printf(" ls %.2f s on disk (last STEP answered: %.2f s);", disk_last_s,
                    last_step ? last_step->sim_time_s : -1.0);
        continue;
      }
      double lost_rows = 0, span_s = 0;
      if (!unflushed.empty()) {
        // All these rows were recorded since the last whole flush: fewer rows than a flush holds,
        // and within one flush interval of wall time (plus the wait for the sample that is due
        // to flush them: the largest gap between two of them, as the server stamped them).
        lost_rows = (unflushed.back()->sim_time_s - std::max(disk_last_s, 0.0)) / dt_s;
        EXPECT_LE(lost_rows, flush_rows + 1e-6) << session_id << " lost rows";
        double gap_s = 0;
        for (size_t i = 1; i < unflushed.size(); ++i) {
          gap_s =
              std::max(gap_s, (unflushed[i]->wall_time_ns - unflushed[i - 1]->wall_time_ns) * 1e-9);
        }
        span_s = (unflushed.back()->wall_time_ns - unflushed.front()->wall_time_ns) * 1e-9;
        EXPECT_LE(span_s, flush_wall_s + gap_s + kStampAllowance_s)
            << session_id << ": the unflushed samples were streamed over " << span_s
            << " s of wall time, the largest gap between two " << gap_s << " s";
        worst_rows = std::max(worst_rows, lost_rows);
        worst_span_s = std::max(worst_span_s, span_s);
      }
      if (!streamed[run].empty()) ++kills_measured;
      std::printf(" %s %.2f s streamed, %.2f s on disk (%.0f rows, %.0f ms of wall time lost);",
                  session_id.c_str(),
                  streamed[run].empty() ? -1.0 : streamed[run].back().sim_time_s, disk_last_s,
                  lost_rows, span_s * 1e3);
    }
    std::printf("\n");
  }
  std::printf(
      "worst loss: %.0f rows (at most %d), %.0f ms of wall time (at most %.0f ms and the "
      "wait for the next sample)\n",
      worst_rows, flush_rows, worst_span_s * 1e3, flush_wall_s * 1e3);
  // Every real-time session had streamed before it was killed: every loss was measured.
  EXPECT_EQ(kills_measured, 2 * kKills);
  std::printf("%d checkpoints restored and continued exactly as recorded\n", checkpoints_checked);
  EXPECT_GE(checkpoints_checked, kKills)
      << "a fast session is past 4 s of simulated time before its first sample is seen";
  EXPECT_LT(std::chrono::steady_clock::now() - test_start, 60s);
}

// A session id used again (DELETE and CREATE, RESET, a restart of the server on its data
// directory) gets a new run each time, so that a display can tell the old samples from the new:
// (run, seq) never repeats for (server, session), and seq restarts at 1 with every CREATE.
TEST(ServerLifecycleTest, AReusedSessionIdStartsANewRunEveryTimeAndRestartsDoNotReuseOne) {
  const std::string id = "runs" + std::to_string(getpid());
  const int domain = testing::TestDomain(90);
  std::vector<uint32_t> runs;
  std::mutex mutex;
  std::vector<client::StateSample> streamed;
  std::vector<client::EventSample> events;
  uint64_t first_step_seq = 0;
  {
    Server server = StartServer(id, domain);
    auto c = MakeClient(server);
    client::SubscriptionCallbacks callbacks;
    callbacks.on_state = [&](const client::StateSample& s) {
      std::lock_guard<std::mutex> lock(mutex);
      streamed.push_back(s);
    };
    callbacks.on_event = [&](const client::EventSample& e) {
      std::lock_guard<std::mutex> lock(mutex);
      events.push_back(e);
    };
    client::SubscribeOptions every;
    every.state_history_depth = 256;
    auto sub = c->Subscribe("parasim/" + id + "/s1/*", callbacks, every);
    ASSERT_TRUE(sub.ok()) << sub.status().ToString();
    std::this_thread::sleep_for(500ms);
    // Until the subscriber has a state of the run and its first event (seq 1): a new session's
    // writers are discovered anew, which a loaded machine may take longer for than a lifetime.
    auto wait_for_run = [&](uint32_t run, uint64_t first_event_seq) {
      const auto deadline = std::chrono::steady_clock::now() + 10s;
      while (std::chrono::steady_clock::now() < deadline) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          const bool state =
              std::any_of(streamed.begin(), streamed.end(),
                          [&](const client::StateSample& s) { return s.run == run; });
          const bool event =
              std::any_of(events.begin(), events.end(), [&](const client::EventSample& e) {
                return e.run == run && e.seq == first_event_seq;
              });
          if (state && event) return;
        }
        std::this_thread::sleep_for(10ms);
      }
      ADD_FAILURE() << "run " << run << " did not reach the subscriber";
    };
    for (int lifetime = 0; lifetime < 2; ++lifetime) {
      const client::ReplyResult created = Must(c->Create(Lockstep("s1")));
      ASSERT_EQ(created.sessions.size(), 1u);
      runs.push_back(created.sessions[0].run);
      const client::ReplyResult stepped = Must(c->Step("s1", 10));
      ASSERT_TRUE(stepped.result_state.has_value());
      EXPECT_EQ(stepped.result_state->run, runs.back());
      // The same mission and commands: the same seq, counted from 1 again.
      if (lifetime == 0) first_step_seq = stepped.result_state->seq;
      EXPECT_EQ(stepped.result_state->seq, first_step_seq);
      wait_for_run(runs.back(), 1);
      if (lifetime == 0) Must(c->Delete("s1"));
    }
    const client::ReplyResult reset = Must(c->Reset("s1"));
    ASSERT_TRUE(reset.result_state.has_value());
    runs.push_back(reset.result_state->run);
    EXPECT_EQ(reset.sessions.at(0).run, runs.back());
    EXPECT_GT(reset.result_state->seq, first_step_seq) << "seq goes on across a RESET";
    // The stream says so too (the reset run's events go on from the last seq of the run before).
    {
      const auto deadline = std::chrono::steady_clock::now() + 10s;
      while (std::chrono::steady_clock::now() < deadline) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (!streamed.empty() && streamed.back().run == runs.back()) break;
        }
        std::this_thread::sleep_for(10ms);
      }
    }
    sub.value().Stop();
    c.reset();
    server.process->Terminate();
    ASSERT_TRUE(server.process->Wait(20s).has_value());
  }
  {
    Server again = StartServer(id, domain, /*keep_data=*/true);
    auto c = MakeClient(again);
    const client::ReplyResult created = Must(c->Create(Lockstep("s1")));
    ASSERT_EQ(created.sessions.size(), 1u);
    runs.push_back(created.sessions[0].run);
    ASSERT_TRUE(created.result_state.has_value());
    EXPECT_EQ(created.result_state->seq, 1u);
    c.reset();
    again.process->Terminate();
    ASSERT_TRUE(again.process->Wait(20s).has_value());
  }
  ASSERT_EQ(runs.size(), 4u);
  for (size_t i = 1; i < runs.size(); ++i) EXPECT_GT(runs[i], runs[i - 1]) << i;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(streamed.empty());
    EXPECT_EQ(streamed.back().run, runs[2]);
    std::set<std::pair<uint32_t, uint64_t>> seen;
    std::set<uint32_t> stream_runs;
    for (const client::StateSample& s : streamed) {
      EXPECT_TRUE(seen.insert({s.run, s.seq}).second) << "run " << s.run << " seq " << s.seq;
      stream_runs.insert(s.run);
    }
    EXPECT_EQ(stream_runs, (std::set<uint32_t>{runs[0], runs[1], runs[2]}));
    std::set<std::pair<uint32_t, uint64_t>> seen_events;
    for (const client::EventSample& e : events) {
      EXPECT_TRUE(seen_events.insert({e.run, e.seq}).second) << e.name;
      EXPECT_TRUE(e.run == runs[0] || e.run == runs[1] || e.run == runs[2]) << e.run;
    }
    // The first CREATE's events and the second's both start at seq 1, told apart by the run.
    EXPECT_EQ(seen_events.count({runs[0], 1}), 1u);
    EXPECT_EQ(seen_events.count({runs[1], 1}), 1u);
  }
  // One recording folder per run, named with its number.
  const std::vector<std::string> folders =
      RunFolders(::testing::TempDir() + "/parasim_it_" + id + "/s1");
  ASSERT_EQ(folders.size(), runs.size());
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::string suffix = "-run-" + std::to_string(runs[i]);
    EXPECT_EQ(folders[i].substr(folders[i].size() - suffix.size()), suffix) << folders[i];
  }
}

TEST(ServerLifecycleTest, ClientsNoticeAKilledServerThroughLiveliness) {
  Server server = StartServer("kill" + std::to_string(getpid()), testing::TestDomain(60));
  auto c = MakeClient(server);
  std::atomic<bool> lost{false};
  c->OnServerLost([&](const client::ServerLost&) { lost = true; });
  std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(c->ServerAlive());
  const auto killed = std::chrono::steady_clock::now();
  server.process->Kill();
  while (!lost && std::chrono::steady_clock::now() - killed < 10s) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(lost) << "not noticed within 10 s";
  const double after_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(after_s, 4.0) << "the liveliness lease is 2 s";
  std::printf("server loss noticed %.2f s after SIGKILL\n", after_s);
}

}  // namespace
}  // namespace parasim
