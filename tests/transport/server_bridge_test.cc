// The server bridge's discovery probe (transport/server_bridge.h): the count the server's
// transport watch reads (app/wedge_watch.h), with the real participant on a loopback domain of
// the test's own.
#include "transport/server_bridge.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "session/session_manager.h"
#include "test_utilities/test_domain.h"

namespace parasim::transport {
namespace {

using namespace std::chrono_literals;

ServerBridgeOptions Options(double probe_period_s) {
  ServerBridgeOptions o;
  o.server_id = "probe" + std::to_string(getpid());
  o.domain_id = testing::ClaimTestDomain();
  o.loopback_only = true;
  o.discovery_probe_period_s = probe_period_s;
  return o;
}

session::ManagerOptions ManagerOptions() {
  session::ManagerOptions m;
  m.missions_dir = PARASIM_SOURCE_DIR "/config/missions";
  m.data_dir = "";
  return m;
}

template <typename Predicate>
bool WaitUntil(Predicate done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

TEST(ServerBridgeTest, TheDiscoveryProbeCountsEveryProbeTheServerDiscoveredUntilStop) {
  ServerBridge bridge(Options(0.3));
  session::SessionManager manager(ManagerOptions(), &bridge);
  EXPECT_EQ(bridge.discovery_probes_passed(), 0u);  // probes start with Serve
  bridge.Serve(&manager);
  EXPECT_TRUE(WaitUntil([&] { return bridge.discovery_probes_passed() >= 3; }, 20s))
      << bridge.discovery_probes_passed();
  const auto stop_start = std::chrono::steady_clock::now();
  bridge.Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - stop_start, 5s);  // a probe under way ends
  const uint64_t at_stop = bridge.discovery_probes_passed();
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(bridge.discovery_probes_passed(), at_stop);
  manager.Stop();
}

TEST(ServerBridgeTest, WithoutAPeriodThereIsNoProbe) {
  ServerBridge bridge(Options(0));
  session::SessionManager manager(ManagerOptions(), &bridge);
  bridge.Serve(&manager);
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(bridge.discovery_probes_passed(), 0u);
  bridge.Stop();
  manager.Stop();
}

}  // namespace
}  // namespace parasim::transport
