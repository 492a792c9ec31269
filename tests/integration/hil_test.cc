// Hardware in the loop end to end (docs/hil.md): the real parasim-server and the example flight
// computer (client_examples/flight_computer.cc) as separate processes over DDS on loopback, on a
// domain of their own. The flight computer flies the ARD mission whose timeline has no deployment
// left (config/missions/ard_hil.yaml) from the sensor streams alone, firing the pyro channels;
// this test process watches the session's events and checks that the recovery sequence happens
// within stated tolerances of the published altitudes (docs/ard-reference.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "integration/client_support.h"
#include "parasim/client/parasim_client.h"
#include "process.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;

// Wall seconds one flight of the ARD-HIL (7,582 steps) may take with two others at once: 75-82 s
// were measured on a 2-core machine at a load average of 12-15 (scripts/hil-many.sh), where the
// same three flights with the reply writer filtering per reader had flown 11-14 s of their 151 s
// after 150 s and were all but stopped (docs/hil.md, "Several flight computers on one server").
constexpr double kFlightBound_s = 180;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kFlightComputerExe = PARASIM_FLIGHT_COMPUTER_EXE;

struct Published {
  const char* event;   // the session's event (the parachute's own record)
  double altitude_m;   // ard.yaml's [P] altitude of it
  double tolerance_m;  // see below
};

// Tolerances, from what separates the flight computer's sequence from the timeline's:
// - it acts at its 20 ms step boundaries (up to 20 ms late: 3.4 m at the mortar's 170 m/s,
//   1.4 m at the drogue's 70 m/s, 0.2 m under the mains);
// - the baro's lag (0.05 s: 3.5 m at 70 m/s, 0.5 m at 10 m/s), its 2-sample confirmation (20 ms)
//   and noise (2 Pa: 0.3 m at 6 km) delay the altitude-triggered actions;
// - its timers start at its own mortar fire, which its trigger confirmation (3 IMU samples)
//   delays by 20-40 ms: the drogue's events come that much later (7 m at 170 m/s).
// The altitudes of the timed main events follow the drogue release's.
const Published kSequence[] = {
    {"drogue.deployed", 13430, 12},          // [P] 3.34 s
    {"drogue.stage2_disreefed", 12546, 12},  // [P] 9.34 s
    {"drogue.released", 6461, 8},            // [P] bridles cut at 6461 m
    {"main.deployed", 6364, 10},             // [P] 82.30 s
    {"main.stage2_disreefed", 6092, 10},     // [P] 88.30 s
    {"main.stage3_disreefed", 5950, 10},     // [P] 94.55 s
    {"main.bridle_cut", 5360, 3},            // [P] one bridle at 5360 m
};

struct Flight {
  int exit_code = -1;
  std::string log;
  std::map<std::string, client::EventSample> first;  // by event name
  std::vector<client::EventSample> all;
};

class HilTest : public ::testing::Test {
 protected:
  // A server of each test's own (see TheSameFlightComputerGivesTheSameFlightTwice).
  void SetUp() override {
    static int servers = 0;
    domain_ = testing::TestDomain(0);
    server_id_ = "hil" + std::to_string(getpid()) + "-" + std::to_string(++servers);
    server_ = std::make_unique<testing::Process>(
        std::vector<std::string>{kServerExe, "--loopback", "--domain", std::to_string(domain_),
                                 "--server-id", server_id_, "--data-dir", "", "--log-level",
                                 "info"},
        ::testing::TempDir() + "/parasim_hil_server.log");
    ASSERT_TRUE(server_->WaitForLog("ready", 20s)) << server_->Log();
    client_ = std::make_unique<client::Client>(
        testing::LoopbackClientOptions(domain_, server_id_, "hil-test"));
    ASSERT_TRUE(client_->WaitForServer(10s).ok());
  }
  // Also after a SetUp that failed half-way (the server could not be started, or never became
  // ready): only what was made is taken down.
  void TearDown() override {
    client_.reset();
    if (server_) {
      server_->Terminate();
      server_->Wait(20s);
      server_.reset();
    }
  }

