// The client library against the real parasim-server, a separate process over DDS on loopback,
// on a domain of this test process's own: pull handlers, the shared dispatch thread, CallAsync,
// the default timeout and the typed setters. Each case starts its own server (ctest runs each in
// its own process); at most three participants (the server and two clients) are alive at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "integration/client_support.h"
#include "integration/process.h"
#include "parasim/client/parasim_client.h"

namespace parasim::client {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kServerExe = PARASIM_SERVER_EXE;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Polls `pred` every 5 ms until it holds or `timeout` passes.
template <typename Pred>
bool Eventually(Pred pred, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!pred()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

// The seq of the newest sample of `key` a handler holds, 0 if none.
std::uint64_t LatestSeq(const PullHandler<StateSample>& h, const std::string& key) {
  const std::optional<StateSample> s = h.Latest(key);
  return s ? s->seq : 0;
}

using testing::Must;

CreateRequest Lockstep(const std::string& id, const std::string& model = "") {
  CreateRequest c;
  c.session_id = id;
  c.mission_name = "ard";
  c.model = model;
  c.clock_mode = ClockMode::kLockstep;
  return c;
}

class ClientServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SetDdsLogging(DdsLogging::kErrors);
    domain_ = testing::TestDomain(3);
    id_ = "cs" + std::to_string(getpid());
    data_dir_ = ::testing::TempDir() + "/parasim_cs_" + id_;
    server_ = std::make_unique<testing::Process>(
        std::vector<std::string>{kServerExe, "--loopback", "--domain", std::to_string(domain_),
                                 "--server-id", id_, "--data-dir", data_dir_, "--log-level",
                                 "warn"},
        ::testing::TempDir() + "/parasim_cs_" + id_ + ".log");
    client_ = MakeClient("cs");
    ASSERT_TRUE(client_->WaitForServer(20s).ok()) << server_->Log();
  }
  void TearDown() override {
    client_.reset();
    if (server_) {  // not made when SetUp could not spawn it
      server_->Terminate();
      EXPECT_EQ(server_->Wait(20s), std::optional<int>(0)) << server_->Log();
    }
    std::filesystem::remove_all(data_dir_);
  }

  std::unique_ptr<Client> MakeClient(const std::string& name, ClientOptions o = {}) {
    o.domain_id = domain_;
    if (o.server_id == "local") o.server_id = id_;
    o.loopback_only = true;
    o.client_id = name + "-" + std::to_string(getpid());
    return std::make_unique<Client>(o);
  }
  std::string Key(const std::string& session, const std::string& stream) const {
    return "parasim/" + id_ + "/" + session + "/" + stream;
  }

  int domain_ = 0;
  std::string id_;
  std::string data_dir_;
  std::unique_ptr<testing::Process> server_;
  std::unique_ptr<Client> client_;
};

// ---------------------------------------------------------------------------------------------
// Pull handlers

TEST_F(ClientServerTest, PullLatestHoldsTheNewestSampleOfARunningSessionAndNothingStale) {
  CreateRequest rt;
  rt.session_id = "rt";
  rt.mission_name = "ard";
  rt.clock_mode = ClockMode::kRealTime;
  Must(client_->Create(rt));
  StatusOr<Subscription> sub = client_->Subscribe(Key("rt", "state"), PullStreams::State());
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  PullHandler<StateSample> states = sub->states();
  ASSERT_TRUE(states.active());
  EXPECT_FALSE(sub->events().active()) << "only the state stream is pulled";

  // The session runs in real time at 50 Hz; the handler follows it.
  Must(client_->Start("rt"));
  std::optional<StateSample> first = states.PopFor(5s);
  ASSERT_TRUE(first.has_value()) << "no state within 5 s";
  EXPECT_EQ(first->key_expr(), Key("rt", "state"));
  std::this_thread::sleep_for(500ms);
  EXPECT_LE(states.size(), 1u) << "one key: never more than one sample waiting";
  std::optional<StateSample> running = states.TryPop();
  ASSERT_TRUE(running.has_value());
  EXPECT_GT(running->seq, first->seq + 10) << "half a second at 50 Hz later";

  // Paused, the session's newest sample is the one PAUSE answers with; the handler holds exactly
  // that one, and a TryPop gives it at most once.
  const ReplyResult paused = Must(client_->Pause("rt"));
  ASSERT_TRUE(paused.result_state.has_value());
  const std::uint64_t last = paused.result_state->seq;
  const std::string key = Key("rt", "state");
  ASSERT_TRUE(Eventually([&] { return LatestSeq(states, key) == last; }, 3s))
      << "latest " << LatestSeq(states, key) << ", paused at " << last;
  std::this_thread::sleep_for(200ms);  // nothing older may come after it
  EXPECT_EQ(LatestSeq(states, key), last);
  std::optional<StateSample> popped = states.TryPop();
  if (popped) {
    EXPECT_EQ(popped->seq, last) << "a stale sample was waiting";
  }
  EXPECT_FALSE(states.TryPop().has_value());
  EXPECT_EQ(states.size(), 0u);
  ASSERT_EQ(states.LatestAll().size(), 1u);
  EXPECT_EQ(states.LatestAll()[0].seq, last);
  EXPECT_DOUBLE_EQ(states.LatestAll()[0].sim_time_s, paused.result_state->sim_time_s);
}

