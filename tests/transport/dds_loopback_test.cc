// Two real processes over loopback: a helper (dds_loopback_helper) writes State samples with the
// state writer profile; this test then joins late and checks what its readers get.
//
// Domain id: $PARASIM_TEST_DOMAIN if set, else 1 + pid % 200, so that tests run in parallel by
// ctest do not see each other. Both sides use the loopback participant profile (initial peer
// 127.0.0.1, UDPv4 bound to 127.0.0.1, shared memory): nothing leaves the host.
#include <fnmatch.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "common/key_expr.h"
#include "state_fixture.h"
#include "test_utilities/child_process.h"
#include "test_utilities/test_domain.h"
#include "transport/fastdds_log.h"
#include "transport/key_expr_filter.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

namespace parasim::transport {
namespace {

using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr unsigned long long kSamples = 5;  // the helper writes seq 1..5; only 5 must arrive
// srv1 has the two sessions of the late-joiner test; srv2 has 12, more than Fast DDS' default
// limit of 10 instances per reader.
const std::vector<std::string> kSrv1Sessions = {"s1", "s2"};
std::vector<std::string> Srv2Sessions() {
  std::vector<std::string> out;
  for (int i = 1; i <= 12; ++i) out.push_back((i < 10 ? "m0" : "m") + std::to_string(i));
  return out;
}

int TestDomain() { return parasim::testing::ClaimTestDomain(); }

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

using parasim::testing::ChildProcess;

// What a reader received: every valid sample, and the ones the exact key filter accepted.
struct Received {
  std::vector<idl::State> raw;       // all samples DDS delivered (partition match)
  std::vector<idl::State> accepted;  // those whose key Matches the pattern
  double complete_ms = -1;           // when the expected number had arrived, from Collect's start
};

// Takes everything available from `reader`, filtering with Matches(pattern, key of sample).
void TakeAll(dds::DataReader* reader, const KeyExpr& pattern, Received& out) {
  idl::State sample;
  eprosima::fastdds::dds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    out.raw.push_back(sample);
    const StatusOr<KeyExpr> key =
        SessionKey(sample.server_id().to_string(), sample.session_id().to_string(), kStateStream);
    ASSERT_TRUE(key.ok()) << key.status().ToString();
    if (Matches(pattern, key.value())) out.accepted.push_back(sample);
  }
}

// Reads until `raw_expected` samples arrived (or `timeout`), then `grace` longer to catch extras.
Received Collect(dds::DataReader* reader, const KeyExpr& pattern, std::size_t raw_expected,
                 std::chrono::milliseconds timeout, std::chrono::milliseconds grace) {
  Received out;
  const auto start = Clock::now();
  const auto deadline = start + timeout;
  while (out.raw.size() < raw_expected && Clock::now() < deadline) {
    reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 20000000));
    TakeAll(reader, pattern, out);
  }
  if (out.raw.size() >= raw_expected) out.complete_ms = MsSince(start);
  const auto end = Clock::now() + grace;
  while (Clock::now() < end) {
    reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 20000000));
    TakeAll(reader, pattern, out);
  }
  return out;
}

void ExpectLatestOfEach(const std::vector<idl::State>& samples, const std::string& server,
                        const std::vector<std::string>& sessions) {
  std::map<std::string, int> count;
  for (const idl::State& s : samples) {
    ASSERT_EQ(s.server_id().to_string(), server);
    ++count[s.session_id().to_string()];
    const std::vector<std::string> diffs = testing::StateDifferences(
        s, testing::MakeState(server, s.session_id().to_string(), kSamples));
    EXPECT_TRUE(diffs.empty()) << s.session_id().to_string() << ": "
                               << ::testing::PrintToString(diffs);
  }
  for (const std::string& session : sessions) {
    EXPECT_EQ(count[session], 1) << "session " << session;
  }
  EXPECT_EQ(samples.size(), sessions.size());
}

class DdsLoopbackTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RouteFastDdsLog(StderrDdsLogSink(), DdsLogLevel::kWarning);
    domain_ = TestDomain();
    std::vector<std::string> argv = {PARASIM_LOOPBACK_HELPER, std::to_string(domain_),
                                     std::to_string(kSamples)};
    for (const std::string& s : kSrv1Sessions) argv.push_back("srv1/" + s);
    for (const std::string& s : Srv2Sessions()) argv.push_back("srv2/" + s);
    const auto t0 = Clock::now();
    helper_ = new ChildProcess(argv);
    ready_ = helper_->ReadLine(std::chrono::seconds(30)) == "READY";
    std::printf("[ measure  ] domain %d, helper ready after %.1f ms\n", domain_, MsSince(t0));
    if (!ready_) return;
    // The participant joins after every sample was written. One participant serves all the
    // tests (each test adds its own late-joining readers): a participant re-created in the same
    // process was seen to need up to 2.7 s more to match, see docs/transport.md.
    ParticipantOptions options;
    options.domain_id = domain_;
    options.profile = kLoopbackParticipantProfile;
    options.name = "dds_loopback_test";
    participant_created_ = Clock::now();
    participant_ = new Participant(options);
    topics_ = AddParasimTopics(*participant_);
  }

  static void TearDownTestSuite() {
    delete participant_;
    participant_ = nullptr;
    const int status = helper_->Stop();
    const bool killed = helper_->killed();
    delete helper_;
    helper_ = nullptr;
    EXPECT_FALSE(killed) << "the helper did not exit within 10 s of its stdin closing";
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "helper status " << status;
  }

  void SetUp() override {
    ASSERT_TRUE(ready_) << "the helper did not print READY (see its stderr above)";
    joined_ = Clock::now();
  }

  // The readers of one test go away with it.
  void TearDown() override {
    for (dds::Subscriber* subscriber : subscribers_) participant_->DestroySubscriber(subscriber);
    for (dds::ContentFilteredTopic* topic : filtered_topics_) {
      participant_->DestroyContentFilteredTopic(topic);
    }
  }

  // A late-joining reader of `pattern` on the state topic, in the partitions the pattern maps to;
  // with `key_filter`, through a ContentFilteredTopic of the key-expression filter class, which
  // the helper's writers evaluate.
  dds::DataReader* StateReader(const KeyExpr& pattern, const std::string& profile,
                               const std::function<void(dds::DataReaderQos&)>& adjust = {},
                               bool key_filter = false) {
    const std::vector<std::string> partitions = ReaderPartitions(pattern);
    EXPECT_FALSE(partitions.empty());
    dds::Subscriber* subscriber = participant_->CreateSubscriber(partitions);
    subscribers_.push_back(subscriber);
    if (!key_filter) return participant_->CreateReader(subscriber, topics_.state, profile, adjust);
    dds::ContentFilteredTopic* topic = participant_->AddContentFilteredTopic(
        "parasim_state_where_" + std::to_string(filtered_topics_.size()) + "_" +
            std::to_string(reinterpret_cast<std::uintptr_t>(this)),
        topics_.state, kKeyExprFilterExpression, {"'" + pattern.str() + "'"},
        kKeyExprFilterClass);
    filtered_topics_.push_back(topic);
    return participant_->CreateReader(subscriber, topic, profile, adjust);
  }

  static int domain_;
  static ChildProcess* helper_;
  static bool ready_;
  static Clock::time_point participant_created_;
  static Participant* participant_;
  static ParasimTopics topics_;

  Clock::time_point joined_;  // when this test's readers were about to be created
  std::vector<dds::Subscriber*> subscribers_;
  std::vector<dds::ContentFilteredTopic*> filtered_topics_;
};

int DdsLoopbackTest::domain_ = 0;
ChildProcess* DdsLoopbackTest::helper_ = nullptr;
bool DdsLoopbackTest::ready_ = false;
Clock::time_point DdsLoopbackTest::participant_created_;
Participant* DdsLoopbackTest::participant_ = nullptr;
ParasimTopics DdsLoopbackTest::topics_;

