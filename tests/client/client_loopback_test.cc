// parasim_client against fake servers (parasim_fake_server, separate processes) over loopback:
// Subscribe with Zenoh semantics, Get for a late joiner, Call and its failure modes, disposal.
// Liveliness (killed servers) is in client_liveliness_test.cc. Participants here: the fake
// servers fakeA and fakeB, a client of fakeA and one of a server that does not exist.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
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

using ClientLoopbackTest = testing::FakeServerTest;

TEST_F(ClientLoopbackTest, SubscribeWithWildcardsGetsExactlyTheMatchingKeys) {
  Server("fakeA");
  Server("fakeB");
  Client& client = ClientOf("fakeA");

  struct Case {
    const char* pattern;
    std::set<std::string> expected;
    std::size_t over_accepted;  // samples DDS delivers that Matches refuses (0: not checked)
  };
  const std::vector<Case> cases = {
      {"parasim/fakeA/*/state", Keys({"fakeA/s1/state", "fakeA/s2/state"}), 0},
      {"parasim/*/s1/state", Keys({"fakeA/s1/state", "fakeB/s1/state"}), 0},
      // Partition "parasim/*": every stream of both servers. The per-session streams are read
      // through the key-expression filter, so only the s2 sessions' samples arrive; the
      // ServerInfo stream has no filter (one instance per server), and Matches refuses its 2.
      {"parasim/**/s2/**",
       Keys({"fakeA/s2/state", "fakeA/s2/info", "fakeA/s2/events", "fakeB/s2/state",
             "fakeB/s2/info", "fakeB/s2/events"}),
       2},
      // "*/s1/state" and "parasim/*/state" are over-accepted by their partitions ("*/s1",
      // "parasim/*": fnmatch's '*' crosses '/'), but no key on the state topic has 3 levels:
      // TopicMayMatch leaves them without a reader, so nothing even reaches the client.
      {"*/s1/state", {}, 0},
      {"parasim/*/state", {}, 0},
      {"parasim/fakeB/**",
       Keys({"fakeB/server", "fakeB/s1/state", "fakeB/s1/info", "fakeB/s1/events", "fakeB/s2/state",
             "fakeB/s2/info", "fakeB/s2/events"}),
       0},
      {"parasim/*/server", Keys({"fakeA/server", "fakeB/server"}), 0},
  };
  std::vector<std::unique_ptr<Collector>> collectors;
  std::vector<Subscription> subscriptions;
  const auto t0 = Clock::now();
  for (const Case& c : cases) {
    collectors.push_back(std::make_unique<Collector>());
    StatusOr<Subscription> sub = client.Subscribe(c.pattern, collectors.back()->Callbacks());
    ASSERT_TRUE(sub.ok()) << c.pattern << ": " << sub.status().ToString();
    subscriptions.push_back(std::move(sub).value());
  }
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(collectors[i]->WaitForKeys(cases[i].expected, milliseconds(10000)))
        << cases[i].pattern;
  }
  std::printf("[ measure  ] %zu subscriptions: all expected keys after %.1f ms\n", cases.size(),
              MsSince(t0));
  // Over-accepted samples arrive and are refused; give them time, and any extra sample too.
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::size_t want = cases[i].over_accepted;
    const auto deadline = Clock::now() + milliseconds(5000);
    while (want > 0 && subscriptions[i].stats().filtered < want && Clock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(10));
    }
  }
  std::this_thread::sleep_for(milliseconds(500));
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(collectors[i]->Keys(), cases[i].expected) << cases[i].pattern;
    const SubscriptionStats stats = subscriptions[i].stats();
    std::string partitions;
    for (const std::string& p : subscriptions[i].partitions()) partitions += " '" + p + "'";
    std::printf("[ measure  ] %-22s received %2llu delivered %2llu filtered %2llu; partitions%s\n",
                cases[i].pattern, static_cast<unsigned long long>(stats.received),
                static_cast<unsigned long long>(stats.delivered),
                static_cast<unsigned long long>(stats.filtered), partitions.c_str());
    EXPECT_EQ(stats.filtered, cases[i].over_accepted) << cases[i].pattern;
    EXPECT_EQ(stats.delivered, cases[i].expected.size()) << cases[i].pattern;
  }
  // The late joiners got the latest State of each session, and live samples follow.
  for (const auto& [key, seq] : collectors[0]->Latest()) {
    const std::string session = key.substr(std::string("parasim/fakeA/").size(), 2);
    EXPECT_EQ(seq, seqs_["fakeA/" + session]) << key;
  }
  const unsigned long long seq = PublishState("fakeA", "s1");
  EXPECT_TRUE(collectors[0]->WaitForSeq("parasim/fakeA/s1/state", seq, milliseconds(5000)));
  EXPECT_TRUE(collectors[1]->WaitForSeq("parasim/fakeA/s1/state", seq, milliseconds(5000)));
  // parasim/**/s2/** does not even receive the live s1 sample: the key filter keeps it out.
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(subscriptions[2].stats().filtered, 2u);
  EXPECT_EQ(subscriptions[2].stats().received, 8u);
  EXPECT_EQ(collectors[2]->Keys(), cases[2].expected);
  for (std::size_t i : {3, 4}) {
    EXPECT_TRUE(subscriptions[i].streams().empty()) << cases[i].pattern;
    EXPECT_EQ(subscriptions[i].stats().received, 0u) << cases[i].pattern;
  }
}