TEST_F(ClientServerTest, PullLatestAfterABurstGivesOnlyTheLastSampleAndForgetsADeletedSession) {
  Must(client_->Create(Lockstep("burst")));
  StatusOr<Subscription> sub =
      client_->Subscribe("parasim/" + id_ + "/*/state", PullStreams::State(PullOptions::Latest()));
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  PullHandler<StateSample> states = sub->states();
  const std::string key = Key("burst", "state");
  ASSERT_TRUE(states.PopFor(5s).has_value()) << "the transient-local initial state";
  std::uint64_t pops = 1;

  // 500 samples streamed back to back, none taken meanwhile.
  const ReplyResult stepped = Must(client_->Step("burst", 500));
  ASSERT_TRUE(stepped.result_state.has_value());
  const std::uint64_t last = stepped.result_state->seq;
  ASSERT_TRUE(Eventually([&] { return LatestSeq(states, key) == last; }, 5s));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(states.size(), 1u) << "the burst left exactly one sample to take";
  std::optional<StateSample> s = states.TryPop();
  ASSERT_TRUE(s.has_value());
  ++pops;
  EXPECT_EQ(s->seq, last);
  EXPECT_EQ(s->sim_time_s, stepped.result_state->sim_time_s);
  EXPECT_FALSE(states.TryPop().has_value()) << "nothing stale behind it";
  // Accounting: every sample put in was either taken or superseded.
  EXPECT_EQ(states.pushed(), states.dropped() + pops);
  // How many of the burst reach the handler is the transport's business (the state writer keeps
  // one sample per session and repairs only that; a busy machine's socket drops the rest):
  // whatever came before the last was superseded, none was delivered.
  EXPECT_EQ(states.dropped(), states.pushed() - pops);
  EXPECT_EQ(sub->stats().dropped, states.dropped());
  std::printf("[ measure  ] burst of %llu samples: %llu reached the handler, %llu superseded\n",
              static_cast<unsigned long long>(last - 1),
              static_cast<unsigned long long>(states.pushed() - 1),
              static_cast<unsigned long long>(states.dropped()));

  // A deleted session is nobody's latest value, even one not taken yet (which is then dropped).
  const std::uint64_t fresh = Must(client_->Step("burst", 10)).result_state->seq;
  ASSERT_TRUE(Eventually([&] { return LatestSeq(states, key) == fresh; }, 5s));
  EXPECT_EQ(states.size(), 1u);
  Must(client_->Delete("burst"));
  EXPECT_TRUE(Eventually([&] { return !states.Latest(key).has_value(); }, 5s))
      << "the deleted session's state is still there";
  EXPECT_TRUE(states.LatestAll().empty());
  EXPECT_EQ(states.size(), 0u);
  EXPECT_FALSE(states.TryPop().has_value());
  EXPECT_EQ(states.pushed(), states.dropped() + pops);

  // Stopped, the handler keeps nothing coming and says so; a waiting PopFor returns at once.
  sub.value().Stop();
  EXPECT_FALSE(states.active());
  const auto t0 = Clock::now();
  EXPECT_FALSE(states.PopFor(5s).has_value());
  EXPECT_LT(MsSince(t0), 1000);
}

// ---------------------------------------------------------------------------------------------
// State frames (SubscribeOptions::state_frames)

// What a state subscription received, per session: the seq numbers in arrival order.
class SeqLog {
 public:
  SubscriptionCallbacks Callbacks() {
    SubscriptionCallbacks cb;
    cb.on_state = [this](const StateSample& s) {
      std::lock_guard<std::mutex> lock(mutex_);
      seqs_[s.session_id].push_back(s.seq);
    };
    return cb;
  }
  std::map<std::string, std::vector<std::uint64_t>> Get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seqs_;
  }
  std::uint64_t Last(const std::string& session) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = seqs_.find(session);
    return it == seqs_.end() || it->second.empty() ? 0 : it->second.back();
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<std::uint64_t>> seqs_;
};