  // The flight computer flies session `session` to its end on the suite's server, or on the
  // one given; the events as this process saw them.
  static Flight Fly(const std::string& session, const std::vector<std::string>& extra = {}) {
    return Fly(session, domain_, server_id_, client_.get(), extra);
  }
  static Flight Fly(const std::string& session, int domain, const std::string& server_id,
                    client::Client* watcher, const std::vector<std::string>& extra = {}) {
    Flight f;
    std::mutex mutex;
    client::SubscriptionCallbacks callbacks;
    callbacks.on_event = [&](const client::EventSample& e) {
      std::lock_guard<std::mutex> lock(mutex);
      f.all.push_back(e);
      f.first.emplace(e.name, e);
    };
    auto sub = watcher->Subscribe("parasim/" + server_id + "/" + session + "/events", callbacks);
    EXPECT_TRUE(sub.ok()) << sub.status().ToString();
    std::vector<std::string> args = {
        kFlightComputerExe, "--loopback", "--domain",  std::to_string(domain),
        "--server",         server_id,    "--session", session,
        "--timeout",        "60"};
    args.insert(args.end(), extra.begin(), extra.end());
    testing::Process fc(args, ::testing::TempDir() + "/parasim_hil_fc_" + session + ".log");
    const std::optional<int> rc = fc.Wait(600s);
    if (!rc) fc.Kill();
    f.exit_code = rc.value_or(-1);
    f.log = fc.Log();
    // The events written before the flight computer's last reply are in flight at most briefly.
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (f.first.count("main.bridle_cut")) break;
      }
      std::this_thread::sleep_for(20ms);
    }
    std::this_thread::sleep_for(200ms);
    if (sub.ok()) {
      client::Subscription stopped = std::move(sub).value();
      stopped.Stop();
    }
    std::lock_guard<std::mutex> lock(mutex);
    return f;
  }

  static int domain_;
  static std::string server_id_;
  static std::unique_ptr<testing::Process> server_;
  static std::unique_ptr<client::Client> client_;
};

int HilTest::domain_ = 0;
std::string HilTest::server_id_;
std::unique_ptr<testing::Process> HilTest::server_;
std::unique_ptr<client::Client> HilTest::client_;

TEST_F(HilTest, TheFlightComputerFliesTheArdSequenceFromItsSensorsAlone) {
  const Flight f = Fly("fc1");
  ASSERT_EQ(f.exit_code, 0) << f.log;
  for (const Published& p : kSequence) {
    SCOPED_TRACE(p.event);
    const auto it = f.first.find(p.event);
    ASSERT_NE(it, f.first.end()) << f.log;
    EXPECT_NEAR(it->second.altitude_m, p.altitude_m, p.tolerance_m)
        << "at t = " << it->second.sim_time_s << " s\n"
        << f.log;
  }
  // In the published order, and every deployment is a pyro channel's, none the timeline's.
  double last_s = -1;
  for (const Published& p : kSequence) {
    EXPECT_GE(f.first.at(p.event).sim_time_s, last_s) << p.event;
    last_s = f.first.at(p.event).sim_time_s;
  }
  for (const char* pyro :
       {"pyro_mortar", "pyro_drogue_reefing_cutters", "pyro_drogue_bridle_cutters",
        "pyro_main_mortar", "pyro_main_reefing_cutters_1", "pyro_main_reefing_cutters_2",
        "pyro_main_bridle_cutter"}) {
    ASSERT_TRUE(f.first.count(pyro)) << pyro;
    EXPECT_EQ(f.first.at(pyro).kind, client::EventKind::kCommandApplied) << pyro;
    EXPECT_EQ(f.first.at(pyro).message.find("no effect"), std::string::npos)
        << pyro << ": " << f.first.at(pyro).message;
  }
  // The device delays: the drogue's line stretch 3.34 s after its mortar fired.
  EXPECT_NEAR(f.first.at("pyro_mortar").sim_time_s - f.first.at("pyro_mortar_fired").sim_time_s,
              3.34, 1e-9);
  EXPECT_NEAR(
      f.first.at("pyro_main_mortar").sim_time_s - f.first.at("pyro_main_mortar_fired").sim_time_s,
      1.32, 1e-9);
}

