// The server's resources under load, measured from outside with real processes: a flood of
// commands from another process (raw DDS, not waiting for replies) is answered once per command
// and leaves the server's memory bounded; create/run/delete churn leaves it flat.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "integration/client_support.h"
#include "parasim/client/parasim_client.h"
#include "process.h"
#include "test_utilities/test_domain.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kFloodExe = PARASIM_FLOOD_EXE;
const std::string kLateReaderExe = PARASIM_LATE_READER_EXE;

// Resident set of a process, bytes (from /proc: VmRSS is in kB).
double ResidentBytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb * 1024;
    }
    in.ignore(1 << 12, '\n');
  }
  return 0;
}

// What the server keeps, not what a burst has in flight: the least resident size over 2.5 s of
// idleness (the server hands freed memory back to the system every second, so a single reading
// right after a burst says more about the moment than about the bound).
double SettledResidentBytes(pid_t pid) {
  double least = ResidentBytes(pid);
  for (int i = 0; i < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    least = std::min(least, ResidentBytes(pid));
  }
  return least;
}

struct FloodResult {
  long sent = 0, replies = 0, unique = 0, duplicates = 0, retries = 0;
  std::map<int, long> codes;
};

FloodResult ParseFlood(const std::string& log) {
  FloodResult r;
  std::istringstream in(log.substr(std::min(log.size(), log.find("SENT "))));
  std::string word;
  in >> word >> r.sent >> word >> r.replies >> word >> r.unique >> word >> r.duplicates >> word >>
      r.retries >> word;
  while (in >> word) {
    const size_t eq = word.find('=');
    if (eq == std::string::npos) break;
    r.codes[std::stoi(word.substr(0, eq))] = std::stol(word.substr(eq + 1));
  }
  return r;
}

class ServerResourcesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = testing::TestDomain(7);
    id_ = "res" + std::to_string(getpid());
    server_ = std::make_unique<testing::Process>(
        // The transport watch at 5 s (the default is 30): the floods and the churn must not
        // stall the liveliness loop that long (TearDown expects the server's own exit 0).
        std::vector<std::string>{kServerExe, "--loopback", "--domain", std::to_string(domain_),
                                 "--server-id", id_, "--log-level", "warn", "--data-dir", DataDir(),
                                 "--transport-watchdog", "5"},
        ::testing::TempDir() + "/parasim_res_" + id_ + ".log");
    ASSERT_TRUE(WaitReady()) << server_->Log();
  }
  void TearDown() override {
    if (server_) {  // not made when SetUp could not spawn it
      server_->Terminate();
      EXPECT_EQ(server_->Wait(20s), std::optional<int>(0)) << server_->Log();
    }
    std::filesystem::remove_all(DataDir());
  }
  // Recording on, as in the default configuration.
  std::string DataDir() const { return ::testing::TempDir() + "/parasim_res_data_" + id_; }
  bool WaitReady() {
    client_ = std::make_unique<client::Client>(testing::LoopbackClientOptions(domain_, id_, "res"));
    return client_->WaitForServer(20s).ok();
  }
  FloodResult Flood(long count, const std::string& client_id, const std::string& kind = "list") {
    const std::string log =
        ::testing::TempDir() + "/parasim_flood_" + id_ + "_" + client_id + ".log";
    testing::Process flood(
        {kFloodExe, std::to_string(domain_), id_, client_id, std::to_string(count), kind}, log);
    EXPECT_EQ(flood.Wait(120s), std::optional<int>(0)) << flood.Log();
    return ParseFlood(flood.Log());
  }

  struct Health {
    long sessions = -1, done = -1, refused = -1, publishers = -1;
    double rss = -1;
  };
  Health ReadHealth() {
    const std::string log = ::testing::TempDir() + "/parasim_health_" + id_ + ".log";
    testing::Process reader(
        {kFloodExe, std::to_string(domain_), id_, "health-reader", "0", "health"}, log);
    EXPECT_EQ(reader.Wait(30s), std::optional<int>(0)) << reader.Log();
    Health h;
    std::istringstream in(
        reader.Log().substr(std::min(reader.Log().size(), reader.Log().find("HEALTH"))));
    std::string w;
    in >> w >> w >> h.sessions >> w >> h.done >> w >> h.refused >> w >> h.rss >> w >> h.publishers;
    return h;
  }

  int domain_ = 0;
  std::string id_;
  std::unique_ptr<testing::Process> server_;
  std::unique_ptr<client::Client> client_;
};