TEST_F(ClientLoopbackTest, SubscriptionStreamsAndPartitionsFollowThePattern) {
  Client& client = ClientOf("fakeA");
  Collector collector;
  SubscriptionCallbacks state_only;
  state_only.on_state = [](const StateSample&) {};
  StatusOr<Subscription> sub = client.Subscribe("parasim/fakeA/**", state_only);
  ASSERT_TRUE(sub.ok());
  EXPECT_EQ(sub->streams(), std::vector<Stream>{Stream::kState});
  EXPECT_EQ(sub->partitions(), std::vector<std::string>{"parasim/fakeA"});
  EXPECT_EQ(sub->key_expr(), "parasim/fakeA/**");

  // Bad expression: INVALID_ARGUMENT with the parser's message; no callback: INVALID_ARGUMENT.
  StatusOr<Subscription> bad = client.Subscribe("parasim//x", collector.Callbacks());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("invalid key expression 'parasim//x'"), std::string::npos)
      << bad.status().message();
  StatusOr<Subscription> none = client.Subscribe("parasim/**", SubscriptionCallbacks{});
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  // Valid, but no parasim key can match: a subscription that reads nothing.
  StatusOr<Subscription> nothing = client.Subscribe("*", collector.Callbacks());
  ASSERT_TRUE(nothing.ok());
  EXPECT_TRUE(nothing->streams().empty());
  // Stop is idempotent, and so is destruction after it.
  sub.value().Stop();
  sub.value().Stop();
  EXPECT_FALSE(sub->active());
}

