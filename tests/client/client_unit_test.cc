// parasim_client without DDS traffic: its key-expression handling (which streams get a reader,
// in which partitions, and the exact sample filter) and the conversions between IDL and plain
// types.
#include <fnmatch.h>

#include <cmath>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "client/idl_conversions.h"
#include "client/subscription_plan.h"
#include "common/key_expr.h"
#include "parasim/client/parasim_client.h"
#include "tools/format.h"

namespace parasim::client {
namespace {

using detail::PlanSubscription;
using detail::SampleMatches;

const std::vector<Stream> kAll = {Stream::kState, Stream::kEvents, Stream::kInfo,
                                  Stream::kServerInfo};

std::set<Stream> Streams(const std::string& expr, const std::vector<Stream>& wanted = kAll) {
  const StatusOr<detail::SubscriptionPlan> plan = PlanSubscription(expr, wanted);
  EXPECT_TRUE(plan.ok()) << expr << ": " << plan.status().ToString();
  if (!plan.ok()) return {};
  return std::set<Stream>(plan->streams.begin(), plan->streams.end());
}

TEST(SubscriptionPlanTest, ReadsOnlyTheStreamsAKeyOfThePatternCanLieOn) {
  using S = std::set<Stream>;
  EXPECT_EQ(Streams("parasim/srv1/*/state"), S({Stream::kState}));
  EXPECT_EQ(Streams("parasim/srv1/s1/*"), S({Stream::kState, Stream::kEvents, Stream::kInfo}));
  EXPECT_EQ(Streams("parasim/srv1/*"), S({Stream::kServerInfo}));
  EXPECT_EQ(Streams("parasim/srv1/server"), S({Stream::kServerInfo}));
  EXPECT_EQ(Streams("parasim/**"), S(kAll.begin(), kAll.end()));
  EXPECT_EQ(Streams("**/info"), S({Stream::kInfo}));
  // Commands and replies are never subscribed to, even by parasim/**.
  EXPECT_EQ(Streams("parasim/srv1/command"), S());
  // Only the streams the caller has a callback for.
  EXPECT_EQ(Streams("parasim/**", {Stream::kInfo}), S({Stream::kInfo}));
  // Not parasim's keys at all.
  EXPECT_EQ(Streams("other/**"), S());
}

TEST(SubscriptionPlanTest, PartitionsAreTheTransportsReaderPartitions) {
  for (const char* expr : {"parasim/srv1/*/state", "parasim/**/s1/state", "parasim/srv1/**",
                           "*/s1/state", "parasim/**"}) {
    const StatusOr<detail::SubscriptionPlan> plan = PlanSubscription(expr, kAll);
    ASSERT_TRUE(plan.ok()) << expr;
    EXPECT_EQ(plan->partitions, ReaderPartitions(KeyExpr(expr))) << expr;
    EXPECT_FALSE(plan->partitions.empty()) << expr;
  }
  // Single-level expressions: no writer can publish a matching key, so no reader at all (an
  // empty partition list would be DDS' default partition "").
  for (const char* expr : {"*", "state"}) {
    const StatusOr<detail::SubscriptionPlan> plan = PlanSubscription(expr, kAll);
    ASSERT_TRUE(plan.ok()) << expr;
    EXPECT_TRUE(plan->partitions.empty()) << expr;
    EXPECT_TRUE(plan->streams.empty()) << expr;
  }
}

TEST(SubscriptionPlanTest, BadExpressionIsInvalidArgumentWithTheParsersMessage) {
  for (const char* expr : {"a//b", "parasim/**/*", "parasim/s?", "/parasim", "parasim/a*"}) {
    const StatusOr<detail::SubscriptionPlan> plan = PlanSubscription(expr, kAll);
    ASSERT_FALSE(plan.ok()) << expr;
    EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(plan.status().message(), KeyExpr::Parse(expr).status().message());
    EXPECT_NE(plan.status().message().find(expr), std::string::npos) << plan.status().message();
  }
}

// The filter must be Zenoh's semantics exactly, including where the DDS partition (fnmatch)
// over-accepts: each row is (pattern, server, session, stream, match).
TEST(SampleFilterTest, MatchesZenohSemanticsWherePartitionsOverAccept) {
  struct Row {
    const char* pattern;
    const char* server;
    const char* session;
    Stream stream;
    bool match;
  };
  const Row rows[] = {
      {"parasim/srv1/*/state", "srv1", "s1", Stream::kState, true},
      {"parasim/srv1/*/state", "srv1", "s1", Stream::kInfo, false},
      {"parasim/srv1/*/state", "srv2", "s1", Stream::kState, false},
      {"*/s1/state", "srv1", "s1", Stream::kState, false},  // 3 levels, keys have 4
      {"parasim/*/state", "srv1", "s1", Stream::kState, false},
      {"parasim/*/s1/state", "srv1", "s1", Stream::kState, true},
      {"parasim/*/s1/state", "srv1", "s10", Stream::kState, false},
      {"parasim/**/state", "srv1", "s1", Stream::kState, true},
      {"parasim/**", "srv1", "", Stream::kServerInfo, true},
      {"parasim/srv1/**", "srv1", "", Stream::kServerInfo, true},
      {"parasim/srv1/*", "srv1", "", Stream::kServerInfo, true},
      {"parasim/srv1/*", "srv1", "s1", Stream::kState, false},
      {"parasim/*/*/*", "srv1", "", Stream::kServerInfo, false},
      {"**/s2/**", "srv1", "s2", Stream::kEvents, true},
      {"**/s2/**", "s2", "s1", Stream::kEvents, true},  // the server is called s2
      {"**/s2/**", "srv1", "s1", Stream::kEvents, false},
  };
  for (const Row& r : rows) {
    const KeyExpr pattern(r.pattern);
    EXPECT_EQ(SampleMatches(pattern, r.server, r.session, r.stream), r.match)
        << r.pattern << " vs " << r.server << "/" << r.session << "/" << ToString(r.stream);
    if (!r.match) continue;
    // Superset property of the partitions: a matching sample's partition is always delivered.
    const std::string partition = std::string("parasim/") + r.server;  // every stream
    bool delivered = false;
    for (const std::string& p : ReaderPartitions(pattern)) {
      delivered = delivered || fnmatch(p.c_str(), partition.c_str(), 0) == 0;
    }
    EXPECT_TRUE(delivered) << r.pattern << " would not get partition " << partition;
  }
  // A sample whose ids are not valid key levels has no key and never matches.
  EXPECT_FALSE(SampleMatches(KeyExpr("parasim/**"), "bad/id", "s1", Stream::kState));
  EXPECT_FALSE(SampleMatches(KeyExpr("parasim/**"), "srv1", "", Stream::kState));
}

// A default-constructed (or moved-from) Subscription has no streams: each of its pull handlers is
// the empty one, inactive and holding nothing.
TEST(SubscriptionTest, AnInactiveSubscriptionsPullHandlersAreEmpty) {
  Subscription none;
  EXPECT_FALSE(none.active());
  EXPECT_FALSE(none.states().active());
  EXPECT_FALSE(none.events().active());
  EXPECT_FALSE(none.infos().active());
  EXPECT_FALSE(none.server_infos().active());
  EXPECT_EQ(none.states().size(), 0u);
  EXPECT_FALSE(none.states().TryPop().has_value());
  EXPECT_TRUE(none.streams().empty());
}

TEST(ClientNamesTest, EnumeratorNamesAndClockModeParsing) {
  EXPECT_STREQ(ToString(ClockMode::kLockstep), "LOCKSTEP");
  EXPECT_STREQ(ToString(SessionStatus::kFaulted), "FAULTED");
  EXPECT_STREQ(ToString(CommandKind::kSet), "SET");
  EXPECT_STREQ(ToString(CommandKind::kRunUntil), "RUN_UNTIL");
  EXPECT_STREQ(ToString(EventKind::kCommandApplied), "COMMAND_APPLIED");
  EXPECT_STREQ(ToString(Stream::kServerInfo), "server");
  EXPECT_EQ(ParseClockMode("realtime"), ClockMode::kRealTime);
  EXPECT_EQ(ParseClockMode("AFAP"), ClockMode::kAsFastAsPossible);
  EXPECT_EQ(ParseClockMode("lockstep"), ClockMode::kLockstep);
  EXPECT_EQ(ParseClockMode("fast"), std::nullopt);
}

TEST(ClientNamesTest, DefaultClientIdIsAValidKeyLevelWithRoomForARequestNumber) {
  const std::string id = DefaultClientId("ctl");
  EXPECT_TRUE(ValidateChunk(id, "client id").ok()) << id;
  EXPECT_LE(id.size(), kMaxClientIdLength);
  EXPECT_EQ(id.rfind("ctl-", 0), 0u) << id;
  EXPECT_NE(id.find("-" + std::to_string(getpid())), std::string::npos) << id;
  const std::string request_id = id + "-18446744073709551615";
  EXPECT_TRUE(ValidateChunk(request_id, "request id").ok()) << request_id;
  // A prefix with characters a key level may not hold, and far too long.
  const std::string odd = DefaultClientId("my tool/with:odd chars and a very long name indeed");
  EXPECT_TRUE(ValidateChunk(odd, "client id").ok()) << odd;
  EXPECT_LE(odd.size(), kMaxClientIdLength);
  EXPECT_NE(odd.find("-" + std::to_string(getpid())), std::string::npos) << odd;
}

TEST(SampleKeyTest, KeyExpressionsOfSamples) {
  StateSample state;
  state.server_id = "srv1";
  state.session_id = "s1";
  EXPECT_EQ(state.key_expr(), "parasim/srv1/s1/state");
  SessionInfoSample info;
  info.server_id = "srv1";
  info.session_id = "s1";
  EXPECT_EQ(info.key_expr(), "parasim/srv1/s1/info");
  EventSample event;
  event.server_id = "srv1";
  event.session_id = "s1";
  EXPECT_EQ(event.key_expr(), "parasim/srv1/s1/events");
  ServerInfoSample server;
  server.server_id = "srv1";
  EXPECT_EQ(server.key_expr(), "parasim/srv1/server");
}

// ------------------------------------------------------------------------------ conversions

// A State where every field has its own value.
StateSample DistinctState() {
  StateSample s;
  s.server_id = "srv1";
  s.session_id = "s42";
  s.seq = 123456789012ull;
  double v = 1.25;
  for (double* f : {&s.sim_time_s,   &s.north_m,      &s.east_m,
                    &s.altitude_m,   &s.v_north_m_s,  &s.v_east_m_s,
                    &s.v_down_m_s,   &s.airspeed_m_s, &s.e0,
                    &s.e1,           &s.e2,           &s.e3,
                    &s.roll_deg,     &s.pitch_deg,    &s.yaw_deg,
                    &s.p_deg_s,      &s.q_deg_s,      &s.r_deg_s,
                    &s.alpha_deg,    &s.beta_deg,     &s.flight_path_deg,
                    &s.load_factor_g}) {
    *f = v;
    v = v * 1.5 + 0.125;
  }
  s.wall_time_ns = 1765700000123456789ll;
  for (int i = 0; i < 3; ++i) {
    ParachuteState p;
    p.name = "main" + std::to_string(i);
    p.stage = i - 1;
    p.status = static_cast<ParachuteStatus>(i + 1);
    p.drag_area_m2 = 10.0 * i + 0.5;
    p.drag_N = 1000.0 * i + 0.25;
    p.riser_force_N = 900.0 * i + 0.75;
    p.canopy_alpha_deg = 2.0 * i + 0.125;  // non-zero and distinct, as an SM2 session's
    p.canopy_roll_deg = -1.0 * i - 0.375;
    p.canopy_pitch_deg = -70.0 + i + 0.625;
    p.canopy_yaw_deg = 175.0 - i - 0.875;
    p.bridle_force_N = 800.0 * i + 0.5;
    s.parachutes.push_back(p);
  }
  return s;
}

void ExpectSameState(const StateSample& a, const StateSample& b) {
  EXPECT_EQ(a.server_id, b.server_id);
  EXPECT_EQ(a.session_id, b.session_id);
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.wall_time_ns, b.wall_time_ns);
  const double StateSample::*fields[] = {
      &StateSample::sim_time_s,   &StateSample::north_m,      &StateSample::east_m,
      &StateSample::altitude_m,   &StateSample::v_north_m_s,  &StateSample::v_east_m_s,
      &StateSample::v_down_m_s,   &StateSample::airspeed_m_s, &StateSample::e0,
      &StateSample::e1,           &StateSample::e2,           &StateSample::e3,
      &StateSample::roll_deg,     &StateSample::pitch_deg,    &StateSample::yaw_deg,
      &StateSample::p_deg_s,      &StateSample::q_deg_s,      &StateSample::r_deg_s,
      &StateSample::alpha_deg,    &StateSample::beta_deg,     &StateSample::flight_path_deg,
      &StateSample::load_factor_g};
  for (std::size_t i = 0; i < std::size(fields); ++i) {
    EXPECT_EQ(a.*fields[i], b.*fields[i]) << "double field " << i;  // copied, never computed
  }
  ASSERT_EQ(a.parachutes.size(), b.parachutes.size());
  for (std::size_t i = 0; i < a.parachutes.size(); ++i) {
    EXPECT_EQ(a.parachutes[i].name, b.parachutes[i].name);
    EXPECT_EQ(a.parachutes[i].stage, b.parachutes[i].stage);
    EXPECT_EQ(a.parachutes[i].status, b.parachutes[i].status);
    EXPECT_EQ(a.parachutes[i].drag_area_m2, b.parachutes[i].drag_area_m2);
    EXPECT_EQ(a.parachutes[i].drag_N, b.parachutes[i].drag_N);
    EXPECT_EQ(a.parachutes[i].riser_force_N, b.parachutes[i].riser_force_N);
    EXPECT_EQ(a.parachutes[i].canopy_alpha_deg, b.parachutes[i].canopy_alpha_deg);
    EXPECT_EQ(a.parachutes[i].canopy_roll_deg, b.parachutes[i].canopy_roll_deg);
    EXPECT_EQ(a.parachutes[i].canopy_pitch_deg, b.parachutes[i].canopy_pitch_deg);
    EXPECT_EQ(a.parachutes[i].canopy_yaw_deg, b.parachutes[i].canopy_yaw_deg);
    EXPECT_EQ(a.parachutes[i].bridle_force_N, b.parachutes[i].bridle_force_N);
  }
}

TEST(ConversionTest, StateRoundTripKeepsEveryField) {
  const StateSample s = DistinctState();
  const idl::State wire = detail::ToIdl(s);
  // Spot checks on the wire type itself, so that a swap in both directions cannot hide.
  EXPECT_EQ(wire.server_id().to_string(), "srv1");
  EXPECT_EQ(wire.altitude_m(), s.altitude_m);
  EXPECT_EQ(wire.e3(), s.e3);
  EXPECT_EQ(wire.load_factor_g(), s.load_factor_g);
  ASSERT_EQ(wire.parachutes().size(), 3u);
  EXPECT_EQ(wire.parachutes()[2].status(), idl::RELEASED);
  EXPECT_EQ(wire.parachutes()[0].stage(), -1);
  EXPECT_EQ(wire.parachutes()[1].canopy_alpha_deg(), s.parachutes[1].canopy_alpha_deg);
  EXPECT_EQ(wire.parachutes()[1].canopy_roll_deg(), s.parachutes[1].canopy_roll_deg);
  EXPECT_EQ(wire.parachutes()[1].canopy_pitch_deg(), s.parachutes[1].canopy_pitch_deg);
  EXPECT_EQ(wire.parachutes()[1].canopy_yaw_deg(), s.parachutes[1].canopy_yaw_deg);
  EXPECT_EQ(wire.parachutes()[1].bridle_force_N(), s.parachutes[1].bridle_force_N);
  ExpectSameState(detail::FromIdl(wire), s);
}

TEST(ConversionTest, EventSessionInfoAndServerInfoFromTheWire) {
  idl::Event e;
  e.server_id("srv1");
  e.session_id("s1");
  e.seq(7);
  e.sim_time_s(12.5);
  e.wall_time_ns(99);
  e.name("drogue_deploy");
  e.kind(idl::PARACHUTE_LINE_STRETCH);
  e.parachute_name("drogue");
  e.altitude_m(12000.5);
  e.airspeed_m_s(150.25);
  e.load_factor_g(3.5);
  e.riser_force_N(45000.0);
  e.message("lines taut");
  const EventSample event = detail::FromIdl(e);
  EXPECT_EQ(event.key_expr(), "parasim/srv1/s1/events");
  EXPECT_EQ(event.seq, 7u);
  EXPECT_EQ(event.sim_time_s, 12.5);
  EXPECT_EQ(event.wall_time_ns, 99);
  EXPECT_EQ(event.name, "drogue_deploy");
  EXPECT_EQ(event.kind, EventKind::kParachuteLineStretch);
  EXPECT_EQ(event.parachute_name, "drogue");
  EXPECT_EQ(event.altitude_m, 12000.5);
  EXPECT_EQ(event.airspeed_m_s, 150.25);
  EXPECT_EQ(event.load_factor_g, 3.5);
  EXPECT_EQ(event.riser_force_N, 45000.0);
  EXPECT_EQ(event.message, "lines taut");

  idl::SessionInfo i;
  i.server_id("srv1");
  i.session_id("s1");
  i.seq(3);
  i.sim_time_s(4.5);
  i.wall_time_ns(11);
  i.mission_name("ard");
  i.model("SM1");
  i.clock_mode(idl::LOCKSTEP);
  i.time_scale(2.5);
  i.status(idl::FAULTED);
  i.fault_reason("IDA: error test failed repeatedly");
  i.stream_rate_hz(50);
  i.created_wall_time_ns(10);
  i.key_expr_prefix("parasim/srv1/s1");
  const SessionInfoSample info = detail::FromIdl(i);
  EXPECT_EQ(info.seq, 3u);
  EXPECT_EQ(info.sim_time_s, 4.5);
  EXPECT_EQ(info.wall_time_ns, 11);
  EXPECT_EQ(info.mission_name, "ard");
  EXPECT_EQ(info.model, "SM1");
  EXPECT_EQ(info.clock_mode, ClockMode::kLockstep);
  EXPECT_EQ(info.time_scale, 2.5);
  EXPECT_EQ(info.status, SessionStatus::kFaulted);
  EXPECT_EQ(info.fault_reason, "IDA: error test failed repeatedly");
  EXPECT_EQ(info.stream_rate_hz, 50);
  EXPECT_EQ(info.created_wall_time_ns, 10);
  EXPECT_EQ(info.key_expr_prefix, "parasim/srv1/s1");
  const idl::SessionInfo back = detail::ToIdl(info);
  EXPECT_EQ(back.status(), idl::FAULTED);
  EXPECT_EQ(back.clock_mode(), idl::LOCKSTEP);
  EXPECT_EQ(back.fault_reason().to_string(), "IDA: error test failed repeatedly");

  idl::ServerInfo si;
  si.server_id("srv1");
  si.seq(2);
  si.wall_time_ns(5);
  si.version("0.1.0");
  si.start_wall_time_ns(4);
  si.session_count(3);
  si.max_sessions(64);
  si.max_stream_rate_hz(1000);
  si.max_time_scale(100);
  si.max_mission_yaml_bytes(1048576);
  si.key_expr_prefix("parasim/srv1");
  const ServerInfoSample server = detail::FromIdl(si);
  EXPECT_EQ(server.key_expr(), "parasim/srv1/server");
  EXPECT_EQ(server.seq, 2u);
  EXPECT_EQ(server.version, "0.1.0");
  EXPECT_EQ(server.start_wall_time_ns, 4);
  EXPECT_EQ(server.session_count, 3u);
  EXPECT_EQ(server.max_sessions, 64u);
  EXPECT_EQ(server.max_stream_rate_hz, 1000);
  EXPECT_EQ(server.max_time_scale, 100);
  EXPECT_EQ(server.max_mission_yaml_bytes, 1048576u);
}

TEST(ConversionTest, UnknownEnumeratorsFromANewerPeerAreClamped) {
  idl::SessionInfo i;
  i.status(static_cast<idl::SessionStatus>(77));
  i.clock_mode(static_cast<idl::ClockMode>(9));
  const SessionInfoSample info = detail::FromIdl(i);
  EXPECT_EQ(info.status, SessionStatus::kFaulted);
  EXPECT_EQ(info.clock_mode, ClockMode::kLockstep);
  EXPECT_EQ(detail::FromIdl(static_cast<idl::ReplyCode>(40)), StatusCode::kInternal);
}

TEST(ConversionTest, ReplyCodesMapOneToOneOntoStatusCodes) {
  const std::pair<idl::ReplyCode, StatusCode> pairs[] = {
      {idl::OK, StatusCode::kOk},
      {idl::INVALID_ARGUMENT, StatusCode::kInvalidArgument},
      {idl::NOT_FOUND, StatusCode::kNotFound},
      {idl::ALREADY_EXISTS, StatusCode::kAlreadyExists},
      {idl::FAILED_PRECONDITION, StatusCode::kFailedPrecondition},
      {idl::RESOURCE_EXHAUSTED, StatusCode::kResourceExhausted},
      {idl::INTERNAL, StatusCode::kInternal},
      {idl::UNAVAILABLE, StatusCode::kUnavailable},
      {idl::DEADLINE_EXCEEDED, StatusCode::kDeadlineExceeded},
      {idl::SESSION_FAULTED, StatusCode::kSessionFaulted},
      {idl::CANCELLED, StatusCode::kCancelled},
      {idl::PERMISSION_DENIED, StatusCode::kPermissionDenied},
  };
  for (const auto& [wire, code] : pairs) {
    EXPECT_EQ(detail::FromIdl(wire), code) << StatusCodeName(code);
    EXPECT_EQ(detail::ToIdl(code), wire) << StatusCodeName(code);
  }
}

// CallStatus folds both ways a call can end into one Status: each code a server can answer (as
// the wire carries it) keeps its code and message, a call that failed in the client keeps its own.
TEST(CallStatusTest, FoldsEveryServerReplyCodeAndTheClientsOwnErrors) {
  struct Case {
    idl::ReplyCode wire;
    StatusCode code;
    const char* name;
  };
  const Case cases[] = {
      {idl::OK, StatusCode::kOk, "OK"},
      {idl::INVALID_ARGUMENT, StatusCode::kInvalidArgument, "INVALID_ARGUMENT"},
      {idl::NOT_FOUND, StatusCode::kNotFound, "NOT_FOUND"},
      {idl::ALREADY_EXISTS, StatusCode::kAlreadyExists, "ALREADY_EXISTS"},
      {idl::FAILED_PRECONDITION, StatusCode::kFailedPrecondition, "FAILED_PRECONDITION"},
      {idl::RESOURCE_EXHAUSTED, StatusCode::kResourceExhausted, "RESOURCE_EXHAUSTED"},
      {idl::INTERNAL, StatusCode::kInternal, "INTERNAL"},
      {idl::UNAVAILABLE, StatusCode::kUnavailable, "UNAVAILABLE"},
      {idl::DEADLINE_EXCEEDED, StatusCode::kDeadlineExceeded, "DEADLINE_EXCEEDED"},
      {idl::SESSION_FAULTED, StatusCode::kSessionFaulted, "SESSION_FAULTED"},
      {idl::CANCELLED, StatusCode::kCancelled, "CANCELLED"},
      {idl::PERMISSION_DENIED, StatusCode::kPermissionDenied, "PERMISSION_DENIED"},
  };
  // Every code of the protocol is here (a new one must be added to this table).
  ASSERT_EQ(std::size(cases), protocol::kCount<StatusCode>);
  for (const Case& c : cases) {
    idl::Reply wire;
    wire.request_id("t-1");
    wire.code(c.wire);
    const std::string message = c.code == StatusCode::kOk ? "" : std::string("why: ") + c.name;
    wire.message(message);
    const StatusOr<ReplyResult> answered = detail::FromIdl(wire);
    ASSERT_TRUE(answered.ok()) << "the call itself went through";
    const Status folded = CallStatus(answered);
    EXPECT_EQ(folded.code(), c.code) << c.name;
    EXPECT_EQ(folded.ok(), c.code == StatusCode::kOk) << c.name;
    EXPECT_EQ(folded.message(), message) << c.name;
    EXPECT_EQ(folded.ToString(),
              c.code == StatusCode::kOk ? std::string("OK") : c.name + std::string(": ") + message);
  }
  // The client's own failures: the reply never came, so its Status is the call's.
  for (StatusCode own : {StatusCode::kUnavailable, StatusCode::kDeadlineExceeded,
                         StatusCode::kInvalidArgument, StatusCode::kCancelled}) {
    const StatusOr<ReplyResult> failed = Status(own, "client side");
    const Status folded = CallStatus(failed);
    EXPECT_EQ(folded.code(), own);
    EXPECT_EQ(folded.message(), "client side");
  }
  // A server's OK with a message (none is sent today) is still OK.
  ReplyResult ok;
  ok.message = "note";
  EXPECT_TRUE(CallStatus(StatusOr<ReplyResult>(ok)).ok());
}

TEST(ConversionTest, ReplyWithStateAndSessions) {
  ReplyResult r;
  r.request_id = "ctl-host-1-7";
  r.client_id = "ctl-host-1";
  r.server_id = "srv1";
  r.session_id = "s42";
  r.wall_time_ns = 17;
  r.code = StatusCode::kFailedPrecondition;
  r.message = std::string(3000, 'x');  // unbounded on the wire
  r.result_state = DistinctState();
  for (int i = 0; i < 250; ++i) {
    SessionInfoSample s;
    s.server_id = "srv1";
    s.session_id = "s" + std::to_string(i);
    r.sessions.push_back(s);
  }
  const ReplyResult back = detail::FromIdl(detail::ToIdl(r));
  EXPECT_EQ(back.request_id, r.request_id);
  EXPECT_EQ(back.client_id, r.client_id);
  EXPECT_EQ(back.server_id, r.server_id);
  EXPECT_EQ(back.session_id, r.session_id);
  EXPECT_EQ(back.wall_time_ns, 17);
  EXPECT_EQ(back.code, StatusCode::kFailedPrecondition);
  EXPECT_FALSE(back.ok());
  EXPECT_EQ(back.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(back.message, r.message);
  ASSERT_TRUE(back.result_state.has_value());
  ExpectSameState(*back.result_state, *r.result_state);
  ASSERT_EQ(back.sessions.size(), 250u);
  EXPECT_EQ(back.sessions[249].session_id, "s249");

  ReplyResult empty;
  EXPECT_FALSE(detail::FromIdl(detail::ToIdl(empty)).result_state.has_value());
}

TEST(ConversionTest, CommandCarriesEveryRequestField) {
  CommandRequest r;
  r.kind = CommandKind::kCutBridle;
  r.session_id = "s1";
  r.mission_name = "ard";
  r.mission_yaml = "mission:\n  name: x\n";
  r.model = "sm1";
  r.clock_mode = ClockMode::kAsFastAsPossible;
  r.time_scale = 2.5;
  r.stream_rate_hz = 100;
  r.step_samples = 7;
  r.step_duration_s = 0.75;
  r.until_kind = UntilKind::kAltitude;
  r.until_sim_time_s = 30;
  r.until_altitude_m = 5000;
  r.until_event = "touchdown";
  r.parachute_name = "main1";
  r.bridle_count = 2;
  r.set_key = "wind";
  r.set_value = "3.5,-1";
  r.campaign_yaml = "mission: ard.yaml\nruns: 2\n";
  const StatusOr<idl::Command> wire = detail::ToIdlCommand(r, "c-1", "c", "srv1", 42);
  ASSERT_TRUE(wire.ok()) << wire.status().ToString();
  EXPECT_EQ(wire->request_id().to_string(), "c-1");
  EXPECT_EQ(wire->client_id().to_string(), "c");
  EXPECT_EQ(wire->server_id().to_string(), "srv1");
  EXPECT_EQ(wire->wall_time_ns(), 42);
  EXPECT_EQ(wire->kind(), idl::CUT_BRIDLE);
  EXPECT_EQ(wire->clock_mode(), idl::AS_FAST_AS_POSSIBLE);
  EXPECT_EQ(wire->until_kind(), idl::UNTIL_ALTITUDE);
  EXPECT_EQ(wire->bridle_count(), 2);
  const CommandRequest back = detail::FromIdlCommand(wire.value());
  EXPECT_EQ(back.kind, r.kind);
  EXPECT_EQ(back.session_id, r.session_id);
  EXPECT_EQ(back.mission_name, r.mission_name);
  EXPECT_EQ(back.mission_yaml, r.mission_yaml);
  EXPECT_EQ(back.model, r.model);
  EXPECT_EQ(back.clock_mode, r.clock_mode);
  EXPECT_EQ(back.time_scale, r.time_scale);
  EXPECT_EQ(back.stream_rate_hz, r.stream_rate_hz);
  EXPECT_EQ(back.step_samples, r.step_samples);
  EXPECT_EQ(back.step_duration_s, r.step_duration_s);
  EXPECT_EQ(back.until_kind, r.until_kind);
  EXPECT_EQ(back.until_sim_time_s, r.until_sim_time_s);
  EXPECT_EQ(back.until_altitude_m, r.until_altitude_m);
  EXPECT_EQ(back.until_event, r.until_event);
  EXPECT_EQ(back.parachute_name, r.parachute_name);
  EXPECT_EQ(back.bridle_count, r.bridle_count);
  EXPECT_EQ(back.set_key, r.set_key);
  EXPECT_EQ(back.set_value, r.set_value);
  EXPECT_EQ(back.campaign_yaml, r.campaign_yaml);
  // Every CommandKind maps onto the IDL enumerator of the same name and position.
  EXPECT_EQ(static_cast<int>(idl::SET), static_cast<int>(CommandKind::kSet));
  EXPECT_EQ(static_cast<int>(idl::GET), static_cast<int>(CommandKind::kGet));
}

TEST(CampaignTest, ARunFinishedEventsOutcomeIsRead) {
  EventSample e;
  e.kind = EventKind::kRunFinished;
  e.name = "run_12";
  e.sim_time_s = 61.25;
  e.airspeed_m_s = 7.5;
  e.load_factor_g = 3.125;
  // As a server writes it (session/campaign_session.cc): numbers shortest, nan when absent, the
  // status last with its spaces.
  e.message =
      "run=12 ground_north_m=-120.5 ground_east_m=33.25 touchdown_v_down_m_s=nan anomalies=1 "
      "status=anomaly: drogue riser stretched to 53.1 % strain";
  const std::optional<RunFinished> r = ParseRunFinished(e);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->run, 12);
  EXPECT_EQ(r->ground_time_s, 61.25);
  EXPECT_EQ(r->ground_north_m, -120.5);
  EXPECT_EQ(r->ground_east_m, 33.25);
  EXPECT_TRUE(std::isnan(r->touchdown_v_down_m_s));
  EXPECT_EQ(r->touchdown_airspeed_m_s, 7.5);
  EXPECT_EQ(r->peak_load_factor_g, 3.125);
  EXPECT_EQ(r->anomalies, 1);
  EXPECT_EQ(r->status, "anomaly: drogue riser stretched to 53.1 % strain");
  // A newer server's extra key is skipped; another kind, or a message of another form, is not
  // an outcome.
  e.message = "run=3 future_key=1 status=ok";
  ASSERT_TRUE(ParseRunFinished(e).has_value());
  EXPECT_EQ(ParseRunFinished(e)->run, 3);
  e.message = "run=x status=ok";
  EXPECT_FALSE(ParseRunFinished(e).has_value());
  e.message = "ground_north_m=1 status=ok";
  EXPECT_FALSE(ParseRunFinished(e).has_value());
  e.message = "run=3 status=ok";
  e.kind = EventKind::kTouchdown;
  EXPECT_FALSE(ParseRunFinished(e).has_value());
}

TEST(ConversionTest, CommandThatDoesNotFitTheWireTypeIsRefused) {
  CommandRequest r;
  r.kind = CommandKind::kStart;
  r.session_id = "s 1";
  StatusOr<idl::Command> wire = detail::ToIdlCommand(r, "c-1", "c", "srv1", 0);
  ASSERT_FALSE(wire.ok());
  EXPECT_EQ(wire.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(wire.status().message().find("session id"), std::string::npos)
      << wire.status().message();

  r.session_id = "s1";
  r.parachute_name = std::string(33, 'p');  // string<32>: fixed_string would cut it silently
  wire = detail::ToIdlCommand(r, "c-1", "c", "srv1", 0);
  ASSERT_FALSE(wire.ok());
  EXPECT_NE(wire.status().message().find("parachute_name is 33 characters"), std::string::npos)
      << wire.status().message();
  // The message names the bound as well as the field.
  EXPECT_NE(wire.status().message().find("at most 32"), std::string::npos)
      << wire.status().message();

  r.parachute_name = std::string(32, 'p');
  EXPECT_TRUE(detail::ToIdlCommand(r, "c-1", "c", "srv1", 0).ok());
  // LIST and CREATE may leave the session empty.
  r.session_id.clear();
  EXPECT_TRUE(detail::ToIdlCommand(r, "c-1", "c", "srv1", 0).ok());
  EXPECT_FALSE(detail::ToIdlCommand(r, "c-1", "c", "srv/1", 0).ok());
}

// Redrawing from the top of the screen: every line must clear what a longer line drew there
// before, or its tail stays on screen.
TEST(FormatTest, TerminalLinesClearTheirRest) {
  EXPECT_EQ(tools::ClearingLineEnds("ab\nc\n"), "ab\x1b[K\nc\x1b[K\n");
  EXPECT_EQ(tools::ClearingLineEnds("last"), "last\x1b[K");
  EXPECT_EQ(tools::ClearingLineEnds(""), "");
  // Whatever a line was before, after printing the new view over it only the new text remains:
  // a tiny terminal model that honours ESC[K.
  auto draw = [](std::vector<std::string> screen, const std::string& text) {
    std::size_t row = 0, col = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text.compare(i, 3, "\x1b[K") == 0) {
        if (row < screen.size()) screen[row].resize(std::min(screen[row].size(), col));
        i += 2;
      } else if (text[i] == '\n') {
        ++row;
        col = 0;
      } else {
        if (row >= screen.size()) screen.resize(row + 1);
        if (screen[row].size() <= col) screen[row].resize(col + 1, ' ');
        screen[row][col++] = text[i];
      }
    }
    return screen;
  };
  const std::vector<std::string> before = {"s1  RUNNING  1234.5  [lost]", "s2  RUNNING"};
  const std::vector<std::string> after = draw(before, tools::ClearingLineEnds("s1  PAUSED\ns2\n"));
  EXPECT_EQ(after[0], "s1  PAUSED");
  EXPECT_EQ(after[1], "s2");
}