TEST_F(ServerResourcesTest, AFloodIsAnsweredOncePerCommandAndMemoryStaysBounded) {
  constexpr long kBurst = 10000;
  // The first two bursts warm the pools up (DDS histories, the allocator's arenas).
  FloodResult warm = Flood(kBurst, "flood0");
  EXPECT_EQ(warm.sent, kBurst);
  EXPECT_EQ(warm.unique, kBurst) << "every command gets a reply";
  EXPECT_EQ(warm.duplicates, 0);
  // Answered or refused (beyond the client's rate of 20,000/s, bursts of 40,000), nothing else.
  EXPECT_EQ(warm.codes[static_cast<int>(StatusCode::kOk)] +
                warm.codes[static_cast<int>(StatusCode::kResourceExhausted)],
            kBurst);
  EXPECT_EQ(Flood(kBurst, "flood1").unique, kBurst);
  const double rss_warm = SettledResidentBytes(server_->pid());
  for (int burst = 2; burst <= 4; ++burst) {
    const FloodResult r = Flood(kBurst, "flood" + std::to_string(burst));
    EXPECT_EQ(r.sent, kBurst);
    EXPECT_EQ(r.unique, kBurst);
    EXPECT_EQ(r.duplicates, 0);
  }
  const double rss_after = SettledResidentBytes(server_->pid());
  RecordProperty("rss_warm_MiB", std::to_string(rss_warm / (1 << 20)));
  RecordProperty("rss_after_MiB", std::to_string(rss_after / (1 << 20)));
  std::printf("server RSS after two bursts of %ld: %.1f MiB, after three more: %.1f MiB\n", kBurst,
              rss_warm / (1 << 20), rss_after / (1 << 20));
  // Bounded: a keyed reply topic grew it by 300 MiB and more over these bursts; what remains
  // under a loaded machine is the allocator's noise, a few MiB.
  EXPECT_LT(rss_after, rss_warm * 1.10 + 16.0 * (1 << 20));
  // The server's health stream counts what it did and refused, and reports its own memory.
  const Health health = ReadHealth();
  EXPECT_GE(health.done + health.refused, 5 * kBurst);
  EXPECT_NEAR(health.rss, ResidentBytes(server_->pid()), 0.2 * rss_after);
  // And it still serves a polite client.
  StatusOr<client::ReplyResult> list = client_->List();
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  EXPECT_TRUE(list->ok()) << list->message;
}

// Payloads that are no Command (a bad CDR encapsulation byte, a sample cut short) from a peer on
// the domain: the first used to terminate the server (an exception out of the generated type
// support, found by tests/fuzz/command_fuzzer). They are dropped; the command after them is
// answered, and the server serves on.
TEST_F(ServerResourcesTest, PayloadsThatAreNoCommandAreDroppedAndTheServerServesOn) {
  FloodResult r = Flood(4, "malformed", "malformed");
  EXPECT_EQ(r.sent, 1);  // the LIST after the four bad payloads
  EXPECT_EQ(r.unique, 1) << "the LIST is answered, and only it";
  EXPECT_EQ(r.codes[static_cast<int>(StatusCode::kOk)], 1);
  StatusOr<client::ReplyResult> list = client_->List();
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  EXPECT_TRUE(list->ok()) << list->message;
}

// A peer whose reply reader the server's reply writer matches only after the command was
// answered (here: created 1.5 s after the command was written) still gets its one reply: the
// server holds a reply until the asker's reader matches. Meanwhile the server answers others.
TEST_F(ServerResourcesTest, AReplyWaitsForTheAskersLateReplyReader) {
  const std::string log = ::testing::TempDir() + "/parasim_late_reader_" + id_ + ".log";
  testing::Process late({kLateReaderExe, std::to_string(domain_), id_, "late-" + id_, "1500"}, log);
  std::this_thread::sleep_for(500ms);
  StatusOr<client::ReplyResult> list = client_->List();  // while the late one's reply is held
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  EXPECT_TRUE(list->ok()) << list->message;
  ASSERT_EQ(late.Wait(60s), std::optional<int>(0)) << late.Log();
  EXPECT_NE(late.Log().find("REPLY late-" + id_ + "-list " +
                            std::to_string(static_cast<int>(StatusCode::kOk))),
            std::string::npos)
      << late.Log();
  EXPECT_NE(late.Log().find("REPLIES 1\n"), std::string::npos) << late.Log();
}

