// Sessions as actors: commands queue on their session and run in slices, so that one session's
// long command never delays another's, PAUSE / RESET / DELETE / Stop cut it short, every command
// gets exactly one reply, and a session that throws faults alone.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <cerrno>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "session/session_manager.h"

namespace parasim::session {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A sink that takes `state_delay` for every streamed sample of the sessions named in `slow`
// (a slow display, or a slow disk), and throws on those named in `throwing`.
struct SlowSink : ManagerSink {
  std::set<std::string> slow, throwing;
  std::chrono::microseconds state_delay{1000};
  std::mutex mutex;
  std::vector<std::string> deleted;
  std::map<std::string, SessionStatus> status;

  void OnState(const std::string& id, uint32_t, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {
    if (slow.count(id)) std::this_thread::sleep_for(state_delay);
    if (throwing.count(id)) throw std::runtime_error("the display's buffer broke");
  }
  void OnEvent(const SessionInfoView&, const SessionEvent&, int64_t) override {}
  void OnInfo(const SessionInfoView& info, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    status[info.session_id] = info.status;
  }
  void OnDeleted(const std::string& id, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    deleted.push_back(id);
  }
};

ManagerOptions Options(int workers = 1, int bulk_threads = ManagerOptions().bulk_threads) {
  ManagerOptions o;
  o.missions_dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  o.max_sessions = 16;
  o.worker_threads = workers;
  o.bulk_threads = bulk_threads;
  o.max_commands_per_s_per_client = 0;
  return o;
}

CommandRequest Request(CommandKind kind, const std::string& id) {
  CommandRequest r;
  r.kind = kind;
  r.session_id = id;
  return r;
}

CommandRequest Create(const std::string& id, ClockMode mode = ClockMode::kLockstep) {
  CommandRequest r = Request(CommandKind::kCreate, id);
  r.mission_name = "ard";
  r.clock_mode = mode;
  return r;
}

CommandRequest Step(const std::string& id, int samples) {
  CommandRequest r = Request(CommandKind::kStep, id);
  r.step_samples = samples;
  return r;
}

CommandRequest RunUntilTime(const std::string& id, double t_s) {
  CommandRequest r = Request(CommandKind::kRunUntil, id);
  r.until.kind = UntilCondition::Kind::kSimTime;
  r.until.value = t_s;
  return r;
}

// Submits and hands back the future of the one reply (and fails the test on a second one).
std::future<CommandResult> SubmitAsync(SessionManager& manager, const CommandRequest& r) {
  auto promise = std::make_shared<std::promise<CommandResult>>();
  auto replies = std::make_shared<std::atomic<int>>(0);
  std::future<CommandResult> future = promise->get_future();
  manager.Submit(r, [promise, replies](CommandResult result) {
    ASSERT_EQ(++*replies, 1) << "a second reply to one command";
    promise->set_value(std::move(result));
  });
  return future;
}

CommandResult Wait(std::future<CommandResult>& f, double timeout_s = 60) {
  EXPECT_EQ(f.wait_for(std::chrono::duration<double>(timeout_s)), std::future_status::ready);
  return f.get();
}

TEST(SessionManagerActorTest, ALongRunUntilDoesNotDelayAnotherSessionsSteps) {
  SlowSink sink;
  sink.slow = {"long"};
  // One worker and no bulk threads: the hardest case for the slices.
  SessionManager manager(Options(/*workers=*/1, /*bulk_threads=*/0), &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("long")).status.ok());
  ASSERT_TRUE(manager.Execute(Create("hil")).status.ok());