TEST_F(ClientServerTest, StateFramesCarryEverySampleOfTheMatchedSessionsInOrder) {
  const std::vector<std::string> ids = {"fa", "fb", "fc"};
  for (const std::string& id : ids) Must(client_->Create(Lockstep(id)));
  // Three subscribers: the state topic itself, frames of every session, frames of one session.
  // Deep enough that no callback queue drops a sample. A session's seq numbers have no gaps, so
  // the samples a subscriber should get are the range from the first live one to the last.
  SubscribeOptions plain;
  plain.state_history_depth = 1024;
  SubscribeOptions framed = plain;
  framed.state_frames = true;
  SeqLog reference, all_frames, one_frame;
  const std::string every = "parasim/" + id_ + "/*/state";
  StatusOr<Subscription> ref_sub = client_->Subscribe(every, reference.Callbacks(), plain);
  StatusOr<Subscription> all_sub = client_->Subscribe(every, all_frames.Callbacks(), framed);
  StatusOr<Subscription> one_sub =
      client_->Subscribe(Key("fb", "state"), one_frame.Callbacks(), framed);
  ASSERT_TRUE(ref_sub.ok() && all_sub.ok() && one_sub.ok());
  ASSERT_TRUE(Eventually(
      [&] {
        return ref_sub->stats().matched_writers > 0 && all_sub->stats().matched_writers > 0 &&
               one_sub->stats().matched_writers > 0;
      },
      10s))
      << "the subscriptions never matched the server's writers";
  // The reference also gets each session's initial state (transient local); frames are live
  // only. Wait for those so that what follows is what all three saw live.
  for (const std::string& id : ids) {
    ASSERT_TRUE(Eventually([&] { return reference.Last(id) > 0; }, 5s)) << id;
  }
  std::map<std::string, std::uint64_t> first_live;
  for (const std::string& id : ids) first_live[id] = reference.Last(id) + 1;

  // Bursts from the three sessions, interleaved (STEPs of 600 output samples, 300 streamed, fill
  // frames past their bound of 256 states), and short STEPs of two samples each.
  std::map<std::string, std::uint64_t> last;
  for (int round = 0; round < 3; ++round) {
    for (const std::string& id : ids) {
      const ReplyResult r = Must(client_->Step(id, round == 1 ? 2 : 600));
      ASSERT_TRUE(r.result_state.has_value());
      last[id] = r.result_state->seq;
    }
  }
  for (const std::string& id : ids) {
    ASSERT_TRUE(Eventually([&] { return reference.Last(id) == last[id]; }, 10s)) << id;
    ASSERT_TRUE(Eventually([&] { return all_frames.Last(id) == last[id]; }, 10s))
        << id << ": frames reached seq " << all_frames.Last(id) << " of " << last[id];
  }
  ASSERT_TRUE(Eventually([&] { return one_frame.Last("fb") == last["fb"]; }, 10s));
  std::this_thread::sleep_for(200ms);  // nothing more may come

  const auto ref = reference.Get(), frames = all_frames.Get(), one = one_frame.Get();
  for (const std::string& id : ids) {
    std::vector<std::uint64_t> expected;
    for (std::uint64_t seq = first_live[id]; seq <= last[id]; ++seq) expected.push_back(seq);
    // STEP counts output samples (100 Hz) and the stream runs at 50 Hz: half of them stream.
    ASSERT_GT(expected.size(), 256u) << id << ": some frames must have been cut at their bound";
    // The state topic's subscriber has the newest sample; it may have missed some of a burst
    // (its writer keeps one sample per session, for the latest value, and repairs only that).
    EXPECT_EQ(ref.at(id).back(), last[id]) << id;
    // Frames: exactly the live samples, each once, in order.
    const std::vector<std::uint64_t>& got = frames.at(id);
    const auto differ = std::mismatch(got.begin(), got.end(), expected.begin(), expected.end());
    EXPECT_TRUE(got == expected) << id << ": " << got.size() << " samples of " << expected.size()
                                 << "; first difference at " << (differ.first - got.begin())
                                 << ": got "
                                 << (differ.first == got.end() ? std::string("nothing")
                                                               : std::to_string(*differ.first))
                                 << ", expected "
                                 << (differ.second == expected.end()
                                         ? std::string("nothing")
                                         : std::to_string(*differ.second));
  }
  EXPECT_EQ(one.size(), 1u) << "the one-session subscription got other sessions' samples";
  EXPECT_EQ(one.at("fb"), frames.at("fb"));
  // The frames carried every session's samples to both framed subscriptions; the one-session
  // one kept a third of them.
  EXPECT_EQ(all_sub->stats().received, all_sub->stats().delivered);
  EXPECT_EQ(one_sub->stats().received, all_sub->stats().received);
  EXPECT_EQ(one_sub->stats().delivered, frames.at("fb").size());
}