TEST_F(ClientLoopbackTest, GetReturnsTheLatestValueOfEachMatchingInstanceForALateJoiner) {
  Server("fakeA");
  Server("fakeB");
  // Newer samples than the three written at start: the late joiner must see only the newest.
  PublishState("fakeA", "s2");
  const unsigned long long s2_seq = PublishState("fakeA", "s2");
  Client& client = ClientOf("fakeA");

  auto t0 = Clock::now();
  StatusOr<GetResult> got = client.Get("parasim/fakeA/**", milliseconds(10000));
  const double first_ms = MsSince(t0);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  std::printf(
      "[ measure  ] Get parasim/fakeA/** (first use: participant discovery included): "
      "%.1f ms, %d writers matched, last sample after %lld ms\n",
      first_ms, got->matched_writers, static_cast<long long>(got->elapsed.count()));
  ASSERT_EQ(got->states.size(), 2u);
  EXPECT_EQ(got->states[0].key_expr(), "parasim/fakeA/s1/state");
  EXPECT_EQ(got->states[0].seq, seqs_["fakeA/s1"]);
  EXPECT_EQ(got->states[1].key_expr(), "parasim/fakeA/s2/state");
  EXPECT_EQ(got->states[1].seq, s2_seq);
  EXPECT_EQ(got->states[1].altitude_m, 14000.0 - 50.0 * static_cast<double>(s2_seq));
  ASSERT_EQ(got->states[1].parachutes.size(), 1u);
  EXPECT_EQ(got->states[1].parachutes[0].name, "drogue");
  EXPECT_EQ(got->states[1].parachutes[0].status, ParachuteStatus::kOpen);
  // s2 is an SM2 session of the fake server: its canopy fields arrive; s1's (SM1) stay 0.
  const ParachuteState& canopy = got->states[1].parachutes[0];
  EXPECT_EQ(canopy.canopy_alpha_deg, 8.5);
  EXPECT_EQ(canopy.canopy_roll_deg, -3.25);
  EXPECT_EQ(canopy.canopy_pitch_deg, -71.375);
  EXPECT_EQ(canopy.canopy_yaw_deg, 12.75);
  EXPECT_EQ(canopy.bridle_force_N, 4321.5);
  ASSERT_EQ(got->states[0].parachutes.size(), 1u);
  EXPECT_EQ(got->states[0].parachutes[0].canopy_alpha_deg, 0.0);
  EXPECT_EQ(got->states[0].parachutes[0].bridle_force_N, 0.0);
  ASSERT_EQ(got->sessions.size(), 2u);
  EXPECT_EQ(got->sessions[0].status, SessionStatus::kRunning);
  EXPECT_EQ(got->sessions[1].status, SessionStatus::kPaused);
  EXPECT_EQ(got->sessions[1].clock_mode, ClockMode::kLockstep);
  ASSERT_EQ(got->servers.size(), 1u);
  EXPECT_EQ(got->servers[0].server_id, "fakeA");
  EXPECT_EQ(got->servers[0].session_count, 2u);
  EXPECT_EQ(got->servers[0].seq, 3u);  // written at start, after each of the two sessions
  ASSERT_EQ(got->events.size(), 2u);
  EXPECT_EQ(got->events[0].name, "mortar_fire");
  // Twice more, now that discovery is done: how long a Get takes on a warm participant.
  for (const char* expr : {"parasim/*/s2/info", "parasim/fakeB/*/state"}) {
    t0 = Clock::now();
    got = client.Get(expr, milliseconds(10000));
    ASSERT_TRUE(got.ok());
    std::printf("[ measure  ] Get %s (warm): %.1f ms\n", expr, MsSince(t0));
  }
  got = client.Get("parasim/*/s2/info", milliseconds(10000));
  ASSERT_TRUE(got.ok());
  ASSERT_EQ(got->sessions.size(), 2u);
  EXPECT_EQ(got->sessions[0].key_expr(), "parasim/fakeA/s2/info");
  EXPECT_EQ(got->sessions[1].key_expr(), "parasim/fakeB/s2/info");
  EXPECT_TRUE(got->states.empty());
  // Over-accepted by the partitions, refused by Matches: only the s1 sessions' samples.
  got = client.Get("parasim/**/s1/**", milliseconds(10000));
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->states.size(), 2u);
  EXPECT_EQ(got->sessions.size(), 2u);
  EXPECT_EQ(got->events.size(), 2u);
  EXPECT_TRUE(got->servers.empty());
  for (const StateSample& s : got->states) EXPECT_EQ(s.session_id, "s1");
  // No key on any stream can match: no reader, an immediate empty answer.
  t0 = Clock::now();
  got = client.Get("*/s1/state", milliseconds(10000));
  ASSERT_TRUE(got.ok());
  EXPECT_TRUE(got->empty());
  EXPECT_EQ(got->matched_writers, 0);
  EXPECT_LT(MsSince(t0), 100);
  // Bad expression.
  got = client.Get("parasim/**/**", milliseconds(100));
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.status().code(), StatusCode::kInvalidArgument);
}

TEST_F(ClientLoopbackTest, GetOfNothingWaitsForTheTimeoutAndReturnsEmpty) {
  Client& client = ClientOf("fakeA");
  const auto t0 = Clock::now();
  StatusOr<GetResult> got = client.Get("parasim/nobody/**", milliseconds(700));
  ASSERT_TRUE(got.ok());
  EXPECT_TRUE(got->empty());
  EXPECT_GE(MsSince(t0), 690);
  EXPECT_LT(MsSince(t0), 1500);
}