TEST_F(DdsLoopbackTest, LateJoinerGetsExactlyTheLatestSampleOfEachSession) {
  const KeyExpr pattern("parasim/srv1/*/state");
  ASSERT_EQ(ReaderPartitions(pattern), std::vector<std::string>{"parasim/srv1"});
  dds::DataReader* reader = StateReader(pattern, ReaderProfile(Role::kState));
  // A probe with room for 10 samples per instance: if the writer kept older samples it would
  // deliver them here, so exactly one per session proves keep-last 1 on the writer side too.
  dds::DataReader* probe = StateReader(pattern, ReaderProfile(Role::kState), [](auto& qos) {
    qos.history().depth = 10;
    qos.resource_limits().max_samples_per_instance = 10;
  });

  // Time to match both writers, then to receive both samples; measured from the creation of the
  // participant (discovery included: meaningful when this test runs first in its process, as
  // under ctest) and from the creation of the reader.
  double matched_ms = -1;
  eprosima::fastdds::dds::SubscriptionMatchedStatus status;
  while (MsSince(joined_) < 10000) {
    reader->get_subscription_matched_status(status);
    if (status.current_count >= 1) {  // one writer carries every session of srv1
      matched_ms = MsSince(participant_created_);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(matched_ms, 0) << "matched " << status.current_count << " writers in 10 s";

  const Received got = Collect(reader, pattern, kSrv1Sessions.size(), std::chrono::seconds(10),
                               std::chrono::milliseconds(0));
  const double received_ms = MsSince(participant_created_);
  const double received_after_reader_ms = MsSince(joined_);
  const Received got_more =
      Collect(reader, pattern, 0, std::chrono::milliseconds(0), std::chrono::milliseconds(500));
  const Received probed = Collect(probe, pattern, kSrv1Sessions.size(), std::chrono::seconds(5),
                                  std::chrono::milliseconds(300));
  std::printf(
      "[ measure  ] late joiner: participant created -> the writer matched %.1f ms, -> "
      "both samples %.1f ms (%.1f ms after the reader)\n",
      matched_ms, received_ms, received_after_reader_ms);
  RecordProperty("matched_ms", std::to_string(matched_ms));
  RecordProperty("received_ms", std::to_string(received_ms));

  ExpectLatestOfEach(got.accepted, "srv1", kSrv1Sessions);
  EXPECT_EQ(got.raw.size(), got.accepted.size());
  EXPECT_TRUE(got_more.raw.empty()) << got_more.raw.size() << " extra samples";
  ExpectLatestOfEach(probed.accepted, "srv1", kSrv1Sessions);
}

TEST_F(DdsLoopbackTest, PartitionsSelectServersAndTheKeyFilterSelectsSessions) {
  struct Case {
    const char* pattern;
    bool key_filter;           // read through the key-expression filter
    const char* partition;     // what ReaderPartitions gives
    std::size_t raw;           // samples DDS delivers
    std::set<std::string> ok;  // "server/session" accepted by Matches
  };
  const std::vector<Case> cases = {
      // fnmatch's '*' crosses '/', but "*/s1" still needs a partition ending in "/s1": none.
      {"*/s1/state", false, "*/s1", 0, {}},
      // "parasim/*" is every server's partition; the pattern wants 3-level keys only.
      {"parasim/*/state", false, "parasim/*", 14, {}},
      // Without the filter, a reader of the partitions gets every session of every server...
      {"parasim/*/s2/state", false, "parasim/*", 14, {"srv1/s2"}},
      // ...with it, the writers send it exactly the matching one.
      {"parasim/*/s2/state", true, "parasim/*", 1, {"srv1/s2"}},
      {"parasim/srv2/m1/state", true, "parasim/srv2", 0, {}},  // no session m1 (m01 is one)
      {"**/m07/state", true, "*", 1, {"srv2/m07"}},
      // '**' takes any number of levels: all 14 sessions.
      {"parasim/**/state", false, "parasim/*", 14, {}},
  };
  std::vector<std::pair<const Case*, dds::DataReader*>> readers;
  for (const Case& c : cases) {
    const KeyExpr pattern(c.pattern);
    ASSERT_EQ(ReaderPartitions(pattern), std::vector<std::string>{c.partition}) << c.pattern;
    readers.emplace_back(&c, StateReader(pattern, ReaderProfile(Role::kState), {}, c.key_filter));
  }
  for (const auto& [c, reader] : readers) {
    const KeyExpr pattern(c->pattern);
    const Received got =
        Collect(reader, pattern, c->raw, std::chrono::seconds(10), std::chrono::milliseconds(300));
    std::printf("[ measure  ] %-20s %-9s %2zu samples delivered, %2zu accepted by Matches\n",
                c->pattern, c->key_filter ? "filtered" : "", got.raw.size(), got.accepted.size());
    EXPECT_EQ(got.raw.size(), c->raw) << c->pattern << (c->key_filter ? " (filtered)" : "");
    std::set<std::string> accepted;
    for (const idl::State& s : got.accepted) {
      accepted.insert(s.server_id().to_string() + "/" + s.session_id().to_string());
      EXPECT_TRUE(
          testing::StateDifferences(s, testing::MakeState(s.server_id().to_string(),
                                                          s.session_id().to_string(), kSamples))
              .empty());
    }
    if (std::string(c->pattern) == "parasim/**/state") {
      EXPECT_EQ(accepted.size(), 14u) << c->pattern;
    } else {
      EXPECT_EQ(accepted, c->ok) << c->pattern;
    }
    // Every sample DDS delivered lives in a partition the reader asked for.
    for (const idl::State& s : got.raw) {
      const std::string partition = "parasim/" + s.server_id().to_string();
      EXPECT_EQ(fnmatch(c->partition, partition.c_str(), 0), 0) << partition;
    }
  }
}

TEST_F(DdsLoopbackTest, CatalogReaderSeesMoreSessionsThanFastDdsDefaultInstanceLimit) {
  const KeyExpr pattern("parasim/srv2/*/state");
  dds::DataReader* reader = StateReader(pattern, ReaderProfile(Role::kState));
  const std::vector<std::string> sessions = Srv2Sessions();
  const auto start = Clock::now();
  const Received got = Collect(reader, pattern, sessions.size(), std::chrono::seconds(10),
                               std::chrono::milliseconds(300));
  const double complete_ms =
      got.complete_ms + std::chrono::duration<double, std::milli>(start - joined_).count();
  ExpectLatestOfEach(got.accepted, "srv2", sessions);
  std::printf("[ measure  ] 12 sessions of srv2 received %.1f ms after the reader was created\n",
              complete_ms);
}

TEST_F(DdsLoopbackTest, ReaderOfAnotherServerGetsNothing) {
  const KeyExpr pattern("parasim/srv3/**");
  EXPECT_EQ(ReaderPartitions(pattern), std::vector<std::string>{"parasim/srv3"});
  dds::DataReader* reader = StateReader(pattern, ReaderProfile(Role::kState));
  const Received got =
      Collect(reader, pattern, 0, std::chrono::milliseconds(0), std::chrono::milliseconds(1000));
  EXPECT_TRUE(got.raw.empty());
}

}  // namespace
}  // namespace parasim::transport