TEST_F(ClientServerTest, PullFifoKeepsItsBoundDropsTheOldestAndCountsThem) {
  Must(client_->Create(Lockstep("fifo")));
  constexpr std::size_t kCapacity = 10;
  SubscribeOptions deep;
  deep.state_history_depth = 256;  // the reader keeps the burst; the handler's bound decides
  StatusOr<Subscription> sub = client_->Subscribe(
      Key("fifo", "state"), PullStreams::State(PullOptions::Fifo(kCapacity)), deep);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  PullHandler<StateSample> states = sub->states();
  EXPECT_EQ(states.options().mode, PullOptions::Mode::kFifo);
  std::optional<StateSample> initial = states.PopFor(5s);
  ASSERT_TRUE(initial.has_value());
  ASSERT_EQ(states.pushed(), 1u);

  const ReplyResult stepped = Must(client_->Step("fifo", 100));
  const std::uint64_t last = stepped.result_state->seq;
  ASSERT_TRUE(Eventually([&] { return LatestSeq(states, Key("fifo", "state")) == last; }, 5s));
  std::this_thread::sleep_for(200ms);
  const std::uint64_t arrived = states.pushed() - 1;  // of this burst
  ASSERT_GT(arrived, kCapacity) << "the burst must overflow the FIFO for this test";
  EXPECT_EQ(states.size(), kCapacity);
  EXPECT_EQ(states.dropped(), arrived - kCapacity) << "everything beyond the bound, counted";
  EXPECT_EQ(sub->stats().dropped, states.dropped());
  // What is held: the newest kCapacity, oldest first, the last one being the STEP's.
  std::vector<std::uint64_t> seqs;
  while (std::optional<StateSample> s = states.TryPop()) seqs.push_back(s->seq);
  ASSERT_EQ(seqs.size(), kCapacity);
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_GT(seqs[i], seqs[i - 1]);
  EXPECT_EQ(seqs.back(), last);
  if (arrived == last - initial->seq) {  // every sample of the burst arrived (the usual case)
    EXPECT_EQ(seqs.front(), last - kCapacity + 1);
  }
  EXPECT_FALSE(states.TryPop().has_value());
  EXPECT_EQ(states.size(), 0u);
  std::printf("[ measure  ] burst of %llu samples: %llu arrived, %llu dropped at capacity %zu\n",
              static_cast<unsigned long long>(last - initial->seq),
              static_cast<unsigned long long>(arrived),
              static_cast<unsigned long long>(states.dropped()), kCapacity);
}

TEST_F(ClientServerTest, PullAndCallbackStreamsMixAndBadPullOptionsAreRefused) {
  Must(client_->Create(Lockstep("mix")));
  std::atomic<int> events{0};
  SubscriptionCallbacks cb;
  cb.on_event = [&](const EventSample&) { ++events; };
  PullStreams pull;
  pull.info = PullOptions::Latest();
  StatusOr<Subscription> sub = client_->Subscribe("parasim/" + id_ + "/mix/*", cb, pull);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  std::optional<SessionInfoSample> info = sub->infos().PopFor(5s);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->session_id, "mix");
  EXPECT_EQ(info->clock_mode, ClockMode::kLockstep);
  EXPECT_TRUE(Eventually([&] { return events.load() > 0; }, 5s)) << "the events, called back";

  SubscriptionCallbacks both;
  both.on_state = [](const StateSample&) {};
  PullStreams state;
  state.state = PullOptions::Latest();
  StatusOr<Subscription> twice = client_->Subscribe(Key("mix", "state"), both, state);
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(twice.status().message().find("state"), std::string::npos) << twice.status().message();
  StatusOr<Subscription> empty_fifo =
      client_->Subscribe(Key("mix", "state"), PullStreams::State(PullOptions::Fifo(0)));
  ASSERT_FALSE(empty_fifo.ok());
  EXPECT_EQ(empty_fifo.status().code(), StatusCode::kInvalidArgument);
  StatusOr<Subscription> nothing = client_->Subscribe(Key("mix", "state"), PullStreams{});
  ASSERT_FALSE(nothing.ok());
  EXPECT_EQ(nothing.status().code(), StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// The dispatch thread

TEST_F(ClientServerTest, CallbacksOfEverySubscriptionAndOfCallAsyncRunOnOneThread) {
  Must(client_->Create(Lockstep("t1")));
  Must(client_->Create(Lockstep("t2")));
  std::mutex mutex;
  std::set<std::thread::id> state_threads, info_threads, async_threads;
  SubscriptionCallbacks states;
  states.on_state = [&](const StateSample&) {
    std::lock_guard<std::mutex> lock(mutex);
    state_threads.insert(std::this_thread::get_id());
  };
  SubscriptionCallbacks infos;
  infos.on_info = [&](const SessionInfoSample&) {
    std::lock_guard<std::mutex> lock(mutex);
    info_threads.insert(std::this_thread::get_id());
  };
  StatusOr<Subscription> a = client_->Subscribe(Key("t1", "state"), states);
  StatusOr<Subscription> b = client_->Subscribe(Key("t2", "info"), infos);
  ASSERT_TRUE(a.ok() && b.ok());
  Must(client_->Step("t1", 20));
  Must(client_->Step("t2", 20));
  std::promise<void> async_done;
  CommandRequest get;
  get.kind = CommandKind::kGet;
  get.session_id = "t1";
  client_->CallAsync(get, [&](StatusOr<ReplyResult>) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      async_threads.insert(std::this_thread::get_id());
    }
    async_done.set_value();
  });
  ASSERT_EQ(async_done.get_future().wait_for(5s), std::future_status::ready);
  ASSERT_TRUE(Eventually(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return !state_threads.empty() && !info_threads.empty();
      },
      5s));
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(state_threads.size(), 1u);
  ASSERT_EQ(info_threads.size(), 1u);
  ASSERT_EQ(async_threads.size(), 1u);
  EXPECT_EQ(*state_threads.begin(), *info_threads.begin()) << "two subscriptions, one thread";
  EXPECT_EQ(*state_threads.begin(), *async_threads.begin()) << "CallAsync's callback too";
  EXPECT_NE(*state_threads.begin(), std::this_thread::get_id());
}