TEST_F(ClientLoopbackTest, CallReturnsTheReplyWithItsRequestIdAndCode) {
  Server("fakeA");
  Client& client = ClientOf("fakeA");
  const auto t0 = Clock::now();
  StatusOr<ReplyResult> list = client.List(milliseconds(10000));
  std::printf("[ measure  ] first Call (LIST) incl. discovery: %.1f ms\n", MsSince(t0));
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  EXPECT_EQ(list->code, StatusCode::kOk);
  EXPECT_EQ(list->request_id, client.options().client_id + "-" +
                                  list->request_id.substr(list->request_id.rfind('-') + 1));
  EXPECT_EQ(list->client_id, client.options().client_id);
  EXPECT_EQ(list->server_id, "fakeA");
  ASSERT_EQ(list->sessions.size(), 2u);
  EXPECT_EQ(list->sessions[0].session_id, "s1");
  EXPECT_EQ(list->sessions[1].session_id, "s2");

  StatusOr<ReplyResult> get = client.GetSession("s1");
  ASSERT_TRUE(get.ok()) << get.status().ToString();
  EXPECT_TRUE(get->ok());
  ASSERT_TRUE(get->result_state.has_value());
  EXPECT_EQ(get->result_state->session_id, "s1");
  EXPECT_EQ(get->result_state->seq, seqs_["fakeA/s1"]);
  ASSERT_EQ(get->sessions.size(), 1u);

  StatusOr<ReplyResult> missing = client.GetSession("nope");
  ASSERT_TRUE(missing.ok()) << "a server error is a reply, not a failed Call";
  EXPECT_EQ(missing->code, StatusCode::kNotFound);
  EXPECT_NE(missing->message.find("no session 'nope'"), std::string::npos) << missing->message;
  EXPECT_EQ(missing->status().code(), StatusCode::kNotFound);

  CreateRequest create;
  create.session_id = "s1";
  create.mission_name = "ard";
  StatusOr<ReplyResult> exists = client.Create(create);
  ASSERT_TRUE(exists.ok());
  EXPECT_EQ(exists->code, StatusCode::kAlreadyExists);
  create.session_id.clear();
  create.clock_mode = ClockMode::kLockstep;
  StatusOr<ReplyResult> created = client.Create(create);
  ASSERT_TRUE(created.ok());
  EXPECT_EQ(created->code, StatusCode::kOk);
  EXPECT_EQ(created->session_id, "s3");
  ASSERT_EQ(created->sessions.size(), 1u);
  EXPECT_EQ(created->sessions[0].clock_mode, ClockMode::kLockstep);
  EXPECT_EQ(created->sessions[0].status, SessionStatus::kCreated);

  StatusOr<ReplyResult> start = client.Start("s1");
  ASSERT_TRUE(start.ok());
  EXPECT_EQ(start->code, StatusCode::kFailedPrecondition);

  // A request that does not fit the wire type is refused before it is sent.
  StatusOr<ReplyResult> bad = client.Deploy("s1", std::string(40, 'd'));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

TEST_F(ClientLoopbackTest, ConcurrentCallsEachGetTheirOwnReplyAndRoundTripIsMeasured) {
  Server("fakeA");
  Client& client = ClientOf("fakeA");
  ASSERT_TRUE(client.WaitForServer(milliseconds(10000)).ok());
  // Sequential round trips: the HIL case.
  std::vector<double> us;
  for (int i = 0; i < 200; ++i) {
    StatusOr<ReplyResult> r = client.GetSession(i % 2 == 0 ? "s1" : "s2");
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->session_id, i % 2 == 0 ? "s1" : "s2");
    us.push_back(std::chrono::duration<double, std::micro>(r->round_trip).count());
  }
  std::sort(us.begin(), us.end());
  std::printf(
      "[ measure  ] Call GET round trip over 200 calls: p50 %.0f us, p90 %.0f us, "
      "p99 %.0f us, max %.0f us\n",
      us[100], us[180], us[198], us.back());
  RecordProperty("call_p50_us", std::to_string(us[100]));

  // Four threads at once: each reply goes to the call that sent the request.
  std::atomic<int> wrong{0};
  std::atomic<int> failed{0};
  std::mutex first_failure_mutex;
  std::string first_failure;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      const std::string session = t % 2 == 0 ? "s1" : "nope";
      for (int i = 0; i < 25; ++i) {
        StatusOr<ReplyResult> r = client.GetSession(session);
        if (!r.ok()) {
          if (++failed == 1) {
            std::lock_guard<std::mutex> lock(first_failure_mutex);
            first_failure = r.status().ToString();
          }
          continue;
        }
        const bool right = r->session_id == session &&
                           (session == "s1" ? r->ok() : r->code == StatusCode::kNotFound);
        if (!right) ++wrong;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(failed.load(), 0) << "the first: " << first_failure;
  EXPECT_EQ(wrong.load(), 0);
}

TEST_F(ClientLoopbackTest, CallWithNoServerIsUnavailableWithinTheTimeout) {
  Client& client = ClientOf("nobody" + std::to_string(getpid()));
  const auto t0 = Clock::now();
  StatusOr<ReplyResult> r = client.List(milliseconds(500));
  const double ms = MsSince(t0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("no parasim server with id 'nobody"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("on domain " + std::to_string(domain_)), std::string::npos)
      << r.status().message();
  EXPECT_GE(ms, 490);
  EXPECT_LT(ms, 800);
  std::printf("[ measure  ] UNAVAILABLE after %.1f ms (timeout 500 ms)\n", ms);
}

// A server found only by half (its command reader matched, no reply writer): UNAVAILABLE that
// says which half was found and that discovery is still under way, not "no server".
TEST_F(ClientLoopbackTest, AServerFoundByHalfIsUnavailableNamingTheHalfFound) {
  Server("half", {"--no-reply-writer"});
  Client& client = ClientOf("half");
  const Status waited = client.WaitForServer(milliseconds(3000));
  EXPECT_EQ(waited.code(), StatusCode::kUnavailable);
  EXPECT_NE(waited.message().find("'half' on domain " + std::to_string(domain_) +
                                  " not yet matched within 3000 ms: its command reader was "
                                  "found but not its reply writer; discovery is still under way"),
            std::string::npos)
      << waited.message();
  StatusOr<ReplyResult> r = client.List(milliseconds(500));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("its command reader was found but not its reply writer"),
            std::string::npos)
      << r.status().message();
}

TEST_F(ClientLoopbackTest, CallThatGetsNoReplyIsDeadlineExceeded) {
  Server("fakeA");
  Client& client = ClientOf("fakeA");
  ASSERT_TRUE(client.WaitForServer(milliseconds(10000)).ok());
  const auto t0 = Clock::now();
  StatusOr<ReplyResult> r = client.GetSession("no-reply", milliseconds(500));
  const double ms = MsSince(t0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(r.status().message().find("GET no-reply"), std::string::npos) << r.status().message();
  EXPECT_GE(ms, 490);
  EXPECT_LT(ms, 800);
  // The client is still usable afterwards.
  EXPECT_TRUE(client.List(milliseconds(5000)).ok());
}

TEST_F(ClientLoopbackTest, DisposedSessionIsReportedGone) {
  ChildProcess& server = Server("fakeA");
  Client& client = ClientOf("fakeA");
  Collector collector;
  StatusOr<Subscription> sub = client.Subscribe("parasim/fakeA/gone1/*", collector.Callbacks());
  ASSERT_TRUE(sub.ok());
  ASSERT_TRUE(server.WriteLine("add gone1"));
  ASSERT_EQ(server.ReadLineStartingWith("ADDED", milliseconds(5000)), "ADDED gone1");
  EXPECT_TRUE(collector.WaitForKeys(
      Keys({"fakeA/gone1/info", "fakeA/gone1/state", "fakeA/gone1/events"}), milliseconds(10000)));
  ASSERT_TRUE(server.WriteLine("remove gone1"));
  ASSERT_EQ(server.ReadLineStartingWith("REMOVED", milliseconds(5000)), "REMOVED gone1");
  ASSERT_TRUE(
      collector.WaitFor([&] { return !collector.gone_locked().empty(); }, milliseconds(5000)));
  const std::vector<SessionGone> gone = collector.Gone();
  EXPECT_EQ(gone[0].server_id, "fakeA");
  EXPECT_EQ(gone[0].session_id, "gone1");
  EXPECT_TRUE(gone[0].disposed);
}

}  // namespace
}  // namespace parasim::client
