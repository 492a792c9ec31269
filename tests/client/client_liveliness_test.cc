// A killed server (SIGKILL) noticed by the client through DDS liveliness: OnServerLost and the
// subscriptions' on_liveliness. Each test stops what earlier ones started (at most four
// participants per process, see loopback_fixture.h), so the binary also runs as one process.
//
// Fast DDS 2.9.1 asserts every AUTOMATIC writer a participant knows whenever any remote
// participant's liveliness message arrives (fixed upstream by Fast-DDS PR #4501, 2024, in 2.10.x
// and later, not in Debian 12's 2.9.1). So a killed server's AUTOMATIC writers stay "alive" while
// another parasim server runs, until the killed participant's lease expires (20 s by default).
// The tests show the three cases: alone (AUTOMATIC, within the lease), among others with
// MANUAL_BY_TOPIC on its ServerInfo writer (within the lease), among others with AUTOMATIC only
// (the participant lease).
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "loopback_fixture.h"
#include "parasim/client/parasim_client.h"

namespace parasim::client {
namespace {

using std::chrono::milliseconds;
using testing::ChildProcess;
using testing::Clock;
using testing::Collector;
using testing::Keys;
using testing::MsSince;

// The liveliness lease of config/qos/parasim_qos.xml (writers offer it, readers request it; Fast
// DDS declares a writer not alive when the reader's requested lease passes without assertion).
constexpr int kLeaseMs = 2000;

// What OnServerLost reported, thread-safe.
class LostWatch {
 public:
  void Attach(Client& client) {
    client.OnServerLost(
        [this](const ServerLost& l) {
          std::lock_guard<std::mutex> lock(mutex_);
          lost_.push_back(l);
          cv_.notify_all();
        },
        [this](const std::string&) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++alive_;
          cv_.notify_all();
        });
  }
  bool WaitAlive(milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return alive_ > 0; });
  }
  // Milliseconds from `since` until the first loss, or -1 after `timeout`.
  double WaitLost(Clock::time_point since, milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [&] { return !lost_.empty(); })) return -1;
    return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
  }
  std::vector<ServerLost> lost() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lost_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<ServerLost> lost_;
  int alive_ = 0;
};

class ClientLivelinessTest : public testing::FakeServerTest {
 protected:
  void SetUp() override { StopAll(); }
  // A SIGKILLed server leaves its shared-memory segments in /dev/shm; `fastdds shm clean`
  // removes those of dead processes only.
  static void TearDownTestSuite() {
    StopAll();
    if (std::system("fastdds shm clean > /dev/null 2>&1") != 0) {
      std::printf("[ note     ] 'fastdds shm clean' failed; /dev/shm may keep fastrtps_* files\n");
    }
  }
};

TEST_F(ClientLivelinessTest, KilledServerIsNoticedThroughLivelinessWithinTheLease) {
  ChildProcess& server = Server("fakeK");
  Client& client = ClientOf("fakeK");
  LostWatch watch;
  watch.Attach(client);
  Collector collector;
  StatusOr<Subscription> sub = client.Subscribe("parasim/fakeK/*/state", collector.Callbacks());
  ASSERT_TRUE(sub.ok());
  ASSERT_TRUE(
      collector.WaitForKeys(Keys({"fakeK/s1/state", "fakeK/s2/state"}), milliseconds(10000)));
  ASSERT_TRUE(watch.WaitAlive(milliseconds(20000)));
  EXPECT_TRUE(client.ServerAlive());
  // Alive for longer than the lease: liveliness is being asserted, nothing is reported lost.
  std::this_thread::sleep_for(milliseconds(kLeaseMs + 500));
  EXPECT_TRUE(client.ServerAlive());
  EXPECT_TRUE(collector.Liveliness().empty());

  const auto killed = Clock::now();
  server.Kill();
  const double lost_ms = watch.WaitLost(killed, milliseconds(4 * kLeaseMs));
  ASSERT_GE(lost_ms, 0) << "OnServerLost not called within " << 4 * kLeaseMs << " ms";
  std::printf("[ measure  ] SIGKILL -> OnServerLost after %.1f ms (AUTOMATIC, lease %d ms)\n",
              lost_ms, kLeaseMs);
  EXPECT_LE(lost_ms, kLeaseMs + 500.0);  // the lease plus the reader's check
  const std::vector<ServerLost> lost = watch.lost();
  EXPECT_EQ(lost[0].server_id, "fakeK");
  EXPECT_NE(lost[0].reason.find("liveliness lost"), std::string::npos) << lost[0].reason;
  EXPECT_FALSE(client.ServerAlive());
  // The state readers' writers are reported too, each once.
  ASSERT_TRUE(collector.WaitFor([&] { return collector.liveliness_locked().size() >= 2; },
                                milliseconds(2 * kLeaseMs)));
  std::set<std::string> sessions;
  for (const WriterLiveliness& l : collector.Liveliness()) {
    EXPECT_FALSE(l.alive);
    EXPECT_EQ(l.server_id, "fakeK");
    EXPECT_EQ(l.stream, Stream::kState);
    sessions.insert(l.session_id);
  }
  EXPECT_EQ(sessions, (std::set<std::string>{"s1", "s2"}));
  EXPECT_EQ(collector.Liveliness().size(), 2u);
}

