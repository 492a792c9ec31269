#include "session/session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mission/mission_loader.h"
#include "session/campaign_session.h"

namespace parasim::session {
namespace {

constexpr int64_t kSecond = 1000000000;

struct RecordingSink : SessionSink {
  struct State {
    sim::Sample sample;
    uint64_t seq;
    int64_t wall;
  };
  std::vector<State> states;
  std::vector<SessionEvent> events;
  int infos = 0;
  long samples = 0;
  void OnState(const Session&, const sim::Sample& s, uint64_t seq, int64_t wall) override {
    states.push_back({s, seq, wall});
  }
  void OnEvent(const Session&, const SessionEvent& e, int64_t) override { events.push_back(e); }
  void OnInfo(const Session&, int64_t) override { ++infos; }
  void OnSample(const Session&, const sim::Sample&) override { ++samples; }
};

std::shared_ptr<const mission::Mission> Ard() {
  static const auto mission = std::make_shared<const mission::Mission>(
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml"));
  return mission;
}

std::unique_ptr<Session> Make(ClockMode mode, RecordingSink* sink, double scale = 1.0,
                              double rate = 50.0) {
  SessionSettings settings;
  settings.clock_mode = mode;
  settings.time_scale = scale;
  settings.stream_rate_hz = rate;
  StatusOr<std::unique_ptr<Session>> s = Session::Create("s1", Ard(), settings, {}, sink, 0);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return std::move(s).value();
}

TEST(SessionTest, RealTimeFollowsTheWallClockTimesTheScale) {
  RecordingSink sink;
  auto s = Make(ClockMode::kRealTime, &sink, 2.0, 50.0);
  ASSERT_TRUE(s->Start(10 * kSecond).ok());
  for (int64_t ms = 0; ms <= 1500; ms += 20) s->Tick(10 * kSecond + ms * 1000000);
  // 1.5 s of wall time at 2x: 3 s simulated (to the output interval of 10 ms).
  EXPECT_NEAR(s->current().time_s, 3.0, 0.0100001);
  // The stream ran at 50 Hz of simulated time: samples 20 ms apart.
  ASSERT_GT(sink.states.size(), 100u);
  for (size_t i = 2; i < sink.states.size(); ++i) {
    EXPECT_NEAR(sink.states[i].sample.time_s - sink.states[i - 1].sample.time_s, 0.02, 1e-9);
    EXPECT_EQ(sink.states[i].seq, sink.states[i - 1].seq + 1);
  }
  EXPECT_EQ(sink.samples, 301);  // full rate for the recording: every 10 ms
  // The next tick is due when the next stream sample is.
  const std::optional<int64_t> due = s->NextDue();
  ASSERT_TRUE(due.has_value());
  EXPECT_NEAR(static_cast<double>(*due - 10 * kSecond) * 1e-9, (3.02) / 2.0, 1e-6);
}

TEST(SessionTest, APhaseDelaysARealTimeClockByThatShareOfOneStreamPeriod) {
  // 50 Hz at 2x: a stream period is 10 ms of wall time; phase 0.3 starts the clock 3 ms later.
  RecordingSink sink_a, sink_b;
  auto a = Make(ClockMode::kRealTime, &sink_a, 2.0, 50.0);
  auto b = Make(ClockMode::kRealTime, &sink_b, 2.0, 50.0);
  ASSERT_TRUE(a->Start(10 * kSecond).ok());
  ASSERT_TRUE(b->Start(10 * kSecond, 0.3).ok());
  ASSERT_TRUE(a->NextDue().has_value() && b->NextDue().has_value());
  EXPECT_EQ(*b->NextDue() - *a->NextDue(), 3000000);
  // The same trajectory, 3 ms later: after 1 s of ticks b is one 10 ms sample behind at most.
  for (int64_t ms = 0; ms <= 1000; ++ms) {
    a->Tick(10 * kSecond + ms * 1000000);
    b->Tick(10 * kSecond + ms * 1000000);
  }
  EXPECT_NEAR(a->current().time_s, 2.0, 0.0100001);
  EXPECT_NEAR(b->current().time_s, a->current().time_s - 0.01, 0.0100001);
  // A pause and a resume with a phase re-anchor the clock the same way.
  ASSERT_TRUE(b->Pause(20 * kSecond).ok());
  ASSERT_TRUE(b->Resume(30 * kSecond, 0.5).ok());
  ASSERT_TRUE(b->NextDue().has_value());
  EXPECT_GE(*b->NextDue(), 30 * kSecond + 5000000);
  // Lockstep sessions have no clock to shift.
  RecordingSink sink_c;
  auto c = Make(ClockMode::kLockstep, &sink_c);
  ASSERT_TRUE(c->Start(0, 0.5).ok());
  EXPECT_FALSE(c->NextDue().has_value());
}

TEST(SessionTest, PauseFreezesSimulatedTimeAndResumeContinuesExactly) {
  RecordingSink sink;
  auto s = Make(ClockMode::kRealTime, &sink);
  ASSERT_TRUE(s->Start(0).ok());
  for (int64_t ms = 0; ms <= 1000; ms += 10) s->Tick(ms * 1000000);
  ASSERT_TRUE(s->Pause(int64_t{1000} * 1000000).ok());
  const double frozen = s->current().time_s;
  const size_t published = sink.states.size();
  for (int64_t ms = 1000; ms <= 5000; ms += 10) EXPECT_FALSE(s->Tick(ms * 1000000).has_value());
  EXPECT_EQ(s->current().time_s, frozen);
  EXPECT_EQ(sink.states.size(), published);
  EXPECT_FALSE(s->NextDue().has_value());
  ASSERT_TRUE(s->Resume(int64_t{5000} * 1000000).ok());
  for (int64_t ms = 5000; ms <= 6000; ms += 10) s->Tick(ms * 1000000);
  // 1 s before the pause + 1 s after it, the 4 s of pause not counted.
  EXPECT_NEAR(s->current().time_s, 2.0, 0.0100001);
  // And the trajectory is the one of an uninterrupted run.
  RecordingSink other_sink;
  auto other = Make(ClockMode::kRealTime, &other_sink);
  ASSERT_TRUE(other->Start(0).ok());
  for (int64_t ms = 0; ms <= 2000; ms += 10) other->Tick(ms * 1000000);
  ASSERT_EQ(other->current().time_s, s->current().time_s);
  EXPECT_EQ(other->current().altitude_m, s->current().altitude_m);
  EXPECT_EQ(other->current().q_deg_s, s->current().q_deg_s);
}

TEST(SessionTest, LockstepAdvancesOnlyOnStepsAndIsDeterministic) {
  RecordingSink sink_a, sink_b;
  auto a = Make(ClockMode::kLockstep, &sink_a);
  auto b = Make(ClockMode::kLockstep, &sink_b);
  ASSERT_TRUE(a->Start(0).ok());
  EXPECT_FALSE(a->Tick(100 * kSecond).has_value());
  EXPECT_EQ(a->current().time_s, 0.0);
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(a->Step(7, 0, int64_t{i}).ok());
    ASSERT_TRUE(b->Step(7, 0, 1000 + i * 17).ok());  // other wall times: no effect
    // The stream's latest sample is exactly the state after the step.
    EXPECT_EQ(sink_a.states.back().sample.time_s, a->current().time_s);
    EXPECT_EQ(sink_a.states.back().sample.altitude_m, a->current().altitude_m);
  }
  // At 3.5 s the drogue is in its first stage: a commanded disreef, the same in both.
  ASSERT_TRUE(a->Disreef("drogue", 0).ok());
  ASSERT_TRUE(b->Disreef("drogue", 0).ok());
  ASSERT_TRUE(a->Step(0, 2.5, 0).ok());
  ASSERT_TRUE(b->Step(250, 0, 0).ok());
  EXPECT_NEAR(a->current().time_s, 50 * 7 * 0.01 + 2.5, 1e-9);
  EXPECT_EQ(a->current().time_s, b->current().time_s);
  EXPECT_EQ(a->current().altitude_m, b->current().altitude_m);
  EXPECT_EQ(a->current().airspeed_m_s, b->current().airspeed_m_s);
  EXPECT_EQ(a->current().parachutes[0].riser_force_N, b->current().parachutes[0].riser_force_N);
  EXPECT_EQ(a->current().e1, b->current().e1);
}

const SessionEvent* FindEvent(const RecordingSink& sink, const std::string& name) {
  for (const SessionEvent& e : sink.events) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

TEST(SessionTest, DeployOpensTheParachuteAtTheCommandedTime) {
  RecordingSink sink;
  auto s = Make(ClockMode::kLockstep, &sink);
  ASSERT_TRUE(s->Step(100, 0, 0).ok());  // t = 1 s, before the timeline's drogue snatch at 3.34
  ASSERT_NEAR(s->current().time_s, 1.0, 1e-9);
  EXPECT_EQ(s->current().parachutes[0].drag_area_m2, 0.0);
  ASSERT_TRUE(s->Deploy("drogue", 0).ok());
  // What the reply carries and the stream's latest: the state right after the command.
  EXPECT_EQ(s->current().parachutes[0].status, physics::CanopyStatus::kInflating);
  EXPECT_EQ(s->current().parachutes[0].stage, 1);
  EXPECT_EQ(sink.states.back().sample.parachutes[0].status, physics::CanopyStatus::kInflating);
  EXPECT_DOUBLE_EQ(sink.states.back().sample.time_s, 1.0);
  const SessionEvent* command = FindEvent(sink, "command_deploy");
  ASSERT_NE(command, nullptr);
  EXPECT_EQ(command->kind, EventKind::kCommandApplied);
  EXPECT_EQ(command->parachute_name, "drogue");
  EXPECT_DOUBLE_EQ(command->sim_time_s, 1.0);
  const SessionEvent* deployed = FindEvent(sink, "drogue.deployed");
  ASSERT_NE(deployed, nullptr);
  EXPECT_EQ(deployed->kind, EventKind::kParachuteDeployed);
  EXPECT_EQ(deployed->parachute_name, "drogue");
  ASSERT_TRUE(s->Step(10, 0, 0).ok());
  EXPECT_GT(s->current().parachutes[0].drag_area_m2, 0.0);
  EXPECT_EQ(s->current().parachutes[0].status, physics::CanopyStatus::kInflating);
  // The command takes precedence over the timeline: its own snatch at 3.34 s is skipped, and
  // the session runs on (it used to fault here).
  ASSERT_TRUE(s->Step(300, 0, 0).ok());
  EXPECT_EQ(s->status(), SessionStatus::kRunning);
  const SessionEvent* snatch = FindEvent(sink, "drogue_snatch");
  ASSERT_NE(snatch, nullptr);
  EXPECT_EQ(snatch->kind, EventKind::kTimelineEvent);
  EXPECT_NE(snatch->message.find("skipped: drogue was already deployed by command at t = 1 s"),
            std::string::npos)
      << snatch->message;
}

// The first column of the kinds table under "## Events" in docs/protocol.md, in its order.
std::vector<std::string> DocumentedEventKinds() {
  std::ifstream in(std::string(PARASIM_SOURCE_DIR) + "/docs/protocol.md");
  EXPECT_TRUE(in) << "cannot read docs/protocol.md";
  std::vector<std::string> kinds;
  std::string line;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Events";
    if (!in_section || line.rfind("| ", 0) != 0) continue;
    const std::string cell = line.substr(2, line.find(" |", 2) - 2);
    if (cell == "kind" ||
        cell.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ_") != std::string::npos) {
      continue;  // the header
    }
    kinds.push_back(cell);
  }
  return kinds;
}

TEST(SessionTest, EveryEventKindOfTheProtocolIsProducedByARealRun) {
  // The ARD mission with a SET and an early DEPLOY of the main, run to the ground; a copy whose
  // timeline releases a stowed parachute, which faults its session; and a copy whose drogue
  // hangs on a riser as soft as a rubber band, stretched far beyond the plausible 50 % at its
  // snatch: an anomaly.
  RecordingSink sink;
  auto s = Make(ClockMode::kLockstep, &sink);
  ASSERT_TRUE(s->Step(50, 0, 0).ok());
  ASSERT_TRUE(s->Set("time_scale", "2", 0).ok());
  ASSERT_TRUE(s->Deploy("main", 0).ok());
  UntilCondition until;
  until.kind = UntilCondition::Kind::kAltitude;
  until.value = -1e9;  // the end of the run
  ASSERT_TRUE(s->RunUntil(until, 0).ok());
  EXPECT_EQ(s->status(), SessionStatus::kFinished);

  mission::Mission faulty = *Ard();
  mission::Event bad;
  bad.name = "release_too_soon";
  bad.trigger.kind = mission::TriggerKind::kTime;
  bad.trigger.time_s = 1.0;
  bad.actions = {mission::Action{mission::ActionKind::kRelease, "main", 1, {}}};
  faulty.events.push_back(bad);
  RecordingSink faulty_sink;
  StatusOr<std::unique_ptr<Session>> f =
      Session::Create("s2", std::make_shared<const mission::Mission>(faulty),
                      SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, {}, &faulty_sink, 0);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ((*f)->Step(200, 0, 0).code(), StatusCode::kSessionFaulted);
  EXPECT_EQ((*f)->status(), SessionStatus::kFaulted);

  mission::Mission soft = *Ard();
  soft.parachutes[0].suspension.riser_stiffness_N_m = 200;  // ARD's drogue: 1e5 N/m
  RecordingSink soft_sink;
  StatusOr<std::unique_ptr<Session>> a =
      Session::Create("s3", std::make_shared<const mission::Mission>(soft),
                      SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, {}, &soft_sink, 0);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  UntilCondition anomaly;
  anomaly.kind = UntilCondition::Kind::kEvent;
  anomaly.event = "anomaly";
  ASSERT_TRUE((*a)->RunUntil(anomaly, 0).ok());
  const SessionEvent* stretched = FindEvent(soft_sink, "anomaly");
  ASSERT_NE(stretched, nullptr);
  EXPECT_EQ(stretched->kind, EventKind::kAnomaly);
  EXPECT_EQ(stretched->parachute_name, "drogue");
  EXPECT_NE(stretched->message.find("drogue riser stretched to"), std::string::npos)
      << stretched->message;

  // A lockstep session whose controller stops stepping: its watchdog reports it.
  RecordingSink watched_sink;
  SessionLimits watched;
  watched.lockstep_watchdog_s = 0.1;
  StatusOr<std::unique_ptr<Session>> w =
      Session::Create("s4", Ard(), SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, watched,
                      &watched_sink, 0);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  ASSERT_TRUE((*w)->Step(1, 0, 0).ok());
  (*w)->Tick(kSecond);

  // A campaign session's run (session/campaign_session.h): its RUN_FINISHED.
  const std::string missions = PARASIM_SOURCE_DIR "/config/missions";
  StatusOr<std::unique_ptr<CampaignSession>> mc =
      CampaignSession::Create("s5",
                              "mission: ballistic.yaml\nruns: 1\nseed: 1\ndispersions:\n"
                              "  - {path: vehicle.mass.mass_kg, normal: {sigma: 1}}\n",
                              "c.yaml", missions, mission::FileAccess{{missions}}, "", 5);
  ASSERT_TRUE(mc.ok()) << mc.status().ToString();
  ASSERT_TRUE((*mc)->Start(std::chrono::steady_clock::now()).ok());
  std::vector<campaign::RunOutcome> outcomes;
  while ((*mc)->wants_slice()) {
    ASSERT_TRUE(
        (*mc)
            ->Continue(std::chrono::steady_clock::now() + std::chrono::seconds(1), &outcomes)
            .ok());
  }
  ASSERT_EQ(outcomes.size(), 1u);

  std::vector<SessionEvent> events = sink.events;
  events.push_back((*mc)->RunFinishedEvent(outcomes[0]));
  events.insert(events.end(), watched_sink.events.begin(), watched_sink.events.end());
  events.insert(events.end(), faulty_sink.events.begin(), faulty_sink.events.end());
  events.insert(events.end(), soft_sink.events.begin(), soft_sink.events.end());
  // Every enumerator of the protocol's EventKind table (which protocol_test checks against
  // idl/parasim.idl), and the docs' table of event kinds lists exactly those: a kind added to the
  // IDL and never produced, or promised by the docs and not in the IDL, fails here.
  std::vector<EventKind> all;
  for (size_t i = 0; i < protocol::kCount<EventKind>; ++i) {
    all.push_back(static_cast<EventKind>(i));
  }
  std::vector<std::string> table_names, doc_names = DocumentedEventKinds();
  for (EventKind kind : all) table_names.push_back(protocol::IdlName(kind));
  EXPECT_EQ(doc_names, table_names);
  const std::vector<std::string> parachutes = s->parachute_names();
  for (EventKind kind : all) {
    int count = 0;
    for (const SessionEvent& e : events) {
      if (e.kind != kind) continue;
      ++count;
      const bool about_a_parachute =
          kind != EventKind::kTimelineEvent && kind != EventKind::kTouchdown &&
          kind != EventKind::kSessionStatusChanged && kind != EventKind::kSessionFault &&
          kind != EventKind::kCommandApplied && kind != EventKind::kLockstepWatchdog &&
          kind != EventKind::kRunFinished;
      if (about_a_parachute) {
        EXPECT_NE(std::find(parachutes.begin(), parachutes.end(), e.parachute_name),
                  parachutes.end())
            << e.name << ": '" << e.parachute_name << "'";
      }
    }
    EXPECT_GT(count, 0) << "no event of kind " << protocol::IdlName(kind);
  }
  // Both parachutes went through their inflations: one peak load per stage each.
  int drogue_peaks = 0, main_peaks = 0;
  for (const SessionEvent& e : sink.events) {
    if (e.kind != EventKind::kPeakLoad) continue;
    drogue_peaks += e.parachute_name == "drogue";
    main_peaks += e.parachute_name == "main";
  }
  EXPECT_EQ(drogue_peaks, 2);
  EXPECT_EQ(main_peaks, 3);
  // The event sequence numbers count every event once.
  for (size_t i = 1; i < sink.events.size(); ++i) {
    EXPECT_EQ(sink.events[i].seq, sink.events[i - 1].seq + 1);
  }
}

TEST(SessionTest, CommandsInTheWrongStatusOrWithBadValuesSayWhy) {
  RecordingSink sink;
  auto s = Make(ClockMode::kRealTime, &sink);
  EXPECT_EQ(s->Pause(0).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(s->Resume(0).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(s->Step(1, 0, 0).code(), StatusCode::kFailedPrecondition);  // real time, not paused
  ASSERT_TRUE(s->Start(0).ok());
  EXPECT_EQ(s->Start(0).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(s->Deploy("nothing", 0).code(), StatusCode::kNotFound);
  EXPECT_EQ(s->Set("time_scale", "500", 0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s->Set("time_scale", "fast", 0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s->Set("colour", "red", 0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s->Set("stream_rate_hz", "5000", 0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s->Set("wind", "3", 0).code(), StatusCode::kInvalidArgument);
  // An absurd wind is refused, not left to fault the solver; the session runs on.
  const Status absurd = s->Set("wind", "1e300,0", 0);
  EXPECT_EQ(absurd.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(absurd.message().find("allowed: a speed of 0 to 150 m/s"), std::string::npos)
      << absurd.message();
  EXPECT_EQ(s->Set("wind", "130,-80", 0).code(), StatusCode::kInvalidArgument);  // 152.6 m/s
  EXPECT_TRUE(s->Set("wind", "100,-80", 0).ok());
  EXPECT_EQ(s->status(), SessionStatus::kRunning);
  ASSERT_TRUE(s->Pause(0).ok());
  EXPECT_TRUE(s->Step(1, 0, 0).ok());  // a paused session may be stepped
  EXPECT_EQ(s->Step(0, 0, 0).code(), StatusCode::kInvalidArgument);
  SessionSettings bad;
  bad.time_scale = 0.01;
  EXPECT_EQ(Session::Create("x", Ard(), bad, {}, &sink, 0).status().code(),
            StatusCode::kInvalidArgument);
  bad = {};
  bad.model = "sm7";
  EXPECT_EQ(Session::Create("x", Ard(), bad, {}, &sink, 0).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(SessionTest, Sm2SessionIsCreatedAndSteppedAndAnUnknownModelIsRefused) {
  RecordingSink sink;
  SessionSettings settings;
  settings.clock_mode = ClockMode::kLockstep;
  settings.model = "sm2";
  StatusOr<std::unique_ptr<Session>> created =
      Session::Create("sm2", Ard(), settings, {}, &sink, 0);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  std::unique_ptr<Session> s = std::move(created).value();
  EXPECT_EQ(s->model_kind(), sim::ModelKind::kSm2);
  for (int i = 1; i <= 3; ++i) {
    ASSERT_TRUE(s->Step(10, 0, 0).ok());
    EXPECT_NEAR(s->current().time_s, i * 0.1, 1e-9);
  }
  // Past the timeline's drogue snatch at 3.34 s: the canopy is a body of its own.
  ASSERT_TRUE(s->Step(0, 4.0, 0).ok());
  EXPECT_NEAR(s->current().time_s, 4.3, 1e-9);
  ASSERT_FALSE(s->current().parachutes.empty());
  const sim::ParachuteSample& drogue = s->current().parachutes[0];
  EXPECT_NE(drogue.status, physics::CanopyStatus::kStowed);
  EXPECT_TRUE(drogue.has_canopy_attitude);
  EXPECT_TRUE(std::isfinite(drogue.canopy_alpha_deg));
  EXPECT_EQ(s->status(), SessionStatus::kRunning);  // lockstep: running between steps

  settings.model = "sm3";
  const Status refused = Session::Create("sm3", Ard(), settings, {}, &sink, 0).status();
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("'sm3'"), std::string::npos) << refused.message();
  EXPECT_NE(refused.message().find("allowed: sm1, sm2"), std::string::npos) << refused.message();

  // A mission without the canopy tables SM2 needs: refused as bad input, naming the field.
  auto bare = std::make_shared<mission::Mission>(*Ard());
  for (mission::Parachute& p : bare->parachutes) p.sm2 = {};
  settings.model = "sm2";
  const Status no_table = Session::Create("bare", bare, settings, {}, &sink, 0).status();
  EXPECT_EQ(no_table.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_table.message().find("sm2.aero_table"), std::string::npos) << no_table.message();
  settings.model = "sm1";  // SM1 does not need them
  EXPECT_TRUE(Session::Create("bare1", bare, settings, {}, &sink, 0).ok());
}

// A RUN_UNTIL past its first slice is bulk work: its state stream is thinned to the server's
// maximum stream rate in wall time, each slice ending on its last state; seq has no gaps, and
// the recording still gets every sample. A STEP in as many slices streams every state due.
TEST(SessionTest, ARunUntilPastItsFirstSliceStreamsAtMostTheMaximumRateInWallTime) {
  const auto run_in_slices = [](bool run_until, RecordingSink* sink, int* slices) {
    SessionSettings settings;
    settings.clock_mode = ClockMode::kLockstep;
    settings.stream_rate_hz = 50;  // every other 100 Hz sample is due on the stream
    SessionLimits limits;
    limits.max_stream_rate_hz = 1000;
    StatusOr<std::unique_ptr<Session>> made =
        Session::Create("s1", Ard(), settings, limits, sink, 0);
    ASSERT_TRUE(made.ok()) << made.status().ToString();
    Session& s = **made;
    UntilCondition until;
    until.kind = UntilCondition::Kind::kSimTime;
    until.value = 60.0;
    StatusOr<LongCommand> command = run_until ? s.BeginRunUntil(until, 0) : s.BeginStep(6000, 0, 0);
    ASSERT_TRUE(command.ok()) << command.status().ToString();
    LongCommand work = *command;
    *slices = 0;
    for (;;) {  // slices of about 0.2 ms: the deadline is read every 4 samples
      ++*slices;
      StatusOr<bool> done =
          s.Continue(work, std::chrono::steady_clock::now() + std::chrono::microseconds(200), 0);
      ASSERT_TRUE(done.ok()) << done.status().ToString();
      if (*done) break;
    }
    EXPECT_NEAR(s.current().time_s, 60.0, 1e-9);
  };
  RecordingSink thinned, stepped;
  int thinned_slices = 0, stepped_slices = 0;
  const auto start = std::chrono::steady_clock::now();
  run_in_slices(true, &thinned, &thinned_slices);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run_in_slices(false, &stepped, &stepped_slices);
  ASSERT_GT(thinned_slices, 20) << "the run must take many slices for the test to mean much";
  ASSERT_GT(stepped_slices, 20);

  // The STEP: every state due at 50 Hz of simulated time, 0.02 s apart, the initial one first.
  ASSERT_EQ(stepped.states.size(), 3001u);
  for (size_t i = 1; i < stepped.states.size(); ++i) {
    EXPECT_NEAR(stepped.states[i].sample.time_s - stepped.states[i - 1].sample.time_s, 0.02, 1e-9);
  }
  // The RUN_UNTIL: the first slice's states due as the STEP's, then at most one state per
  // millisecond of wall time besides each slice's last: far fewer than 3001.
  const size_t bound =
      static_cast<size_t>(wall_s * 1000) + 2 * static_cast<size_t>(thinned_slices) + 100;
  EXPECT_LE(thinned.states.size(), bound);
  EXPECT_LT(thinned.states.size(), stepped.states.size());
  EXPECT_NEAR(thinned.states.back().sample.time_s, 60.0, 1e-9);  // the reply's state, on the stream
  for (size_t i = 1; i < thinned.states.size(); ++i) {
    EXPECT_EQ(thinned.states[i].seq, thinned.states[i - 1].seq + 1) << "seq has no gaps";
    EXPECT_GT(thinned.states[i].sample.time_s, thinned.states[i - 1].sample.time_s);
  }
  // The recording: every 100 Hz sample in both, the initial one included.
  EXPECT_EQ(thinned.samples, 6001);
  EXPECT_EQ(stepped.samples, 6001);
}

TEST(SessionTest, SetChangesTheStreamRateAndTheWind) {
  RecordingSink sink;
  auto s = Make(ClockMode::kLockstep, &sink, 1.0, 10.0);
  ASSERT_TRUE(s->Step(0, 1.0, 0).ok());
  const size_t at_10hz = sink.states.size();
  ASSERT_TRUE(s->Set("stream_rate_hz", "200", 0).ok());
  ASSERT_TRUE(s->Step(0, 1.0, 0).ok());
  EXPECT_NEAR(static_cast<double>(sink.states.size() - at_10hz), 200, 2);
  ASSERT_TRUE(s->Set("wind", "0,20", 0).ok());
  ASSERT_TRUE(s->Step(0, 30.0, 0).ok());
  EXPECT_GT(s->current().v_east_m_s, 10.0);  // drifting east with the wind
}

TEST(SessionTest, PublishCurrentStreamsAStateThatTheStreamRateSkippedOnce) {
  RecordingSink sink;
  auto s = Make(ClockMode::kRealTime, &sink, 1.0, 10.0);  // samples every 10 ms, streamed 100 ms
  ASSERT_EQ(sink.states.size(), 1u);                      // the initial state
  ASSERT_TRUE(s->Start(0).ok());
  s->Tick(20 * 1000000);
  EXPECT_NEAR(s->current().time_s, 0.02, 1e-9);
  ASSERT_EQ(sink.states.size(), 1u) << "not due on the stream yet";
  s->PublishCurrent(20 * 1000000);
  ASSERT_EQ(sink.states.size(), 2u);
  EXPECT_EQ(sink.states.back().seq, 2u);
  EXPECT_EQ(sink.states.back().sample.time_s, s->current().time_s);
  EXPECT_EQ(s->state_seq(), 2u);
  s->PublishCurrent(21 * 1000000);
  EXPECT_EQ(sink.states.size(), 2u) << "the stream's latest already";
}

TEST(SessionTest, ResetStartsANewRunAndTheSequencesGoOn) {
  RecordingSink sink;
  auto s = Make(ClockMode::kLockstep, &sink);
  EXPECT_EQ(s->run_number(), 1u);
  ASSERT_TRUE(s->Step(50, 0, 0).ok());
  const uint64_t state_seq = s->state_seq();
  const size_t events = sink.events.size();
  ASSERT_GT(events, 0u);
  ASSERT_TRUE(s->Reset(0).ok());
  EXPECT_EQ(s->run_number(), 2u);
  EXPECT_EQ(sink.states.back().seq, state_seq + 1);  // the new run's initial state
  ASSERT_GT(sink.events.size(), events);
  EXPECT_EQ(sink.events[events - 1].run, 1u);
  EXPECT_EQ(sink.events[events].run, 2u);
  EXPECT_EQ(sink.events[events].seq, sink.events[events - 1].seq + 1);
  // With a shared issuer, the numbers come from it: two sessions never get the same one.
  RunNumbers runs(41);
  RecordingSink other_sink;
  StatusOr<std::unique_ptr<Session>> a =
      Session::Create("a", Ard(), SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, {},
                      &other_sink, 0, &runs);
  StatusOr<std::unique_ptr<Session>> b =
      Session::Create("b", Ard(), SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, {},
                      &other_sink, 0, &runs);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ((*a)->run_number(), 42u);
  EXPECT_EQ((*b)->run_number(), 43u);
  ASSERT_TRUE((*a)->Reset(0).ok());
  EXPECT_EQ((*a)->run_number(), 44u);
  EXPECT_EQ(runs.last_issued(), 44u);
}

TEST(SessionTest, ResetGoesBackToTheInitialState) {
  RecordingSink sink;
  auto s = Make(ClockMode::kLockstep, &sink);
  const sim::Sample initial = s->current();
  ASSERT_TRUE(s->Step(500, 0, 0).ok());
  ASSERT_TRUE(s->Reset(0).ok());
  EXPECT_EQ(s->status(), SessionStatus::kCreated);
  EXPECT_EQ(s->run_number(), 2u);
  EXPECT_EQ(s->current().time_s, 0.0);
  EXPECT_EQ(s->current().altitude_m, initial.altitude_m);
}

TEST(SessionTest, ARunEndsAtTheLimitOfOutputSamplesPerRunAndResetRunsAgain) {
  RecordingSink sink;
  SessionLimits limits;
  limits.max_run_samples = 30;
  // 100 Hz samples (the mission's 0.01 s, finer than the 50 Hz stream): 30 samples are 0.3 s.
  StatusOr<std::unique_ptr<Session>> made = Session::Create(
      "s1", Ard(), SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, limits, &sink, 0);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  Session& s = **made;
  ASSERT_TRUE(s.Step(20, 0, 0).ok());
  EXPECT_EQ(s.status(), SessionStatus::kRunning);
  // Asked for 20 more, the run stops after the 10 it has left: the step ends there, without error.
  ASSERT_TRUE(s.Step(20, 0, 0).ok());
  EXPECT_EQ(s.status(), SessionStatus::kFinished);
  EXPECT_NEAR(s.current().time_s, 0.30, 1e-9);
  EXPECT_EQ(sink.samples, 1 + 30);  // the initial state and the 30 of the run
  const auto limit = std::find_if(sink.events.begin(), sink.events.end(),
                                  [](const SessionEvent& e) { return e.name == "run_limit"; });
  ASSERT_NE(limit, sink.events.end());
  EXPECT_NE(limit->message.find("30 output samples"), std::string::npos) << limit->message;
  EXPECT_NEAR(limit->sim_time_s, 0.30, 1e-9);
  EXPECT_EQ(sink.states.back().sample.time_s, s.current().time_s);  // streamed where it ended
  EXPECT_EQ(s.Step(1, 0, 0).code(), StatusCode::kFailedPrecondition);
  UntilCondition ground{UntilCondition::Kind::kAltitude, 0.0, ""};
  EXPECT_EQ(s.RunUntil(ground, 0).code(), StatusCode::kFailedPrecondition);
  // A new run has the whole limit again.
  ASSERT_TRUE(s.Reset(0).ok());
  ASSERT_TRUE(s.RunUntil(ground, 0).ok());
  EXPECT_EQ(s.status(), SessionStatus::kFinished);
  EXPECT_NEAR(s.current().time_s, 0.30, 1e-9);
}

// A stream rate so low that its period in wall nanoseconds exceeds int64_t (the protocol asks only
// for a rate > 0): the next sample is due never, not at once. Converting the period was
// undefined and gave INT64_MIN on x86, a session due since 1970 that the scheduler ticked
// without pause (found by the command fuzzer: tests/fuzz/corpus/command_fuzzer/regression-*).
TEST(SessionTest, APeriodBeyondTheClocksRangeIsDueNever) {
  for (const double rate_hz : {1e-300, 1e-10}) {
    RecordingSink sink;
    auto s = Make(ClockMode::kRealTime, &sink, /*scale=*/0.1, rate_hz);
    const int64_t now = 1700000000 * kSecond;
    ASSERT_TRUE(s->Start(now, /*phase=*/0.5).ok());
    const std::optional<int64_t> due = s->NextDue();
    ASSERT_TRUE(due.has_value());
    EXPECT_GT(*due, now) << rate_hz;
    if (rate_hz == 1e-300) {
      EXPECT_EQ(*due, std::numeric_limits<int64_t>::max());
    }
    // Nothing is due at any representable time before it, and a tick then advances nothing.
    EXPECT_EQ(s->Tick(now + 3600 * kSecond), due);
    EXPECT_EQ(s->current().time_s, 0.0);
  }
}

// ---- Hardware in the loop: sensors and pyro channels (docs/hil.md) -----------------------------

std::shared_ptr<const mission::Mission> ArdHil() {
  static const auto mission = std::make_shared<const mission::Mission>(
      mission::LoadMission(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard_hil.yaml"));
  return mission;
}

struct HilSink : RecordingSink {
  struct Reading {
    std::string sensor;
    SensorSample sample;
    sim::Sample truth;  // the session's current sample when the reading was made
  };
  std::vector<Reading> readings;
  const Session* session = nullptr;
  void OnSensor(const Session& s, const SensorSample& sample, int64_t) override {
    readings.push_back({sample.sensor->name, sample, s.current()});
  }
};

std::unique_ptr<Session> MakeHil(HilSink* sink) {
  SessionSettings settings;
  settings.clock_mode = ClockMode::kLockstep;
  StatusOr<std::unique_ptr<Session>> s = Session::Create("fc", ArdHil(), settings, {}, sink, 0);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return std::move(s).value();
}

TEST(SessionTest, SensorsSampleAtTheirOwnRatesStampedWithSimulatedTime) {
  HilSink sink;
  auto s = MakeHil(&sink);
  ASSERT_TRUE(s->Step(0, 1.0, 0).ok());
  std::vector<const HilSink::Reading*> imu, baro, gnss;
  for (const HilSink::Reading& r : sink.readings) {
    (r.sensor == "imu" ? imu : r.sensor == "baro" ? baro : gnss).push_back(&r);
  }
  // 0 to 1 s inclusive: 101 IMU samples (100 Hz), 51 baro (50 Hz), 11 GNSS (10 Hz).
  ASSERT_EQ(imu.size(), 101u);
  ASSERT_EQ(baro.size(), 51u);
  ASSERT_EQ(gnss.size(), 11u);
  for (size_t k = 0; k < imu.size(); ++k) {
    EXPECT_NEAR(imu[k]->sample.sim_time_s, 0.01 * static_cast<double>(k), 1e-9);
    EXPECT_EQ(imu[k]->sample.seq, k + 1);
    EXPECT_EQ(imu[k]->sample.run, s->run_number());
    // The reading is the specific force at the CG within the IMU's errors (bias 0.02, noise
    // 0.006 per sample, resolution 0.0048 m/s^2) and its lever arm (body rates of a few deg/s).
    const Eigen::Vector3d f = imu[k]->truth.specific_force_B_m_s2;
    EXPECT_NEAR((imu[k]->sample.imu.specific_force_S_m_s2 - f).norm(), 0, 0.1) << k;
    EXPECT_NEAR(f.norm(), imu[k]->truth.load_factor_g * 9.80665, 1e-9);
  }
  for (size_t k = 0; k < baro.size(); ++k) {
    EXPECT_NEAR(baro[k]->sample.sim_time_s, 0.02 * static_cast<double>(k), 1e-9);
    // The standard atmosphere is the mission's: the pressure altitude is the altitude but for
    // the lag (0.05 s at a descent of ~165 m/s: ~8 m high once it has built up), the noise
    // (2 Pa at 14 km, where 1 m is 2.3 Pa: 0.9 m) and the resolution.
    const double error = baro[k]->sample.barometer.pressure_altitude_m - baro[k]->truth.altitude_m;
    if (k == 0) {
      EXPECT_NEAR(error, 0, 4.0);  // the port starts in equilibrium
    } else if (k >= 10) {
      EXPECT_GT(error, 8.2 - 4.0) << k;
      EXPECT_LT(error, 8.2 + 4.0) << k;
    }
  }
  for (size_t k = 0; k < gnss.size(); ++k) {
    const double t = 0.1 * static_cast<double>(k);
    EXPECT_NEAR(gnss[k]->sample.sim_time_s, t, 1e-9);
    // 0.1 s latency: the fix of t is the truth of t - 0.1 (the first, at 0, is of 0).
    EXPECT_NEAR(gnss[k]->sample.gnss.fix_time_s, std::max(0.0, t - 0.1), 1e-9);
  }
}

// Every published state of a lockstep run of the ARD-HIL with the mortar fired between steps.
std::vector<sim::Sample> FlyWithMortarAt(int steps_before, int64_t wall_ns_of_fire,
                                         std::vector<SessionEvent>* events = nullptr) {
  HilSink sink;
  auto s = MakeHil(&sink);
  for (int k = 0; k < steps_before; ++k) EXPECT_TRUE(s->Step(0, 0.02, k * 1000).ok());
  EXPECT_TRUE(s->Fire("mortar", wall_ns_of_fire).ok());
  EXPECT_TRUE(s->Step(0, 5.0, wall_ns_of_fire + 7).ok());
  if (events) *events = sink.events;
  std::vector<sim::Sample> out;
  for (const RecordingSink::State& st : sink.states) out.push_back(st.sample);
  return out;
}

TEST(SessionTest, AFiredPyroActsAtTheStepBoundaryPlusItsDelayTheSameEveryTime) {
  std::vector<SessionEvent> events;
  const std::vector<sim::Sample> a = FlyWithMortarAt(5, 123, &events);
  // Fired at the boundary t = 0.1 s: an event then, the snatch 3.34 s later exactly.
  auto find = [&](const std::string& name) -> const SessionEvent* {
    for (const SessionEvent& e : events) {
      if (e.name == name) return &e;
    }
    ADD_FAILURE() << "no event " << name;
    return nullptr;
  };
  const SessionEvent* fired = find("pyro_mortar_fired");
  const SessionEvent* acted = find("pyro_mortar");
  const SessionEvent* deployed = find("drogue.deployed");
  ASSERT_TRUE(fired && acted && deployed);
  EXPECT_NEAR(fired->sim_time_s, 0.1, 1e-12);
  EXPECT_NEAR(acted->sim_time_s, 0.1 + 3.34, 1e-12);
  EXPECT_EQ(deployed->sim_time_s, acted->sim_time_s);
  EXPECT_EQ(acted->kind, EventKind::kCommandApplied);
  // The same commands at other wall times: the same trajectory, bit for bit.
  const std::vector<sim::Sample> b = FlyWithMortarAt(5, 987654321);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time_s, b[i].time_s);
    EXPECT_EQ(a[i].altitude_m, b[i].altitude_m);
    EXPECT_EQ(a[i].v_down_m_s, b[i].v_down_m_s);
    EXPECT_EQ(a[i].q_deg_s, b[i].q_deg_s);
    EXPECT_EQ(a[i].load_factor_g, b[i].load_factor_g);
  }
  // Fired one step later: another trajectory (the snatch 20 ms later).
  const std::vector<sim::Sample> c = FlyWithMortarAt(6, 123);
  ASSERT_FALSE(c.empty());
  EXPECT_NE(a.back().altitude_m, c.back().altitude_m);
}

TEST(SessionTest, FireNamesItsChannelAndAPyroIntoNothingIsRecordedNotAFault) {
  HilSink sink;
  auto s = MakeHil(&sink);
  const Status unknown = s->Fire("mortr", 0);
  EXPECT_EQ(unknown.code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.message().find("mortar, drogue_reefing_cutters"), std::string::npos)
      << unknown.message();
  // The main's cutters before the main is out: the cutter functions, nothing happens.
  ASSERT_TRUE(s->Fire("main_reefing_cutters_1", 0).ok());
  ASSERT_TRUE(s->Step(0, 0.1, 0).ok());
  EXPECT_EQ(s->status(), SessionStatus::kRunning);
  bool recorded = false;
  for (const SessionEvent& e : sink.events) {
    if (e.name == "pyro_main_reefing_cutters_1") {
      recorded = true;
      EXPECT_NE(e.message.find("no effect"), std::string::npos) << e.message;
      EXPECT_NEAR(e.sim_time_s, 0.01, 1e-12);
    }
  }
  EXPECT_TRUE(recorded);
}

// A checkpointing sink: the blobs of the periodic checkpoints (SessionLimits).
struct CheckpointSink : HilSink {
  std::vector<std::pair<double, std::string>> blobs;  // (sim time, blob)
  void OnCheckpoint(const Session& s, const std::string& blob, int64_t) override {
    blobs.emplace_back(s.current().time_s, blob);
  }
};

// What a flight after t_from must reproduce: every sensor reading (every field, bit for bit)
// and every published state (every field the recording writes, compared bit for bit).
void ExpectSameFlightAfter(double t_from, const HilSink& a, const HilSink& b) {
  auto readings_after = [&](const HilSink& sink) {
    std::vector<const HilSink::Reading*> out;
    for (const HilSink::Reading& r : sink.readings) {
      if (r.sample.sim_time_s > t_from + 1e-9) out.push_back(&r);
    }
    return out;
  };
  const auto ra = readings_after(a), rb = readings_after(b);
  ASSERT_EQ(ra.size(), rb.size());
  ASSERT_GT(ra.size(), 500u);
  for (size_t i = 0; i < ra.size(); ++i) {
    const SensorSample& x = ra[i]->sample;
    const SensorSample& y = rb[i]->sample;
    ASSERT_EQ(ra[i]->sensor, rb[i]->sensor) << i;
    ASSERT_EQ(x.sim_time_s, y.sim_time_s) << i;
    EXPECT_EQ(x.imu.specific_force_S_m_s2, y.imu.specific_force_S_m_s2)
        << ra[i]->sensor << " " << x.sim_time_s;
    EXPECT_EQ(x.imu.angular_rate_S_rad_s, y.imu.angular_rate_S_rad_s) << x.sim_time_s;
    EXPECT_EQ(x.imu.saturated, y.imu.saturated);
    EXPECT_EQ(x.barometer.pressure_Pa, y.barometer.pressure_Pa) << x.sim_time_s;
    EXPECT_EQ(x.barometer.pressure_altitude_m, y.barometer.pressure_altitude_m);
    EXPECT_EQ(x.gnss.fix_time_s, y.gnss.fix_time_s) << x.sim_time_s;
    EXPECT_EQ(x.gnss.north_m, y.gnss.north_m) << x.sim_time_s;
    EXPECT_EQ(x.gnss.east_m, y.gnss.east_m);
    EXPECT_EQ(x.gnss.altitude_m, y.gnss.altitude_m);
    EXPECT_EQ(x.gnss.v_E_m_s, y.gnss.v_E_m_s);
  }
  auto states_after = [&](const HilSink& sink) {
    std::vector<const sim::Sample*> out;
    for (const RecordingSink::State& st : sink.states) {
      if (st.sample.time_s > t_from + 1e-9) out.push_back(&st.sample);
    }
    return out;
  };
  const auto sa = states_after(a), sb = states_after(b);
  ASSERT_EQ(sa.size(), sb.size());
  for (size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa[i]->time_s, sb[i]->time_s) << i;
    EXPECT_EQ(sa[i]->altitude_m, sb[i]->altitude_m) << sa[i]->time_s;
    EXPECT_EQ(sa[i]->v_down_m_s, sb[i]->v_down_m_s);
    EXPECT_EQ(sa[i]->q_deg_s, sb[i]->q_deg_s);
    EXPECT_EQ(sa[i]->e1, sb[i]->e1);
    EXPECT_EQ(sa[i]->load_factor_g, sb[i]->load_factor_g);
    EXPECT_EQ(sa[i]->specific_force_B_m_s2, sb[i]->specific_force_B_m_s2);
    ASSERT_EQ(sa[i]->parachutes.size(), sb[i]->parachutes.size());
    for (size_t p = 0; p < sa[i]->parachutes.size(); ++p) {
      EXPECT_EQ(sa[i]->parachutes[p].riser_force_N, sb[i]->parachutes[p].riser_force_N);
      EXPECT_EQ(sa[i]->parachutes[p].stage, sb[i]->parachutes[p].stage);
    }
  }
  auto events_after = [&](const HilSink& sink) {
    std::vector<std::string> out;
    for (const SessionEvent& e : sink.events) {
      if (e.sim_time_s > t_from + 1e-9 && e.kind != EventKind::kSessionStatusChanged) {
        char t[40];
        std::snprintf(t, sizeof t, "%a", e.sim_time_s);
        out.push_back(e.name + " " + t + " " + e.message);
      }
    }
    return out;
  };
  EXPECT_EQ(events_after(a), events_after(b));
}

// The flight computer's program after the checkpoint at 1.0 s: the drogue's cutters fired at
// 3.0 s (the mortar's snatch, fired at 0.5 s, still in flight at the checkpoint, comes at 3.84 s).
void FlyOnTo12s(Session* s, int64_t wall_ns) {
  ASSERT_TRUE(s->Step(0, 2.0, wall_ns).ok());  // to 3.0 s
  ASSERT_TRUE(s->Fire("drogue_reefing_cutters", wall_ns + 1).ok());
  ASSERT_TRUE(s->Step(0, 9.0, wall_ns + 2).ok());  // to 12 s
}

TEST(SessionTest, ACheckpointWithSensorsAndAPyroInFlightRestoresToTheSameSensorsAndFlight) {
  // Run A: steps to 0.5 s, fires the mortar (3.34 s delay), steps to 1.0 s and checkpoints
  // with the mortar in flight, then flies on.
  HilSink a_sink;
  auto a = MakeHil(&a_sink);
  ASSERT_TRUE(a->Step(0, 0.5, 0).ok());
  ASSERT_TRUE(a->Fire("mortar", 1).ok());
  ASSERT_TRUE(a->Step(0, 0.5, 2).ok());
  std::string blob;
  ASSERT_TRUE(a->CheckpointNow(&blob, 3).ok());
  EXPECT_NE(blob.find("pending.name \"pyro_mortar\""), std::string::npos);
  EXPECT_NE(blob.find("hil.sensors 3"), std::string::npos);
  FlyOnTo12s(a.get(), 4);

  // Run B: restored from the blob, at other wall times, the same commands.
  HilSink b_sink;
  SessionSettings settings;
  settings.clock_mode = ClockMode::kLockstep;
  StatusOr<std::unique_ptr<Session>> b =
      Session::Restore("fc", ArdHil(), settings, {}, &b_sink, 777, nullptr, blob, 1);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ((*b)->current().time_s, 1.0);
  // No sensor sample is taken again at the checkpoint's time: run A took those.
  EXPECT_TRUE(b_sink.readings.empty());
  // The mortar fired in run A: firing it again is OK and changes nothing.
  const Status again = (*b)->Fire("mortar", 778);
  EXPECT_TRUE(again.ok());
  EXPECT_NE(again.message().find("already fired at t = 0.5 s"), std::string::npos)
      << again.message();
  FlyOnTo12s(b->get(), 1000 * kSecond);
  ExpectSameFlightAfter(1.0, a_sink, b_sink);
  // The mortar functioned once, after the checkpoint, where it was due.
  int snatches = 0;
  for (const SessionEvent& e : b_sink.events) {
    if (e.name == "pyro_mortar") {
      ++snatches;
      EXPECT_NEAR(e.sim_time_s, 0.5 + 3.34, 1e-12);
    }
  }
  EXPECT_EQ(snatches, 1);

  // Without the sensors' states the samples differ: the same blob with the IMU's stream
  // started again from its seed (its first word put back) is found by the same comparison.
  StatusOr<sim::SimulationState> decoded = sim::DecodeCheckpoint(blob);
  ASSERT_TRUE(decoded.ok());
  sim::SimulationState* state = &decoded.value();
  state->hil.sensors[0].imu.noise = physics::NormalGenerator(18);
  HilSink c_sink;
  auto c = std::move(Session::Restore("fc", ArdHil(), settings, {}, &c_sink, 0, nullptr,
                                      sim::EncodeCheckpoint(*state), 1))
               .value();
  ASSERT_TRUE(c->Step(0, 0.1, 0).ok());
  bool differs = false;
  for (size_t i = 0; i < c_sink.readings.size(); ++i) {
    const HilSink::Reading* r = nullptr;
    for (const HilSink::Reading& x : b_sink.readings) {
      if (x.sensor == c_sink.readings[i].sensor &&
          x.sample.sim_time_s == c_sink.readings[i].sample.sim_time_s) {
        r = &x;
      }
    }
    ASSERT_NE(r, nullptr);
    differs |=
        r->sample.imu.specific_force_S_m_s2 != c_sink.readings[i].sample.imu.specific_force_S_m_s2;
  }
  EXPECT_TRUE(differs);
}

// A checkpoint of the simulation alone (no session: no sensor or pyro state in it) cannot
// continue a HIL session's sensors: refused, naming what it holds and what the mission has.
TEST(SessionTest, ACheckpointWithoutTheSensorsStateIsRefusedForAMissionWithSensors) {
  sim::Simulation simulation(ArdHil());
  ASSERT_TRUE(simulation.Initialize().ok());
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(simulation.Advance().ok());
  std::string blob;
  ASSERT_TRUE(simulation.Checkpoint(&blob).ok());
  SessionSettings settings;
  settings.clock_mode = ClockMode::kLockstep;
  HilSink sink;
  StatusOr<std::unique_ptr<Session>> s =
      Session::Restore("fc", ArdHil(), settings, {}, &sink, 0, nullptr, blob, 1);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("it holds the state of 0 sensors and 0 pyro channels, "
                                      "mission 'ARD-HIL' has 3 and 8"),
            std::string::npos)
      << s.status().message();
}

TEST(SessionTest, PeriodicCheckpointsAreTakenWithAPyroInFlightAndRestoreExactly) {
  // Every 2 s of simulated time; the mortar fired at 1.0 s is in flight at the 2 s checkpoint
  // (it functions at 4.34 s).
  SessionSettings settings;
  settings.clock_mode = ClockMode::kLockstep;
  SessionLimits limits;
  limits.checkpoint_interval_s = 2;
  CheckpointSink a_sink;
  auto a = std::move(Session::Create("fc", ArdHil(), settings, limits, &a_sink, 0)).value();
  ASSERT_TRUE(a->Step(0, 1.0, 0).ok());
  ASSERT_TRUE(a->Fire("mortar", 0).ok());
  ASSERT_TRUE(a->Step(0, 2.0, 0).ok());  // to 3 s: the checkpoint of 2 s
  ASSERT_FALSE(a_sink.blobs.empty());
  EXPECT_EQ(a_sink.blobs.front().first, 2.0);
  const std::string blob = a_sink.blobs.front().second;
  ASSERT_TRUE(a->Step(0, 9.0, 0).ok());
  CheckpointSink b_sink;
  auto b =
      std::move(Session::Restore("fc", ArdHil(), settings, limits, &b_sink, 0, nullptr, blob, 1))
          .value();
  ASSERT_TRUE(b->Step(0, 10.0, 0).ok());  // 2 s to 12 s, as A from 3 s
  ExpectSameFlightAfter(2.0, a_sink, b_sink);
  // The same later checkpoints, byte for byte (the first of B is the blob it came from).
  ASSERT_EQ(b_sink.blobs.size(), a_sink.blobs.size());
  for (size_t i = 1; i < a_sink.blobs.size(); ++i) {
    EXPECT_EQ(a_sink.blobs[i].first, b_sink.blobs[i].first);
    EXPECT_TRUE(a_sink.blobs[i].second == b_sink.blobs[i].second) << a_sink.blobs[i].first;
  }
}

TEST(SessionTest, AFireOfAChannelAlreadyFiredIsOkAndFiresNothing) {
  HilSink sink;
  auto s = MakeHil(&sink);
  ASSERT_TRUE(s->Step(0, 0.2, 0).ok());
  ASSERT_TRUE(s->Fire("mortar", 0).ok());
  EXPECT_TRUE(s->Fire("mortar", 0).message().empty() == false);  // the retry of a lost reply
  ASSERT_TRUE(s->Step(0, 0.2, 0).ok());
  const Status late = s->Fire("mortar", 0);
  EXPECT_TRUE(late.ok());
  EXPECT_NE(late.message().find("'mortar' already fired at t = 0.2 s"), std::string::npos)
      << late.message();
  ASSERT_TRUE(s->Step(0, 4.0, 0).ok());
  int fired = 0, functioned = 0, deployed = 0;
  for (const SessionEvent& e : sink.events) {
    fired += e.name == "pyro_mortar_fired";
    functioned += e.name == "pyro_mortar";
    deployed += e.name == "drogue.deployed";
  }
  EXPECT_EQ(fired, 1);
  EXPECT_EQ(functioned, 1);
  EXPECT_EQ(deployed, 1);
  // A RESET is a new run: its channels have not fired.
  ASSERT_TRUE(s->Reset(0).ok());
  const Status fresh = s->Fire("mortar", 0);
  EXPECT_TRUE(fresh.ok());
  EXPECT_TRUE(fresh.message().empty()) << fresh.message();
}

TEST(SessionTest, TheLockstepWatchdogReportsAMissingStepAndOptionallyPauses) {
  for (bool pause : {false, true}) {
    SCOPED_TRACE(pause ? "with pause" : "report only");
    RecordingSink sink;
    SessionSettings settings;
    settings.clock_mode = ClockMode::kLockstep;
    SessionLimits limits;
    limits.lockstep_watchdog_s = 0.5;
    limits.lockstep_watchdog_pause = pause;
    auto s = std::move(Session::Create("w", Ard(), settings, limits, &sink, 0)).value();
    // Not armed before the controller's first step: a rig may take its time to start.
    EXPECT_FALSE(s->NextDue().has_value());
    ASSERT_TRUE(s->Step(1, 0, 10 * kSecond).ok());
    ASSERT_TRUE(s->NextDue().has_value());
    EXPECT_EQ(*s->NextDue(), 10 * kSecond + kSecond / 2);
    auto watchdog_events = [&] {
      return std::count_if(sink.events.begin(), sink.events.end(), [](const SessionEvent& e) {
        return e.kind == EventKind::kLockstepWatchdog;
      });
    };
    // In time: nothing; the session never advances on its own.
    const double t = s->current().time_s;
    s->Tick(10 * kSecond + kSecond / 4);
    EXPECT_EQ(watchdog_events(), 0);
    ASSERT_TRUE(s->Step(1, 0, 10 * kSecond + kSecond / 4).ok());  // re-arms from here
    EXPECT_EQ(*s->NextDue(), 10 * kSecond + kSecond / 4 + kSecond / 2);
    s->Tick(10 * kSecond + 7 * kSecond / 10);
    EXPECT_EQ(watchdog_events(), 0);
    // Late: one report per gap, the simulation where it was.
    s->Tick(11 * kSecond);
    s->Tick(12 * kSecond);
    EXPECT_EQ(watchdog_events(), 1);
    EXPECT_NEAR(s->current().time_s, t + 0.01, 1e-9);
    const SessionEvent& e =
        *std::find_if(sink.events.begin(), sink.events.end(),
                      [](const SessionEvent& x) { return x.kind == EventKind::kLockstepWatchdog; });
    EXPECT_EQ(e.name, "lockstep_watchdog");
    EXPECT_NE(e.message.find("no STEP for 0.75 s (watchdog 0.5 s)"), std::string::npos)
        << e.message;
    if (pause) {
      EXPECT_EQ(s->status(), SessionStatus::kPaused);
      const Status refused = s->Step(1, 0, 12 * kSecond);
      EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition);
      EXPECT_NE(refused.message().find("RESUME"), std::string::npos);
      ASSERT_TRUE(s->Resume(13 * kSecond).ok());
    } else {
      EXPECT_EQ(s->status(), SessionStatus::kRunning);
    }
    ASSERT_TRUE(s->Step(1, 0, 13 * kSecond).ok());
    EXPECT_EQ(s->status(), SessionStatus::kRunning);
    // Turned off by SET: no more reports.
    ASSERT_TRUE(s->Set("watchdog_s", "0", 13 * kSecond).ok());
    ASSERT_TRUE(s->Step(1, 0, 13 * kSecond).ok());
    EXPECT_FALSE(s->NextDue().has_value());
    s->Tick(20 * kSecond);
    EXPECT_EQ(watchdog_events(), 1);
  }
}

// The ARD mission's text with the capsule's mass replaced by `mass`.
std::string ArdWithMass(const std::string& mass) {
  std::ifstream in(std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "mass_kg: 2716 ";
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  return text.replace(at, from.size(), "mass_kg: " + mass + " ");
}

// A genuine solver failure, not a fault injected: a capsule of 1 g under the ARD's aerodynamics
// is a valid mission (the loader asks for a positive mass), but its drag decelerates it at some
// 10^8 g, and IDA's corrector cannot converge on the first steps however small they get
// (IDA_CONV_FAIL). The session is FAULTED with IDA's own words, says so on its event stream,
// and refuses to go on; a session of the same mission with the real mass, stepped before and
// after, is untouched.
TEST(SessionTest, ASolverFailureFaultsTheSessionWithIdasReason) {
  const std::string config = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  auto featherweight = std::make_shared<const mission::Mission>(
      mission::LoadMissionFromString(ArdWithMass("1.0e-3"), "featherweight.yaml", config));
  RecordingSink healthy_sink;
  auto healthy = Make(ClockMode::kLockstep, &healthy_sink);
  ASSERT_TRUE(healthy->Step(100, 0, 0).ok());

  RecordingSink sink;
  StatusOr<std::unique_ptr<Session>> f =
      Session::Create("light", featherweight,
                      SessionSettings{ClockMode::kLockstep, 1.0, 50.0, "sm1"}, {}, &sink, 0);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  Session& light = **f;
  const Status stepped = light.Step(100, 0, 0);
  EXPECT_EQ(stepped.code(), StatusCode::kSessionFaulted) << stepped.ToString();
  EXPECT_EQ(light.status(), SessionStatus::kFaulted);
  for (const std::string& text : {stepped.message(), light.fault_reason()}) {
    EXPECT_NE(text.find("IDA::IDASolve (-4)"), std::string::npos) << text;
    EXPECT_NE(text.find("the corrector convergence failed repeatedly"), std::string::npos) << text;
  }
  EXPECT_LT(light.current().time_s, 0.01) << "it fails on its first steps";
  const SessionEvent* fault = FindEvent(sink, "fault");
  ASSERT_NE(fault, nullptr);
  EXPECT_EQ(fault->kind, EventKind::kSessionFault);
  EXPECT_EQ(fault->message, light.fault_reason());
  const Status again = light.Step(1, 0, 0);
  EXPECT_EQ(again.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(again.message().find("FAULTED"), std::string::npos) << again.message();

  // The other session runs on: 1 s, then 1 s more, as if nothing had happened.
  ASSERT_TRUE(healthy->Step(100, 0, 0).ok());
  EXPECT_EQ(healthy->status(), SessionStatus::kRunning);
  EXPECT_NEAR(healthy->current().time_s, 2.0, 1e-9);
  EXPECT_EQ(FindEvent(healthy_sink, "fault"), nullptr);
}

}  // namespace
}  // namespace parasim::session