  // 1 ms per streamed sample at 50 Hz: 25 s of flight take about 1.25 s of wall time.
  const Clock::time_point t0 = Clock::now();
  std::future<CommandResult> run = SubmitAsync(manager, RunUntilTime("long", 25.0));
  std::vector<double> round_trips_s;
  while (run.wait_for(std::chrono::seconds(0)) != std::future_status::ready &&
         round_trips_s.size() < 400) {
    const Clock::time_point sent = Clock::now();
    ASSERT_TRUE(manager.Execute(Step("hil", 1)).status.ok());
    round_trips_s.push_back(SecondsSince(sent));
  }
  const CommandResult done = Wait(run);
  const double run_s = SecondsSince(t0);
  ASSERT_TRUE(done.status.ok()) << done.status.ToString();
  EXPECT_NEAR(done.state->time_s, 25.0, 0.011);
  ASSERT_GT(run_s, 0.5) << "the long command must outlast many steps for the test to mean much";
  ASSERT_GE(round_trips_s.size(), 20u);
  std::sort(round_trips_s.begin(), round_trips_s.end());
  // One slice (5 ms) of the other session, plus a sample or two of overshoot; the bound leaves
  // room for a loaded test machine, and is far below the 1.25 s the old design took.
  EXPECT_LT(round_trips_s.back(), 0.1) << "p50 " << round_trips_s[round_trips_s.size() / 2];
}

// The nice value of the calling thread (Linux: per thread).
int ThreadNice() {
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, 0);
  return errno == 0 ? nice : -100;
}

// Records the nice value of the thread each session's samples are streamed from.
struct PrioritySink : ManagerSink {
  struct Span {  // the simulated times of the states streamed at one nice value
    double first_s = 1e300, last_s = -1e300;
    double length_s() const { return last_s - first_s; }
  };
  std::mutex mutex;
  std::map<std::string, std::map<int, int>> nice_counts;  // session -> nice -> samples
  std::map<std::string, std::map<int, Span>> nice_spans;  // session -> nice -> simulated times

  void OnState(const std::string& id, uint32_t, const std::vector<std::string>&,
               const sim::Sample& sample, uint64_t, int64_t) override {
    const int nice = ThreadNice();
    std::lock_guard<std::mutex> lock(mutex);
    ++nice_counts[id][nice];
    Span& span = nice_spans[id][nice];
    span.first_s = std::min(span.first_s, sample.time_s);
    span.last_s = std::max(span.last_s, sample.time_s);
  }
  void OnEvent(const SessionInfoView&, const SessionEvent&, int64_t) override {}
  void OnInfo(const SessionInfoView&, int64_t) override {}
  void OnDeleted(const std::string&, int64_t) override {}
};