TEST_F(HilTest, TheSameFlightComputerGivesTheSameFlightTwice) {
  // Sensors seeded by the mission, commands at step boundaries: a second flight is the first,
  // also on another server process (several on one server:
  // ThreeFlightComputersAtOnceAndThreeMoreAfterThemAllFinishInTime).
  const Flight a = Fly("twice_a");
  const int domain = testing::TestDomain(1);
  const std::string server_id = "hilb" + std::to_string(getpid());
  testing::Process server({kServerExe, "--loopback", "--domain", std::to_string(domain),
                           "--server-id", server_id, "--data-dir", "", "--log-level", "info"},
                          ::testing::TempDir() + "/parasim_hil_server_b.log");
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  client::Client watcher(testing::LoopbackClientOptions(domain, server_id, "hil-test-b"));
  ASSERT_TRUE(watcher.WaitForServer(10s).ok());
  const Flight b = Fly("twice_b", domain, server_id, &watcher);
  server.Terminate();
  server.Wait(20s);
  ASSERT_EQ(a.exit_code, 0) << a.log;
  ASSERT_EQ(b.exit_code, 0) << b.log;
  for (const Published& p : kSequence) {
    ASSERT_TRUE(a.first.count(p.event) && b.first.count(p.event)) << p.event;
    EXPECT_EQ(a.first.at(p.event).sim_time_s, b.first.at(p.event).sim_time_s) << p.event;
    EXPECT_EQ(a.first.at(p.event).altitude_m, b.first.at(p.event).altitude_m) << p.event;
    EXPECT_EQ(a.first.at(p.event).riser_force_N, b.first.at(p.event).riser_force_N) << p.event;
  }
}

// Several flight computers on one server (docs/hil.md, "Several flight computers on one
// server"): three at once, then three more one after the other on the same server, each a
// process of its own. Every flight finishes, within a bound far below the 60 s stalls seen
// before, with no step that waited for its sensor samples.
TEST_F(HilTest, ThreeFlightComputersAtOnceAndThreeMoreAfterThemAllFinishInTime) {
  struct Run {
    std::string session;
    std::unique_ptr<testing::Process> process;
    std::chrono::steady_clock::time_point start;
    double wall_s = 0;
    int exit_code = -1;
  };
  auto start = [&](const std::string& session) {
    Run r;
    r.session = session;
    r.start = std::chrono::steady_clock::now();
    r.process = std::make_unique<testing::Process>(
        std::vector<std::string>{kFlightComputerExe, "--loopback", "--domain",
                                 std::to_string(domain_), "--server", server_id_, "--session",
                                 session, "--timeout", "60", "--json"},
        ::testing::TempDir() + "/parasim_hil_many_" + session + ".log");
    return r;
  };
  auto finish = [&](Run& r) {
    const std::optional<int> rc = r.process->Wait(600s);
    if (!rc) r.process->Kill();
    r.exit_code = rc.value_or(-1);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
  };
  std::vector<Run> runs;
  for (const char* session : {"many1", "many2", "many3"}) runs.push_back(start(session));
  for (Run& r : runs) finish(r);
  for (const char* session : {"after1", "after2", "after3"}) {
    runs.push_back(start(session));
    finish(runs.back());
  }
  for (const Run& r : runs) {
    const std::string log = r.process->Log();
    std::printf("[ flight   ] %s: exit %d, %.1f s wall; %s\n", r.session.c_str(), r.exit_code,
                r.wall_s, log.substr(0, log.find("\"fired\"")).c_str());
    EXPECT_EQ(r.exit_code, 0) << r.session << "\n" << log;
    EXPECT_EQ(log.find("no sensor samples"), std::string::npos) << r.session << "\n" << log;
    EXPECT_NE(log.find("\"late_samples\":0"), std::string::npos) << r.session << "\n" << log;
    EXPECT_LT(r.wall_s, kFlightBound_s) << r.session << "\n" << log;
  }
}