TEST_F(ClientServerTest, ASlowCallbackHoldsUpNeitherDdsNorCallsNorAnotherClient) {
  Must(client_->Create(Lockstep("slow")));
  const std::string key = Key("slow", "state");
  // The slow callback: its first sample blocks the dispatch thread until released.
  std::mutex mutex;
  std::condition_variable cv;
  bool release = false;
  std::vector<std::uint64_t> slow_seqs;
  SubscriptionCallbacks slow;
  slow.on_state = [&](const StateSample& s) {
    std::unique_lock<std::mutex> lock(mutex);
    slow_seqs.push_back(s.seq);
    cv.notify_all();
    cv.wait(lock, [&] { return release; });
  };
  StatusOr<Subscription> slow_sub = client_->Subscribe(key, slow);
  ASSERT_TRUE(slow_sub.ok());
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return !slow_seqs.empty(); }));
  }
  // The dispatch thread is now blocked. The same client's pull handler, its calls, and another
  // client's callbacks go on.
  StatusOr<Subscription> pulled =
      client_->Subscribe(key, PullStreams::State(PullOptions::Latest()));
  ASSERT_TRUE(pulled.ok());
  std::unique_ptr<Client> other = MakeClient("cs-other", [&] {
    ClientOptions o;
    o.server_id = id_;
    return o;
  }());
  std::atomic<std::uint64_t> other_seq{0};
  SubscriptionCallbacks other_cb;
  other_cb.on_state = [&](const StateSample& s) { other_seq = s.seq; };
  StatusOr<Subscription> other_sub = other->Subscribe(key, other_cb);
  ASSERT_TRUE(other_sub.ok());

  std::uint64_t last = 0;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    const ReplyResult stepped = Must(client_->Step("slow", 50));
    EXPECT_LT(MsSince(t0), 2000) << "a Call waited for the blocked dispatch thread";
    last = stepped.result_state->seq;
  }
  EXPECT_TRUE(Eventually([&] { return LatestSeq(pulled->states(), key) == last; }, 5s))
      << "the intake stopped while a callback was busy";
  EXPECT_TRUE(Eventually([&] { return other_seq.load() == last; }, 10s))
      << "another client's callback got " << other_seq.load() << " of " << last;
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(slow_seqs.size(), 1u) << "still in the first callback";
  }

  // Released: the slow subscription's queue held one sample of its key (depth 1), the newest;
  // what it skipped is counted.
  {
    std::lock_guard<std::mutex> lock(mutex);
    release = true;
    cv.notify_all();
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return slow_seqs.size() >= 2; }));
  }
  std::this_thread::sleep_for(200ms);
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(slow_seqs.size(), 2u);
  EXPECT_EQ(slow_seqs.back(), last) << "the one sample waiting was the newest";
  EXPECT_GT(slow_sub->stats().dropped, 0u);
}

TEST_F(ClientServerTest, ACallbackMayCallTheClientAndStopItsOwnSubscription) {
  Must(client_->Create(Lockstep("re")));
  std::promise<std::pair<Status, Status>> done;
  std::promise<void> assigned;  // the callback may come before Subscribe has returned
  std::shared_future<void> self_ready = assigned.get_future().share();
  std::atomic<int> calls{0};
  std::unique_ptr<Subscription> self = std::make_unique<Subscription>();
  SubscriptionCallbacks cb;
  cb.on_state = [&](const StateSample&) {
    if (++calls != 1) return;
    self_ready.wait();
    // A synchronous call, an asynchronous one waited for here, a new subscription, and the end
    // of this very subscription: all from the dispatch thread.
    const Status get = CallStatus(client_->GetSession("re", 5s));
    std::future<StatusOr<ReplyResult>> list = client_->CallAsync(CommandRequest{}, 5s);
    const Status listed = CallStatus(list.get());
    StatusOr<Subscription> inner = client_->Subscribe(Key("re", "info"), PullStreams::State());
    EXPECT_TRUE(inner.ok());
    self->Stop();
    done.set_value({get, listed});
  };
  StatusOr<Subscription> sub = client_->Subscribe(Key("re", "state"), cb);
  ASSERT_TRUE(sub.ok());
  *self = std::move(sub).value();
  assigned.set_value();
  std::future<std::pair<Status, Status>> result = done.get_future();
  ASSERT_EQ(result.wait_for(10s), std::future_status::ready) << "a callback deadlocked";
  EXPECT_TRUE(result.get().first.ok());
  EXPECT_FALSE(self->active());
  Must(client_->Step("re", 20));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(calls.load(), 1) << "a stopped subscription was called back";
}

// ---------------------------------------------------------------------------------------------
// CallAsync