// Bulk work (a RUN_UNTIL past its first slice, an as-fast-as-possible session) runs on the bulk
// threads at their lower priority; interactive work (a lockstep STEP) stays at the workers'; a
// command for a session waiting for a bulk thread is served at once.
TEST(SessionManagerActorTest, BulkWorkRunsAtLowerPriorityAndInteractiveWorkDoesNot) {
  const int base = ThreadNice();
  ManagerOptions options = Options(/*workers=*/1, /*bulk_threads=*/1);
  options.bulk_nice = base + 7;
  if (options.bulk_nice > 19) GTEST_SKIP() << "the test runs at nice " << base;
  PrioritySink sink;
  SessionManager manager(options, &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("long")).status.ok());
  ASSERT_TRUE(manager.Execute(Create("hil")).status.ok());
  // SM2, slower per simulated second than SM1's RUN_UNTIL beside it on the one bulk thread: it
  // is still running (not on the ground) when the RUN_UNTIL ends and the PAUSE below comes.
  CommandRequest afap = Create("afap", ClockMode::kAsFastAsPossible);
  afap.model = "sm2";
  ASSERT_TRUE(manager.Execute(afap).status.ok());
  ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "afap")).status.ok());
  std::future<CommandResult> run = SubmitAsync(manager, RunUntilTime("long", 700.0));
  int steps = 0;  // a rig stepping at about 1 kHz meanwhile
  while (run.wait_for(std::chrono::seconds(0)) != std::future_status::ready && steps < 5000) {
    ASSERT_TRUE(manager.Execute(Step("hil", 1)).status.ok());
    ++steps;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const CommandResult done = Wait(run, 60);
  ASSERT_TRUE(done.status.ok()) << done.status.ToString();
  ASSERT_GE(steps, 20) << "the RUN_UNTIL must outlast many steps for the test to mean much";
  // A PAUSE reaches a session queued for the bulk thread at once.
  const Clock::time_point paused_at = Clock::now();
  const CommandResult paused = manager.Execute(Request(CommandKind::kPause, "afap"));
  EXPECT_LT(SecondsSince(paused_at), 1.0);
  ASSERT_TRUE(paused.status.ok()) << paused.status.ToString();
  EXPECT_EQ(paused.sessions.at(0).status, SessionStatus::kPaused);

  std::lock_guard<std::mutex> lock(sink.mutex);
  // Every lockstep sample (CREATE's and each STEP's) streamed from a worker, at its priority.
  EXPECT_EQ(sink.nice_counts["hil"], (std::map<int, int>{{base, steps + 1}}));
  // The RUN_UNTIL's first slice ran on the worker, the rest on the bulk thread; so did the
  // as-fast-as-possible session's advance after its first tick. Bulk work streams at most
  // max_stream_rate_hz states a second (docs/protocol.md, "Streams"), so the states are not
  // counted but placed: those at the workers' priority all come before the bulk thread's, which
  // carry most of the simulated time.
  for (const char* id : {"long", "afap"}) {
    const std::map<int, int>& counts = sink.nice_counts[id];
    const int at_base = counts.count(base) ? counts.at(base) : 0;
    ASSERT_EQ(counts.count(options.bulk_nice), 1u) << id;
    EXPECT_EQ(counts.size(), at_base ? 2u : 1u) << id;
    const PrioritySink::Span bulk = sink.nice_spans[id][options.bulk_nice];
    if (at_base) {
      const PrioritySink::Span first = sink.nice_spans[id][base];
      EXPECT_LE(first.last_s, bulk.first_s) << id;
      EXPECT_GT(bulk.length_s(), 3 * first.length_s()) << id;
    }
  }
  EXPECT_NEAR(sink.nice_spans["long"][options.bulk_nice].last_s, 700.0, 0.011);
}

// Records the scheduling policy of the thread each session's samples are streamed from.
struct PolicySink : ManagerSink {
  std::mutex mutex;
  std::map<std::string, std::set<int>> policies;  // session -> policies seen

  void OnState(const std::string& id, uint32_t, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {
    const int policy = sched_getscheduler(0);
    std::lock_guard<std::mutex> lock(mutex);
    policies[id].insert(policy);
  }
  void OnEvent(const SessionInfoView&, const SessionEvent&, int64_t) override {}
  void OnInfo(const SessionInfoView&, int64_t) override {}
  void OnDeleted(const std::string&, int64_t) override {}
};

// A server started under a real-time policy (chrt -r, for a HIL rig's latency) keeps it for
// its workers, and its bulk threads leave it for the normal one: a real-time bulk thread would
// hold its core against every interactive thread.
TEST(SessionManagerActorTest, BulkThreadsLeaveARealTimePolicyAndWorkersKeepIt) {
  PolicySink sink;
  std::string skipped;
  std::thread rig([&] {
    sched_param param{};
    param.sched_priority = 1;
    if (pthread_setschedparam(pthread_self(), SCHED_RR, &param) != 0) {
      skipped = "no permission for SCHED_RR (CAP_SYS_NICE)";
      return;
    }
    // The manager's threads are made here: they inherit SCHED_RR.
    SessionManager manager(Options(/*workers=*/1, /*bulk_threads=*/1), &sink);
    manager.StartScheduler();
    ASSERT_TRUE(manager.Execute(Create("hil")).status.ok());
    ASSERT_TRUE(manager.Execute(Create("afap", ClockMode::kAsFastAsPossible)).status.ok());
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "afap")).status.ok());
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(manager.Execute(Step("hil", 1)).status.ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    manager.Stop();
  });
  rig.join();
  if (!skipped.empty()) GTEST_SKIP() << skipped;
  std::lock_guard<std::mutex> lock(sink.mutex);
  EXPECT_EQ(sink.policies["hil"], std::set<int>{SCHED_RR});
  // The as-fast-as-possible session's first tick runs on the worker, the rest on the bulk thread.
  EXPECT_EQ(sink.policies["afap"].count(SCHED_OTHER), 1u);
}