// Two servers on one domain, and a peer whose writer reaches both (its publisher in both
// servers' partitions): commands addressed to the fixture's server that no server can run are
// answered by that server alone, with their error; the other server ignores them silently and
// answers only the LIST addressed to it.
TEST_F(ServerResourcesTest, ACommandForAnotherServerIsIgnoredEvenWhenMalformed) {
  const std::string other_id = id_ + "b";
  testing::Process other({kServerExe, "--loopback", "--domain", std::to_string(domain_),
                          "--server-id", other_id, "--log-level", "warn", "--data-dir", ""},
                         ::testing::TempDir() + "/parasim_res_" + other_id + ".log");
  {
    client::Client other_client(testing::LoopbackClientOptions(domain_, other_id, "res-other"));
    ASSERT_TRUE(other_client.WaitForServer(20s).ok()) << other.Log();
  }
  constexpr int kBad = 3;
  const std::string log = ::testing::TempDir() + "/parasim_flood_" + id_ + "_misaddressed.log";
  testing::Process flood({kFloodExe, std::to_string(domain_), id_, "misaddressed",
                          std::to_string(kBad), "misaddressed", other_id},
                         log);
  ASSERT_EQ(flood.Wait(90s), std::optional<int>(0)) << flood.Log();
  std::map<std::string, std::map<std::string, int>> replies;  // server, request: code
  std::istringstream in(flood.Log());
  std::string word, server, request;
  int code = 0;
  while (in >> word) {
    if (word != "REPLY") continue;
    in >> server >> request >> code;
    EXPECT_TRUE(replies[server].emplace(request, code).second) << server << " " << request;
  }
  ASSERT_EQ(replies[id_].size(), kBad + 1u) << flood.Log();
  for (int i = 0; i < kBad; ++i) {
    EXPECT_EQ(replies[id_]["misaddressed-bad-" + std::to_string(i)],
              static_cast<int>(StatusCode::kInvalidArgument))
        << flood.Log();
  }
  EXPECT_EQ(replies[id_]["misaddressed-list-" + id_], static_cast<int>(StatusCode::kOk));
  EXPECT_EQ(replies[other_id], (std::map<std::string, int>{{"misaddressed-list-" + other_id,
                                                            static_cast<int>(StatusCode::kOk)}}))
      << "the other server answers its own LIST only\n"
      << flood.Log();
  other.Terminate();
  EXPECT_EQ(other.Wait(20s), std::optional<int>(0)) << other.Log();
}

TEST_F(ServerResourcesTest, CreateRunDeleteChurnKeepsMemoryFlat) {
  // $PARASIM_CHURN_CYCLES sets the measured cycles (10,000 for the figure in README).
  const char* env = std::getenv("PARASIM_CHURN_CYCLES");
  const int cycles = env ? std::atoi(env) : 1500;
  auto cycle = [&](int i) {
    client::CreateRequest c;
    c.session_id = "churn" + std::to_string(i);  // unique ids: nothing is reused
    c.mission_name = "ard";
    c.clock_mode = client::ClockMode::kLockstep;
    StatusOr<client::ReplyResult> created = client_->Create(c);
    ASSERT_TRUE(created.ok() && created->ok()) << (created.ok() ? created->message : "");
    StatusOr<client::ReplyResult> step = client_->Step(c.session_id, 10);
    ASSERT_TRUE(step.ok() && step->ok());
    StatusOr<client::ReplyResult> deleted = client_->Delete(c.session_id);
    ASSERT_TRUE(deleted.ok() && deleted->ok());
  };
  const int warm_up = 1500;  // DDS and allocator pools fill up over the first thousand or so
  for (int i = 0; i < warm_up; ++i) ASSERT_NO_FATAL_FAILURE(cycle(i));
  std::this_thread::sleep_for(3s);  // deleted sessions' writers go after a grace of 2 s
  const double rss_warm = SettledResidentBytes(server_->pid());
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = warm_up; i < warm_up + cycles; ++i) ASSERT_NO_FATAL_FAILURE(cycle(i));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::this_thread::sleep_for(3s);
  const double rss_after = SettledResidentBytes(server_->pid());
  std::printf("churn: %d create/step/delete cycles in %.1f s; server RSS %.1f -> %.1f MiB\n",
              cycles, seconds, rss_warm / (1 << 20), rss_after / (1 << 20));
  EXPECT_LT(rss_after, rss_warm * 1.05) << "resident memory grew by more than 5 %";
  StatusOr<client::ReplyResult> list = client_->List();
  ASSERT_TRUE(list.ok() && list->ok());
  EXPECT_TRUE(list->sessions.empty());
  // Every deleted session's DDS publisher is gone (after its grace of 2 s).
  const Health health = ReadHealth();
  EXPECT_EQ(health.sessions, 0);
  EXPECT_EQ(health.publishers, 0);
}

}  // namespace
}  // namespace parasim
