// Hardware in the loop end to end (docs/hil.md): the real parasim-server and the example flight
// computer (client_examples/flight_computer.cc) as separate processes over DDS on loopback, on a
// domain of their own. The flight computer flies the ARD mission whose timeline has no deployment
// left (config/missions/ard_hil.yaml) from the sensor streams alone, firing the pyro channels;
// this test process watches the session's events and checks that the recovery sequence happens
// within stated tolerances of the published altitudes (docs/ard-reference.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "parasim/client/parasim_client.h"
#include "process.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;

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
    server_ =
        new testing::Process({kServerExe, "--loopback", "--domain", std::to_string(domain_),
                              "--server-id", server_id_, "--data-dir", "", "--log-level", "info"},
                             ::testing::TempDir() + "/parasim_hil_server.log");
    ASSERT_TRUE(server_->WaitForLog("ready", 20s)) << server_->Log();
    client::ClientOptions o;
    o.domain_id = domain_;
    o.server_id = server_id_;
    o.loopback_only = true;
    o.client_id = "hil-test-" + std::to_string(getpid());
    client_ = new client::Client(o);
    ASSERT_TRUE(client_->WaitForServer(10s).ok());
  }
  void TearDown() override {
    delete client_;
    server_->Terminate();
    server_->Wait(20s);
    delete server_;
  }

  // The flight computer flies session `session` to its end on the suite's server, or on the
  // one given; the events as this process saw them.
  static Flight Fly(const std::string& session) {
    return Fly(session, domain_, server_id_, client_);
  }
  static Flight Fly(const std::string& session, int domain, const std::string& server_id,
                    client::Client* watcher) {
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
    testing::Process fc({kFlightComputerExe, "--loopback", "--domain", std::to_string(domain),
                         "--server", server_id, "--session", session, "--timeout", "60"},
                        ::testing::TempDir() + "/parasim_hil_fc_" + session + ".log");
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
  static testing::Process* server_;
  static client::Client* client_;
};

int HilTest::domain_ = 0;
std::string HilTest::server_id_;
testing::Process* HilTest::server_ = nullptr;
client::Client* HilTest::client_ = nullptr;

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
  // also on another server process. (Each flight on a server of its own: several flight
  // computers one after the other on one server stall now and then, docs/hil.md, "Left to do".)
  const Flight a = Fly("twice_a");
  const int domain = testing::TestDomain(1);
  const std::string server_id = "hilb" + std::to_string(getpid());
  testing::Process server({kServerExe, "--loopback", "--domain", std::to_string(domain),
                           "--server-id", server_id, "--data-dir", "", "--log-level", "info"},
                          ::testing::TempDir() + "/parasim_hil_server_b.log");
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  client::ClientOptions o;
  o.domain_id = domain;
  o.server_id = server_id;
  o.loopback_only = true;
  o.client_id = "hil-test-b-" + std::to_string(getpid());
  client::Client watcher(o);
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

}  // namespace
}  // namespace parasim
