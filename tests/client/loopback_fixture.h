// Shared by the client's loopback tests: fake server processes (parasim_fake_server), one Client
// per server id, and a thread-safe collector of what a subscription received.
//
// Domain id: $PARASIM_TEST_DOMAIN if set, else 1 + pid % 200 (as tests/transport does), so that
// test processes ctest runs in parallel do not see each other. Every participant uses the
// loopback profile. Fake servers and clients are started on first use and kept for the whole
// process (docs/transport.md saw a participant re-created in the same process take seconds longer
// to match); under ctest each test case is its own process and starts only what it uses.
//
// Keep at most four participants alive per test process: the loopback profile's unicast
// discovery reaches participant ids 0..3 of the host only (Fast DDS' default
// maxInitialPeersRange of 4), and two participants with higher ids never find each other.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "parasim/client/parasim_client.h"
#include "test_utilities/child_process.h"
#include "test_utilities/test_domain.h"

namespace parasim::client::testing {

using parasim::testing::ChildProcess;

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

inline int TestDomain() { return parasim::testing::ClaimTestDomain(); }

inline double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The liveliness lease of config/qos/parasim_qos.xml (writers offer it, readers request it; Fast
// DDS declares a writer not alive when the reader's requested lease passes without assertion).
constexpr int kLeaseMs = 2000;

// What a subscription received, by key expression, thread-safe.
class Collector {
 public:
  SubscriptionCallbacks Callbacks() {
    SubscriptionCallbacks cb;
    cb.on_state = [this](const StateSample& s) { Add(s.key_expr(), s.seq); };
    cb.on_event = [this](const EventSample& s) { Add(s.key_expr(), s.seq); };
    cb.on_info = [this](const SessionInfoSample& s) { Add(s.key_expr(), s.seq); };
    cb.on_server_info = [this](const ServerInfoSample& s) { Add(s.key_expr(), s.seq); };
    cb.on_session_gone = [this](const SessionGone& g) {
      std::lock_guard<std::mutex> lock(mutex_);
      gone_.push_back(g);
      cv_.notify_all();
    };
    cb.on_liveliness = [this](const WriterLiveliness& l) {
      std::lock_guard<std::mutex> lock(mutex_);
      liveliness_.push_back(l);
      cv_.notify_all();
    };
    return cb;
  }

  // Waits until every key of `keys` has arrived (or `timeout`); true if they all did.
  bool WaitForKeys(const std::set<std::string>& keys, milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] {
      return std::all_of(keys.begin(), keys.end(),
                         [&](const std::string& k) { return latest_.count(k) != 0; });
    });
  }

  // Waits until `key` has a sample with seq >= `seq`.
  bool WaitForSeq(const std::string& key, unsigned long long seq, milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] {
      auto it = latest_.find(key);
      return it != latest_.end() && it->second >= seq;
    });
  }

  template <typename Pred>
  bool WaitFor(Pred pred, milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return pred(); });
  }

  std::set<std::string> Keys() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<std::string> out;
    for (const auto& [k, seq] : latest_) out.insert(k);
    return out;
  }
  std::map<std::string, unsigned long long> Latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }
  std::vector<SessionGone> Gone() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return gone_;
  }
  std::vector<WriterLiveliness> Liveliness() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return liveliness_;
  }
  // Only to be called from WaitFor predicates (the lock is held).
  const std::vector<SessionGone>& gone_locked() const { return gone_; }
  const std::vector<WriterLiveliness>& liveliness_locked() const { return liveliness_; }

 private:
  void Add(const std::string& key, unsigned long long seq) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& latest = latest_[key];
    latest = std::max<unsigned long long>(latest, seq);
    cv_.notify_all();
  }

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, unsigned long long> latest_;
  std::vector<SessionGone> gone_;
  std::vector<WriterLiveliness> liveliness_;
};

class FakeServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetDdsLogging(DdsLogging::kWarnings);
    domain_ = TestDomain();
    std::printf("[ domain   ] %d\n", domain_);
  }

  static void TearDownTestSuite() { StopAll(); }

  // Deletes every client, then stops every fake server (each must exit cleanly unless killed).
  static void StopAll() {
    clients_.clear();  // participants first, then the servers they talk to
    for (auto& [id, server] : servers_) {
      if (server->killed()) continue;
      if (std::getenv("PARASIM_TEST_VERBOSE") != nullptr) {
        for (std::string line; !(line = server->ReadLine(milliseconds(100))).empty();) {
          std::printf("[ %-7s  ] %s\n", id.c_str(), line.c_str());
        }
      }
      const int status = server->Stop();
      EXPECT_FALSE(server->killed()) << id << " did not exit within 10 s of its stdin closing";
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << id << " exit status " << status;
    }
    servers_.clear();
  }

  // The fake server `id` with sessions s1 and s2 (and `options`, e.g. "--manual-liveliness"),
  // started on first use.
  static ChildProcess& Server(const std::string& id, const std::vector<std::string>& options = {}) {
    auto it = servers_.find(id);
    if (it != servers_.end()) return *it->second;
    const auto t0 = Clock::now();
    std::vector<std::string> argv = {PARASIM_FAKE_SERVER, std::to_string(domain_), id};
    argv.insert(argv.end(), options.begin(), options.end());
    argv.push_back("s1");
    argv.push_back("s2");
    auto child = std::make_unique<ChildProcess>(argv);
    const std::string ready = child->ReadLineStartingWith("READY", milliseconds(30000));
    EXPECT_EQ(ready, "READY") << "fake server " << id << " did not start";
    std::printf("[ measure  ] fake server %s ready after %.1f ms\n", id.c_str(), MsSince(t0));
    for (const char* s : {"s1", "s2"}) seqs_[id + "/" + s] = 3;  // it writes seq 1..3
    return *servers_.emplace(id, std::move(child)).first->second;
  }

  // One Client per server id for the whole process.
  static Client& ClientOf(const std::string& server_id) {
    auto it = clients_.find(server_id);
    if (it != clients_.end()) return *it->second;
    ClientOptions options;
    options.domain_id = domain_;
    options.server_id = server_id;
    options.loopback_only = true;
    options.client_id = DefaultClientId("test");
    return *clients_.emplace(server_id, std::make_unique<Client>(options)).first->second;
  }

  // Asks fake server `id` to write the next State of `session`; returns its seq.
  static unsigned long long PublishState(const std::string& id, const std::string& session) {
    ChildProcess& server = Server(id);
    EXPECT_TRUE(server.WriteLine("state " + session));
    const std::string line =
        server.ReadLineStartingWith("STATE " + session + " ", milliseconds(5000));
    const unsigned long long seq =
        std::strtoull(line.substr(line.rfind(' ') + 1).c_str(), nullptr, 10);
    EXPECT_GT(seq, 0u) << line;
    seqs_[id + "/" + session] = seq;
    return seq;
  }

  static inline int domain_ = 0;
  static inline std::map<std::string, std::unique_ptr<ChildProcess>> servers_;  // by server id
  static inline std::map<std::string, std::unique_ptr<Client>> clients_;        // by server id
  static inline std::map<std::string, unsigned long long> seqs_;  // "server/session" -> State seq
};

inline std::set<std::string> Keys(std::initializer_list<const char*> keys) {
  std::set<std::string> out;
  for (const char* k : keys) out.insert(std::string("parasim/") + k);
  return out;
}

}  // namespace parasim::client::testing