// A watch set up after the Client has already seen the server alive hears of it at once (the
// race the other tests could lose when discovery beat their OnServerLost: their WaitAlive then
// waited for an event that had passed).
TEST_F(ClientLivelinessTest, WatchSetUpAfterTheServerIsAliveIsToldItIsAlive) {
  Server("fakeK");
  Client& client = ClientOf("fakeK");
  const auto deadline = Clock::now() + milliseconds(20000);
  while (!client.ServerAlive() && Clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  ASSERT_TRUE(client.ServerAlive());
  LostWatch watch;
  watch.Attach(client);
  EXPECT_TRUE(watch.WaitAlive(milliseconds(0))) << "on_alive not called by OnServerLost itself";
}

TEST_F(ClientLivelinessTest, KilledServerAmongOthersIsNoticedWithManualByTopicLiveliness) {
  Server("fakeA");  // another server: its liveliness messages would mask an AUTOMATIC writer
  ChildProcess& server = Server("fakeM", {"--manual-liveliness"});
  Client& client = ClientOf("fakeM");
  LostWatch watch;
  watch.Attach(client);
  ASSERT_TRUE(watch.WaitAlive(milliseconds(20000)));
  std::this_thread::sleep_for(milliseconds(kLeaseMs + 500));
  EXPECT_TRUE(client.ServerAlive()) << "MANUAL_BY_TOPIC is asserted every 0.5 s";

  const auto killed = Clock::now();
  server.Kill();
  const double lost_ms = watch.WaitLost(killed, milliseconds(4 * kLeaseMs));
  ASSERT_GE(lost_ms, 0) << "OnServerLost not called within " << 4 * kLeaseMs << " ms";
  std::printf(
      "[ measure  ] SIGKILL -> OnServerLost after %.1f ms (MANUAL_BY_TOPIC, lease %d ms, "
      "another server running)\n",
      lost_ms, kLeaseMs);
  EXPECT_LE(lost_ms, kLeaseMs + 500.0);
  EXPECT_NE(watch.lost()[0].reason.find("MANUAL_BY_TOPIC"), std::string::npos)
      << watch.lost()[0].reason;
}

// Characterises Fast DDS 2.9.1 as it is (see the file comment): with only AUTOMATIC liveliness,
// a killed server among others is noticed when its participant lease expires. The test only
// requires that it is noticed in the end; it prints how long that took.
TEST_F(ClientLivelinessTest, KilledAutomaticServerAmongOthersIsNoticedByItsParticipantLease) {
  Server("fakeA");
  ChildProcess& server = Server("fakeK");
  Client& client = ClientOf("fakeK");
  LostWatch watch;
  watch.Attach(client);
  ASSERT_TRUE(watch.WaitAlive(milliseconds(20000)));
  const auto killed = Clock::now();
  server.Kill();
  const double lost_ms = watch.WaitLost(killed, milliseconds(30000));
  ASSERT_GE(lost_ms, 0) << "OnServerLost not called within 30 s";
  std::printf(
      "[ measure  ] SIGKILL -> OnServerLost after %.1f ms (AUTOMATIC, another server "
      "running: %s)\n",
      lost_ms, watch.lost()[0].reason.c_str());
}

}  // namespace
}  // namespace parasim::client