TEST(FormatTest, ParachuteSummaryShowsTheCanopyOfAFlyingSm2ParachuteOnly) {
  ParachuteState sm1;  // SM1: the canopy fields are exactly 0
  sm1.name = "drogue";
  sm1.stage = 0;
  sm1.status = ParachuteStatus::kOpen;
  EXPECT_EQ(tools::ParachuteSummary({sm1}), "drogue OPEN/0");
  ParachuteState sm2 = sm1;
  sm2.canopy_alpha_deg = 8.5;
  sm2.canopy_pitch_deg = -71.375;
  sm2.bridle_force_N = 4321.5;
  ParachuteState stowed;
  stowed.name = "main";
  EXPECT_EQ(tools::ParachuteSummary({sm2, stowed}),
            "drogue OPEN/0 alpha=8.5deg pitch=-71.4deg main STOWED/-1");
  // A released canopy no longer flies: whatever its fields hold, the line shows none of them.
  sm2.status = ParachuteStatus::kReleased;
  EXPECT_EQ(tools::ParachuteSummary({sm2}), "drogue RELEASED/0");
  EXPECT_EQ(tools::ParachuteSummary({}), "-");
}

// `parasim-ctl sub --json`: a line of any session stream opens with the same fields, in the same
// order, so that one reader of the lines can route them before it knows the stream.
TEST(FormatTest, JsonLinesOfEverySessionStreamOpenWithTheSameFields) {
  auto stamp = [](auto* sample) {
    sample->server_id = "srv";
    sample->session_id = "s1";
    sample->run = 2;
    sample->seq = 7;
    sample->sim_time_s = 1.5;
    sample->wall_time_ns = 123;
  };
  auto opening = [](const std::string& stream) {
    return std::string(R"({"key":"parasim/srv/s1/)") + stream + R"(","stream":")" + stream +
           R"(","server_id":"srv","session_id":"s1","run":2,"seq":7,"sim_time_s":1.5,)" +
           R"("wall_time_ns":123,)";
  };
  // The line opens with the common fields and still carries the stream's own field.
  auto expect_line = [&](const std::string& json, const std::string& stream,
                         const std::string& own_field) {
    EXPECT_EQ(json.rfind(opening(stream), 0), 0u) << json;
    EXPECT_NE(json.find(own_field), std::string::npos) << json;
  };
  StateSample state;
  stamp(&state);
  state.altitude_m = 250;
  expect_line(tools::ToJson(state), "state", R"("altitude_m":250)");

  EventSample event;
  stamp(&event);
  event.name = "main_snatch";
  expect_line(tools::ToJson(event), "events", R"("name":"main_snatch")");

  SessionInfoSample info;
  stamp(&info);
  info.mission_name = "ard";
  expect_line(tools::ToJson(info), "info", R"("mission_name":"ard")");
}

}  // namespace
}  // namespace parasim::client