TEST_F(ClientServerTest, CallAsyncFutureAndCallbackEachGetExactlyOneReply) {
  constexpr int kCalls = 20;
  for (int i = 0; i < kCalls; ++i) Must(client_->Create(Lockstep("a" + std::to_string(i))));
  const std::uint64_t replies_before = client_->stats().replies_received;

  std::vector<std::future<StatusOr<ReplyResult>>> futures;
  std::mutex mutex;
  std::vector<std::vector<ReplyResult>> called(kCalls);
  std::vector<std::thread::id> threads;
  for (int i = 0; i < kCalls; ++i) {
    CommandRequest get;
    get.kind = CommandKind::kGet;
    get.session_id = "a" + std::to_string(i);
    futures.push_back(client_->CallAsync(get));
    client_->CallAsync(get, [&, i](StatusOr<ReplyResult> r) {
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      std::lock_guard<std::mutex> lock(mutex);
      called[i].push_back(std::move(r).value());
      threads.push_back(std::this_thread::get_id());
    });
  }
  std::set<std::string> request_ids;
  for (int i = 0; i < kCalls; ++i) {
    ASSERT_EQ(futures[i].wait_for(5s), std::future_status::ready);
    const ReplyResult r = Must(futures[i].get());
    EXPECT_EQ(r.session_id, "a" + std::to_string(i));
    ASSERT_TRUE(r.result_state.has_value());
    EXPECT_EQ(r.result_state->session_id, "a" + std::to_string(i));
    EXPECT_GT(r.round_trip.count(), 0);
    request_ids.insert(r.request_id);
  }
  ASSERT_TRUE(Eventually(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return threads.size() == static_cast<std::size_t>(kCalls);
      },
      5s));
  std::this_thread::sleep_for(300ms);  // a second completion would come now
  std::lock_guard<std::mutex> lock(mutex);
  for (int i = 0; i < kCalls; ++i) {
    ASSERT_EQ(called[i].size(), 1u) << "callback " << i;
    EXPECT_EQ(called[i][0].session_id, "a" + std::to_string(i));
    EXPECT_TRUE(called[i][0].ok());
    request_ids.insert(called[i][0].request_id);
  }
  EXPECT_EQ(request_ids.size(), 2u * kCalls) << "each call had its own request and reply";
  EXPECT_EQ(client_->stats().replies_received - replies_before, 2u * kCalls);
  EXPECT_EQ(client_->stats().replies_unmatched, 0u);
  for (std::thread::id t : threads) EXPECT_NE(t, std::this_thread::get_id());
}