TEST(SessionManagerActorTest, PauseResetAndDeleteCancelALongCommand) {
  SlowSink sink;
  sink.slow = {"p", "r", "d"};
  SessionManager manager(Options(), &sink);
  manager.StartScheduler();
  for (const char* id : {"p", "r", "d"}) ASSERT_TRUE(manager.Execute(Create(id)).status.ok());

  // PAUSE: the RUN_UNTIL is answered CANCELLED where it stopped, the session is PAUSED.
  std::future<CommandResult> run = SubmitAsync(manager, RunUntilTime("p", 500.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const CommandResult paused = manager.Execute(Request(CommandKind::kPause, "p"));
  CommandResult cancelled = Wait(run, 5);
  EXPECT_TRUE(paused.status.ok()) << paused.status.ToString();
  EXPECT_EQ(cancelled.status.code(), StatusCode::kCancelled) << cancelled.status.ToString();
  EXPECT_NE(cancelled.status.message().find("cancelled by PAUSE"), std::string::npos);
  ASSERT_TRUE(cancelled.state.has_value());
  EXPECT_GT(cancelled.state->time_s, 0.0);
  EXPECT_LT(cancelled.state->time_s, 100.0);
  EXPECT_EQ(paused.sessions.at(0).status, SessionStatus::kPaused);

  // RESET: cancelled, and back at t = 0.
  run = SubmitAsync(manager, RunUntilTime("r", 500.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const CommandResult reset = manager.Execute(Request(CommandKind::kReset, "r"));
  cancelled = Wait(run, 5);
  EXPECT_EQ(cancelled.status.code(), StatusCode::kCancelled);
  EXPECT_TRUE(reset.status.ok());
  EXPECT_EQ(reset.state->time_s, 0.0);

  // DELETE: cancelled, and the commands queued behind it find no session.
  run = SubmitAsync(manager, RunUntilTime("d", 500.0));
  std::future<CommandResult> queued = SubmitAsync(manager, Step("d", 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::future<CommandResult> deleted = SubmitAsync(manager, Request(CommandKind::kDelete, "d"));
  std::future<CommandResult> after = SubmitAsync(manager, Step("d", 1));
  EXPECT_EQ(Wait(run, 5).status.code(), StatusCode::kCancelled);
  EXPECT_EQ(Wait(queued, 5).status.code(), StatusCode::kCancelled);
  EXPECT_TRUE(Wait(deleted, 5).status.ok());
  EXPECT_EQ(Wait(after, 5).status.code(), StatusCode::kNotFound);
  EXPECT_EQ(manager.Execute(Request(CommandKind::kGet, "d")).status.code(), StatusCode::kNotFound);
  std::lock_guard<std::mutex> lock(sink.mutex);
  EXPECT_EQ(sink.deleted, std::vector<std::string>{"d"});
}

TEST(SessionManagerActorTest, StopAnswersEveryCommandInFlightOnce) {
  SlowSink sink;
  sink.slow = {"a"};
  auto manager = std::make_unique<SessionManager>(Options(), &sink);
  manager->StartScheduler();
  ASSERT_TRUE(manager->Execute(Create("a")).status.ok());
  std::vector<std::future<CommandResult>> futures;
  futures.push_back(SubmitAsync(*manager, RunUntilTime("a", 500.0)));
  for (int i = 0; i < 5; ++i) futures.push_back(SubmitAsync(*manager, Step("a", 1)));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const Clock::time_point t0 = Clock::now();
  manager->Stop();
  EXPECT_LT(SecondsSince(t0), 1.0) << "Stop waits for a slice, not for the run";
  EXPECT_EQ(Wait(futures[0], 1).status.code(), StatusCode::kCancelled);
  for (size_t i = 1; i < futures.size(); ++i) {
    EXPECT_EQ(Wait(futures[i], 1).status.code(), StatusCode::kUnavailable);
  }
  // After Stop, a command is answered at once.
  EXPECT_EQ(manager->Execute(Request(CommandKind::kGet, "a")).status.code(),
            StatusCode::kUnavailable);
}

TEST(SessionManagerActorTest, ConcurrentClientsGetExactlyOneReplyPerCommand) {
  SlowSink sink;
  SessionManager manager(Options(/*workers=*/2), &sink);
  manager.StartScheduler();
  for (const char* id : {"x", "y", "z"}) ASSERT_TRUE(manager.Execute(Create(id)).status.ok());
  constexpr int kThreads = 8, kPerThread = 250;
  std::atomic<int> replies{0}, doubles{0}, failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      const std::string id = std::string(1, static_cast<char>('x' + t % 3));
      std::vector<std::future<CommandResult>> futures;
      for (int i = 0; i < kPerThread; ++i) {
        auto count = std::make_shared<std::atomic<int>>(0);
        auto promise = std::make_shared<std::promise<CommandResult>>();
        futures.push_back(promise->get_future());
        manager.Submit(i % 2 ? Step(id, 1) : Request(CommandKind::kGet, id),
                       [&, count, promise](CommandResult r) {
                         if (++*count > 1) {
                           ++doubles;
                           return;
                         }
                         ++replies;
                         promise->set_value(std::move(r));
                       });
      }
      for (auto& f : futures) {
        if (f.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
          ++failures;
          continue;
        }
        const CommandResult r = f.get();
        // The queue limit (64 per session) may refuse some; nothing else may go wrong.
        if (!r.status.ok() && r.status.code() != StatusCode::kResourceExhausted) ++failures;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(replies, kThreads * kPerThread);
  EXPECT_EQ(doubles, 0);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(manager.Health().queued_commands, 0u);
}

TEST(SessionManagerActorTest, ASessionThatThrowsFaultsAloneWithTheReason) {
  SlowSink sink;
  sink.throwing = {"bad"};
  SessionManager manager(Options(/*workers=*/2), &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("good")).status.ok());
  // The first sample published at creation throws: the session is created FAULTED or the
  // CREATE fails; either way the reason is given and the server runs on.
  const CommandResult bad = manager.Execute(Create("bad"));
  if (bad.status.ok()) {
    const CommandResult step = manager.Execute(Step("bad", 5));
    EXPECT_EQ(step.status.code(), StatusCode::kInternal) << step.status.ToString();
    const CommandResult got = manager.Execute(Request(CommandKind::kGet, "bad"));
    ASSERT_EQ(got.sessions.size(), 1u);
    EXPECT_EQ(got.sessions[0].status, SessionStatus::kFaulted);
    EXPECT_NE(got.sessions[0].fault_reason.find("the display's buffer broke"), std::string::npos)
        << got.sessions[0].fault_reason;
  } else {
    EXPECT_NE(bad.status.message().find("the display's buffer broke"), std::string::npos)
        << bad.status.ToString();
  }
  const CommandResult good = manager.Execute(Step("good", 5));
  ASSERT_TRUE(good.status.ok()) << good.status.ToString();
  EXPECT_NEAR(good.state->time_s, 0.05, 1e-9);  // 5 samples of 10 ms
}

TEST(SessionManagerActorTest, QueueDepthAndCommandRateAreBounded) {
  SlowSink sink;
  sink.slow = {"q"};
  ManagerOptions o = Options();
  o.max_queue_depth = 4;
  o.max_commands_per_s_per_client = 10;  // a burst of 20
  SessionManager manager(o, &sink);
  manager.StartScheduler();
  ASSERT_TRUE(manager.Execute(Create("q")).status.ok());
  std::vector<std::future<CommandResult>> futures;
  futures.push_back(SubmitAsync(manager, RunUntilTime("q", 500.0)));
  for (int i = 0; i < 10; ++i) futures.push_back(SubmitAsync(manager, Step("q", 1)));
  int refused = 0;
  for (size_t i = 1; i < futures.size(); ++i) {
    if (futures[i].wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      const CommandResult r = futures[i].get();
      EXPECT_EQ(r.status.code(), StatusCode::kResourceExhausted);
      EXPECT_NE(r.status.message().find("commands waiting"), std::string::npos);
      ++refused;
    }
  }
  EXPECT_EQ(refused, 7);  // the running one and 3 queued fill the depth of 4
  ASSERT_TRUE(manager.Execute(Request(CommandKind::kDelete, "q")).status.ok());

  int limited = 0;
  for (int i = 0; i < 50; ++i) {
    CommandRequest list = Request(CommandKind::kList, "");
    list.client_id = "flooder";
    if (manager.Execute(list).status.code() == StatusCode::kResourceExhausted) ++limited;
  }
  EXPECT_GE(limited, 25);
  EXPECT_LE(limited, 31);
  CommandRequest other = Request(CommandKind::kList, "");
  other.client_id = "polite";
  EXPECT_TRUE(manager.Execute(other).status.ok());
  EXPECT_GE(manager.Health().commands_refused, static_cast<uint64_t>(7 + limited));
}

TEST(SessionManagerActorTest, DeletingRealTimeSessionsWhileTheyTickIsSafe) {
  SlowSink sink;
  SessionManager manager(Options(/*workers=*/2), &sink);
  manager.StartScheduler();
  for (int i = 0; i < 20; ++i) {
    const std::string id = "rt" + std::to_string(i);
    CommandRequest c = Create(id, i % 2 ? ClockMode::kRealTime : ClockMode::kAsFastAsPossible);
    c.time_scale = 10;
    ASSERT_TRUE(manager.Execute(c).status.ok());
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, id)).status.ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(i % 5));
    ASSERT_TRUE(manager.Execute(Request(CommandKind::kDelete, id)).status.ok());
  }
  EXPECT_EQ(manager.session_count(), 0u);
  std::lock_guard<std::mutex> lock(sink.mutex);
  EXPECT_EQ(sink.deleted.size(), 20u);
}

TEST(SessionManagerActorTest, RealTimePacingFollowsTheMonotonicClockNotTheWallClock) {
  SlowSink sink;
  ManagerOptions o = Options(/*workers=*/1);
  // The wall clock steps back an hour after the start (an NTP correction).
  const auto start = std::chrono::system_clock::now();
  o.clock = [start] {
    auto now = std::chrono::system_clock::now();
    if (now - start > std::chrono::milliseconds(100)) now -= std::chrono::hours(1);
    return static_cast<int64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
  };
  SessionManager manager(o, &sink);
  manager.StartScheduler();
  CommandRequest c = Create("rt", ClockMode::kRealTime);
  c.time_scale = 2;
  ASSERT_TRUE(manager.Execute(c).status.ok());
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(manager.Execute(Request(CommandKind::kStart, "rt")).status.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  const double elapsed_s = SecondsSince(t0);
  const double sim_s = manager.Execute(Request(CommandKind::kGet, "rt")).state->time_s;
  EXPECT_NEAR(sim_s, 2 * elapsed_s, 0.15) << "elapsed " << elapsed_s;
}

}  // namespace
}  // namespace parasim::session