// FIRE is safe to repeat (docs/hil.md, "Pyro channels"): a channel fires once per run, and a
// FIRE of a channel already fired is answered OK with a note, firing nothing.
TEST_F(HilTest, AFireRepeatedFiresOnceAndIsAnsweredOkBothTimes) {
  std::mutex mutex;
  std::vector<client::EventSample> events;
  client::SubscriptionCallbacks callbacks;
  callbacks.on_event = [&](const client::EventSample& e) {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(e);
  };
  auto sub = client_->Subscribe("parasim/" + server_id_ + "/again/events", callbacks);
  ASSERT_TRUE(sub.ok());
  client::CreateRequest create;
  create.session_id = "again";
  create.mission_name = "ard_hil";
  create.clock_mode = client::ClockMode::kLockstep;
  const auto created = client_->Create(create, 10s);
  ASSERT_TRUE(created.ok() && created->ok()) << (created.ok() ? created->message : "");
  client::CommandRequest step;
  step.kind = client::CommandKind::kStep;
  step.session_id = "again";
  step.step_duration_s = 0.2;
  ASSERT_TRUE(client_->Call(step, 10s).ok());
  const auto first = client_->Fire("again", "mortar", 10s);
  ASSERT_TRUE(first.ok() && first->ok()) << (first.ok() ? first->message : "");
  EXPECT_TRUE(first->message.empty()) << first->message;
  const auto second = client_->Fire("again", "mortar", 10s);  // the retry of a lost reply
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->code, StatusCode::kOk) << second->message;
  EXPECT_NE(second->message.find("'mortar' already fired at t = 0.2 s"), std::string::npos)
      << second->message;
  // Both replies carry the same state: the second changed nothing.
  ASSERT_TRUE(first->result_state && second->result_state);
  EXPECT_EQ(first->result_state->sim_time_s, second->result_state->sim_time_s);
  step.step_duration_s = 4.0;  // past the mortar's 3.34 s
  ASSERT_TRUE(client_->Call(step, 10s).ok());
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  auto count = [&](const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    return std::count_if(events.begin(), events.end(),
                         [&](const client::EventSample& e) { return e.name == name; });
  };
  while (count("drogue.deployed") == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(count("pyro_mortar_fired"), 1);
  EXPECT_EQ(count("pyro_mortar"), 1);
  EXPECT_EQ(count("drogue.deployed"), 1);
  EXPECT_TRUE(client_->Delete("again", 10s).ok());
}

// The flight computer sends a FIRE again when its reply does not come: with the first reply to
// each of its seven channels taken as lost (the server got each FIRE), it still flies the whole
// sequence, each channel fired once, and says it sent seven FIREs again.
TEST_F(HilTest, TheFlightComputerRetriesAFireWhoseReplyWasLost) {
  const Flight f = Fly("retry", {"--lose-fire-replies", "7", "--fire-timeout", "5"});
  ASSERT_EQ(f.exit_code, 0) << f.log;
  EXPECT_NE(f.log.find("FIRE mortar: no reply in 5.000 s; sending it again"), std::string::npos)
      << f.log;
  EXPECT_NE(f.log.find("FIRE mortar: pyro channel 'mortar' already fired at t = "),
            std::string::npos)
      << f.log;
  EXPECT_NE(f.log.find("7 FIREs sent again"), std::string::npos) << f.log;
  std::map<std::string, int> fired;
  for (const client::EventSample& e : f.all) {
    if (e.name.rfind("pyro_", 0) == 0) ++fired[e.name];
  }
  for (const char* pyro :
       {"pyro_mortar", "pyro_drogue_reefing_cutters", "pyro_drogue_bridle_cutters",
        "pyro_main_mortar", "pyro_main_reefing_cutters_1", "pyro_main_reefing_cutters_2",
        "pyro_main_bridle_cutter"}) {
    EXPECT_EQ(fired[pyro], 1) << pyro;
    EXPECT_EQ(fired[std::string(pyro) + "_fired"], 1) << pyro;
  }
  for (const Published& p : kSequence) {
    ASSERT_TRUE(f.first.count(p.event)) << p.event;
    EXPECT_NEAR(f.first.at(p.event).altitude_m, p.altitude_m, p.tolerance_m) << p.event;
  }
}

}  // namespace
}  // namespace parasim