TEST_F(ClientServerTest, CallAsyncReportsTheTimeoutOnceAndARefusedRequestNotFromTheCall) {
  Must(client_->Create(Lockstep("long", "sm2")));
  CommandRequest to_ground;
  to_ground.kind = CommandKind::kRunUntil;
  to_ground.session_id = "long";
  to_ground.until_kind = UntilKind::kAltitude;
  to_ground.until_altitude_m = 0;
  // SM2 to the ground takes the server most of a second: far beyond 50 ms.
  const auto t0 = Clock::now();
  std::future<StatusOr<ReplyResult>> future = client_->CallAsync(to_ground, 50ms);
  ASSERT_EQ(future.wait_for(5s), std::future_status::ready);
  const StatusOr<ReplyResult> r = future.get();
  const double waited = MsSince(t0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDeadlineExceeded) << r.status().ToString();
  EXPECT_NE(r.status().message().find("within 50 ms"), std::string::npos);
  EXPECT_GE(waited, 45);
  EXPECT_LT(waited, 1500);
  // The late reply arrives later and completes nothing.
  EXPECT_TRUE(Eventually([&] { return client_->stats().replies_unmatched == 1; }, 30s));

  // The callback form, the same way.
  std::atomic<int> calls{0};
  std::promise<Status> status;
  CommandRequest again = to_ground;
  Must(client_->Reset("long"));
  client_->CallAsync(
      again,
      [&](StatusOr<ReplyResult> res) {
        if (++calls == 1) status.set_value(res.status());
      },
      50ms);
  std::future<Status> got = status.get_future();
  ASSERT_EQ(got.wait_for(5s), std::future_status::ready);
  EXPECT_EQ(got.get().code(), StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(Eventually([&] { return client_->stats().replies_unmatched == 2; }, 30s));
  EXPECT_EQ(calls.load(), 1);

  // A request the wire type cannot hold: refused through the callback, on the dispatch thread,
  // never inline on the caller's.
  CommandRequest bad;
  bad.kind = CommandKind::kGet;
  bad.session_id = "not a level!";
  std::promise<std::pair<Status, std::thread::id>> refused;
  client_->CallAsync(bad, [&](StatusOr<ReplyResult> res) {
    refused.set_value({res.status(), std::this_thread::get_id()});
  });
  std::future<std::pair<Status, std::thread::id>> refusal = refused.get_future();
  ASSERT_EQ(refusal.wait_for(5s), std::future_status::ready);
  const auto [bad_status, bad_thread] = refusal.get();
  EXPECT_EQ(bad_status.code(), StatusCode::kInvalidArgument) << bad_status.ToString();
  EXPECT_NE(bad_thread, std::this_thread::get_id());
}

TEST_F(ClientServerTest, CallAsyncWithoutAServerIsUnavailableAtItsDeadline) {
  ClientOptions o;
  o.server_id = "nobody" + std::to_string(getpid());
  std::unique_ptr<Client> lonely = MakeClient("cs-lonely", o);
  const auto t0 = Clock::now();
  std::future<StatusOr<ReplyResult>> future = lonely->CallAsync(CommandRequest{}, 300ms);
  std::promise<std::pair<Status, double>> called;
  lonely->CallAsync(
      CommandRequest{},
      [&](StatusOr<ReplyResult> r) {
        called.set_value({r.status(), MsSince(t0)});
      },
      300ms);
  ASSERT_EQ(future.wait_for(5s), std::future_status::ready);
  const StatusOr<ReplyResult> r = future.get();
  const double waited = MsSince(t0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable) << r.status().ToString();
  EXPECT_NE(r.status().message().find("LIST not sent"), std::string::npos);
  EXPECT_GE(waited, 290);
  EXPECT_LT(waited, 2000);
  std::future<std::pair<Status, double>> cb = called.get_future();
  ASSERT_EQ(cb.wait_for(5s), std::future_status::ready);
  const auto [status, ms] = cb.get();
  EXPECT_EQ(status.code(), StatusCode::kUnavailable);
  EXPECT_GE(ms, 290);
  EXPECT_LT(ms, 2000);

  // A Client destroyed with calls under way: each completes once, CANCELLED.
  std::future<StatusOr<ReplyResult>> cut = lonely->CallAsync(CommandRequest{}, 60s);
  std::atomic<int> cut_calls{0};
  Status cut_status;
  lonely->CallAsync(
      CommandRequest{},
      [&](StatusOr<ReplyResult> res) {
        ++cut_calls;
        cut_status = res.status();
      },
      60s);
  const auto t1 = Clock::now();
  lonely.reset();
  EXPECT_LT(MsSince(t1), 5000);
  ASSERT_EQ(cut.wait_for(0s), std::future_status::ready);
  EXPECT_EQ(cut.get().status().code(), StatusCode::kCancelled);
  EXPECT_EQ(cut_calls.load(), 1) << "the destructor runs every CallAsync callback";
  EXPECT_EQ(cut_status.code(), StatusCode::kCancelled);
}

// ---------------------------------------------------------------------------------------------
// ClientOptions::default_timeout

TEST_F(ClientServerTest, DefaultTimeoutIsUsedWhenATimeoutIsLeftOut) {
  ClientOptions o;
  o.server_id = "nobody" + std::to_string(getpid());
  o.default_timeout = 400ms;
  std::unique_ptr<Client> lonely = MakeClient("cs-default", o);
  auto timed = [](auto&& call) {
    const auto t0 = Clock::now();
    const Status s = call();
    return std::make_pair(s, MsSince(t0));
  };
  // Left out (kOptionsTimeout): 400 ms, not the library's 5 s.
  auto [listed, list_ms] = timed([&] { return CallStatus(lonely->List()); });
  EXPECT_EQ(listed.code(), StatusCode::kUnavailable);
  EXPECT_NE(listed.message().find("within 400 ms"), std::string::npos) << listed.message();
  EXPECT_GE(list_ms, 390);
  EXPECT_LT(list_ms, 3000);
  auto [waited, wait_ms] = timed([&] { return lonely->WaitForServer(); });
  EXPECT_EQ(waited.code(), StatusCode::kUnavailable);
  EXPECT_NE(waited.message().find("within 400 ms"), std::string::npos) << waited.message();
  EXPECT_GE(wait_ms, 390);
  auto [async, async_ms] =
      timed([&] { return CallStatus(lonely->CallAsync(CommandRequest{}).get()); });
  EXPECT_NE(async.message().find("within 400 ms"), std::string::npos) << async.message();
  EXPECT_GE(async_ms, 390);
  // Given: that one.
  auto [given, given_ms] = timed([&] { return CallStatus(lonely->List(150ms)); });
  EXPECT_NE(given.message().find("within 150 ms"), std::string::npos) << given.message();
  EXPECT_LT(given_ms, 390);

  // Against the real server: a command longer than the default ends with DEADLINE_EXCEEDED
  // after the default.
  ClientOptions impatient;
  impatient.server_id = id_;
  impatient.default_timeout = 60ms;
  lonely.reset();
  std::unique_ptr<Client> quick = MakeClient("cs-quick", impatient);
  ASSERT_TRUE(quick->WaitForServer(20s).ok());
  Must(quick->Create(Lockstep("deep", "sm2"), 10s));
  auto [ground, ground_ms] = timed([&] { return CallStatus(quick->RunUntilAltitude("deep", 0)); });
  EXPECT_EQ(ground.code(), StatusCode::kDeadlineExceeded) << ground.ToString();
  EXPECT_NE(ground.message().find("within 60 ms"), std::string::npos) << ground.message();
  EXPECT_GE(ground_ms, 55);
  EXPECT_LT(ground_ms, 1500);
}

// ---------------------------------------------------------------------------------------------
// Typed setters

TEST_F(ClientServerTest, TypedSettersChangeTheSession) {
  Must(client_->Create(Lockstep("set")));
  StatusOr<Subscription> info = client_->Subscribe(Key("set", "info"), PullStreams::Info());
  ASSERT_TRUE(info.ok());

  Must(client_->SetTimeScale("set", 2.5));
  ReplyResult got = Must(client_->GetSession("set"));
  ASSERT_EQ(got.sessions.size(), 1u);
  EXPECT_DOUBLE_EQ(got.sessions[0].time_scale, 2.5);
  EXPECT_TRUE(Eventually(
      [&] {
        auto s = info->infos().Latest(Key("set", "info"));
        return s && s->time_scale == 2.5;
      },
      5s))
      << "the catalog entry streams the new scale";

  // The stream rate: one simulated second streams 50 samples at the default, 20 after.
  std::uint64_t before = Must(client_->GetSession("set")).result_state->seq;
  std::uint64_t after = Must(client_->StepFor("set", 1.0)).result_state->seq;
  EXPECT_EQ(after - before, 50u);
  Must(client_->SetStreamRate("set", 20));
  got = Must(client_->GetSession("set"));
  EXPECT_DOUBLE_EQ(got.sessions[0].stream_rate_hz, 20);
  before = got.result_state->seq;
  after = Must(client_->StepFor("set", 1.0)).result_state->seq;
  EXPECT_EQ(after - before, 20u);

  // The wind: two sessions of the same mission, one with 20 m/s from the south (blowing north).
  // Drag pulls the vehicle towards the air's velocity: it gains ground speed north, less than
  // the wind's, and none east.
  Must(client_->Create(Lockstep("calm")));
  Must(client_->SetWind("set", 20, 0));
  const ReplyResult windy = Must(client_->StepFor("set", 10.0));
  Must(client_->StepFor("calm", 12.0));  // "set" is 2 s further on: compare at equal time
  const ReplyResult calm = Must(client_->GetSession("calm"));
  ASSERT_DOUBLE_EQ(windy.result_state->sim_time_s, calm.result_state->sim_time_s);
  const double dv_north = windy.result_state->v_north_m_s - calm.result_state->v_north_m_s;
  EXPECT_GT(dv_north, 1.0);
  EXPECT_LT(dv_north, 20.0);
  EXPECT_GT(windy.result_state->north_m, calm.result_state->north_m);
  EXPECT_NEAR(windy.result_state->v_east_m_s, calm.result_state->v_east_m_s, 1e-6);
}

TEST_F(ClientServerTest, TypedSettersRefuseWhatNoServerAcceptsAndLeaveTheRangesToTheServer) {
  Must(client_->Create(Lockstep("bad")));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::uint64_t replies = client_->stats().replies_received;
  auto refused = [&](const StatusOr<ReplyResult>& r, const char* what) {
    ASSERT_FALSE(r.ok()) << what << ": sent and answered";
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << what;
    EXPECT_EQ(CallStatus(r).code(), StatusCode::kInvalidArgument) << what;
  };
  for (double scale : {0.0, -1.0, nan, inf}) {
    refused(client_->SetTimeScale("bad", scale), "time scale");
  }
  for (double rate : {0.0, -5.0, nan, inf}) {
    refused(client_->SetStreamRate("bad", rate), "stream rate");
  }
  refused(client_->SetWind("bad", nan, 0), "wind NaN");
  refused(client_->SetWind("bad", 0, inf), "wind inf");
  refused(client_->SetWind("bad", 1e300, 0), "wind 1e300");
  refused(client_->SetWind("bad", 110, 110), "wind 155.6 m/s");
  EXPECT_NE(client_->SetWind("bad", 1e300, 0).status().message().find("150 m/s"),
            std::string::npos);
  EXPECT_EQ(client_->stats().replies_received, replies) << "a refused value was sent";

  // Outside the server's limits (this server's are the defaults) the server refuses, naming
  // its range: the client does not assume another server's limits.
  for (const auto& [reply, range] : {std::pair{client_->SetTimeScale("bad", 0.05), "0.1"},
                                     std::pair{client_->SetTimeScale("bad", 100.5), "100"},
                                     std::pair{client_->SetStreamRate("bad", 1000.5), "1000"}}) {
    ASSERT_TRUE(reply.ok()) << reply.status().ToString();
    EXPECT_EQ(reply->code, StatusCode::kInvalidArgument) << reply->message;
    EXPECT_NE(reply->message.find(range), std::string::npos) << reply->message;
  }
  EXPECT_EQ(client_->stats().replies_received, replies + 3);

  // The bounds themselves: the client and the server agree that they are allowed (the wind
  // needs a running session).
  Must(client_->Step("bad", 1));
  Must(client_->SetTimeScale("bad", 0.1));
  Must(client_->SetTimeScale("bad", 100));
  Must(client_->SetStreamRate("bad", 1000));
  Must(client_->SetWind("bad", 0, 150));
  Must(client_->SetWind("bad", 90, -120));
  const ReplyResult got = Must(client_->GetSession("bad"));
  EXPECT_EQ(got.sessions[0].status, SessionStatus::kRunning) << got.sessions[0].fault_reason;
  EXPECT_DOUBLE_EQ(got.sessions[0].time_scale, 100);
  EXPECT_DOUBLE_EQ(got.sessions[0].stream_rate_hz, 1000);
}

}  // namespace
}  // namespace parasim::client
