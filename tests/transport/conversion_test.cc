// The server's sample -> IDL conversion of the parachutes (FillIdlState), then the filled State
// through CDR and back: the SM2 canopy fields are carried exactly, SM1 samples stream them as 0,
// and a reused State keeps nothing of an earlier sample.
#include "transport/conversion.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "parasimPubSubTypes.h"

namespace parasim::transport {
namespace {

sim::ParachuteSample Sm2Chute(double k) {
  sim::ParachuteSample p;
  p.status = physics::CanopyStatus::kOpen;
  p.stage = 2;
  p.drag_area_m2 = 14.5 + k;
  p.canopy_force_N = 21000.25 + k;
  p.riser_force_N = 19500.75 + k;
  p.has_canopy_attitude = true;
  p.canopy_alpha_deg = 7.125 + k;
  p.canopy_roll_deg = -2.5 - k;
  p.canopy_pitch_deg = -76.375 + k;
  p.canopy_yaw_deg = 3.0625 + k;
  p.bridle_force_N = 18750.5 + k;
  return p;
}

sim::Sample SampleWith(std::vector<sim::ParachuteSample> chutes) {
  sim::Sample s;
  s.time_s = 4.0;
  s.altitude_m = 13300.5;
  s.parachutes = std::move(chutes);
  return s;
}

idl::State RoundTrip(const idl::State& in) {
  idl::StatePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<idl::State*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<idl::State*>(&in), &payload));
  idl::State out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

TEST(ServerConversionTest, Sm2CanopyFieldsAreCopiedAndSurviveTheWire) {
  const sim::Sample s = SampleWith({Sm2Chute(0.0), Sm2Chute(100.0)});
  idl::State state;
  FillIdlState("srv1", "s1", 4, {"drogue", "main"}, s, 7, 1765700000000000000, &state);
  const idl::State wire = RoundTrip(state);
  EXPECT_TRUE(wire == state);
  EXPECT_EQ(wire.run(), 4u);
  EXPECT_EQ(wire.seq(), 7u);
  EXPECT_EQ(wire.wall_time_ns(), 1765700000000000000);
  ASSERT_EQ(wire.parachutes().size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE("parachute " + std::to_string(i));
    const sim::ParachuteSample& want = s.parachutes[i];
    const idl::ParachuteState& got = wire.parachutes()[i];
    EXPECT_EQ(got.stage(), 1);  // 1-based internally, 0-based on the wire
    EXPECT_EQ(got.status(), idl::OPEN);
    EXPECT_EQ(got.drag_N(), want.canopy_force_N);
    EXPECT_EQ(got.riser_force_N(), want.riser_force_N);
    EXPECT_EQ(got.canopy_alpha_deg(), want.canopy_alpha_deg);
    EXPECT_EQ(got.canopy_roll_deg(), want.canopy_roll_deg);
    EXPECT_EQ(got.canopy_pitch_deg(), want.canopy_pitch_deg);
    EXPECT_EQ(got.canopy_yaw_deg(), want.canopy_yaw_deg);
    EXPECT_EQ(got.bridle_force_N(), want.bridle_force_N);
  }
  EXPECT_EQ(wire.parachutes()[1].name().to_string(), "main");
}

TEST(ServerConversionTest, SamplesWithoutCanopyAttitudeStreamZeros) {
  sim::ParachuteSample sm1 = Sm2Chute(0.0);
  sm1.has_canopy_attitude = false;  // an SM1 sample: the canopy fields are not its own
  idl::State state;
  FillIdlState("srv1", "s1", 1, {"drogue"}, SampleWith({sm1}), 1, 0, &state);
  ASSERT_EQ(state.parachutes().size(), 1u);
  const idl::ParachuteState& p = state.parachutes()[0];
  EXPECT_EQ(p.riser_force_N(), sm1.riser_force_N);
  EXPECT_EQ(p.canopy_alpha_deg(), 0.0);
  EXPECT_EQ(p.canopy_roll_deg(), 0.0);
  EXPECT_EQ(p.canopy_pitch_deg(), 0.0);
  EXPECT_EQ(p.canopy_yaw_deg(), 0.0);
  EXPECT_EQ(p.bridle_force_N(), 0.0);
}

TEST(ServerConversionTest, AReusedStateKeepsNoCanopyFieldOfAnEarlierSample) {
  idl::State state;  // one per stream, as the server reuses it
  FillIdlState("srv1", "s1", 1, {"drogue"}, SampleWith({Sm2Chute(0.0)}), 1, 0, &state);
  ASSERT_NE(state.parachutes()[0].canopy_pitch_deg(), 0.0);
  FillIdlState("srv1", "s1", 1, {"drogue"}, SampleWith({sim::ParachuteSample{}}), 2, 0, &state);
  ASSERT_EQ(state.parachutes().size(), 1u);
  EXPECT_EQ(state.parachutes()[0].canopy_alpha_deg(), 0.0);
  EXPECT_EQ(state.parachutes()[0].canopy_pitch_deg(), 0.0);
  EXPECT_EQ(state.parachutes()[0].bridle_force_N(), 0.0);
  EXPECT_EQ(state.parachutes()[0].stage(), -1);
  EXPECT_EQ(state.parachutes()[0].status(), idl::STOWED);
}

TEST(ServerConversionTest, EventsAndInfoCarryTheirRunAndAnAnomalyItsOwnKind) {
  session::SessionInfoView info;
  info.session_id = "s1";
  info.run = 9;
  info.seq = 4;
  session::SessionEvent e;
  e.run = 9;
  e.seq = 17;
  e.name = "anomaly";
  e.kind = protocol::EventKind::kAnomaly;
  e.parachute_name = "drogue";
  e.message = "drogue riser stretched to 612 % strain (more than 50 %) at t = 1.2 s";
  const idl::Event event = ToIdlEvent("srv1", info, e, 1765700000000000000);
  EXPECT_EQ(event.kind(), idl::ANOMALY);
  EXPECT_EQ(event.run(), 9u);
  EXPECT_EQ(event.seq(), 17u);
  EXPECT_EQ(event.parachute_name().to_string(), "drogue");
  // The last enumerator of EventKind, appended: the ones before keep their positions.
  EXPECT_EQ(static_cast<uint32_t>(idl::ANOMALY), 12u);
  EXPECT_EQ(static_cast<uint32_t>(idl::COMMAND_APPLIED), 11u);
  const idl::SessionInfo wire_info = ToIdlSessionInfo("srv1", info, 0);
  EXPECT_EQ(wire_info.run(), 9u);
  EXPECT_EQ(wire_info.seq(), 4u);
}

// A command's result as the reply carries it (the server's command service writes exactly this).
TEST(ServerConversionTest, AReplyCarriesTheCodeTheStateAsStreamedAndTheCatalogEntries) {
  session::CommandResult ok;
  ok.session_id = "s3";
  ok.state = SampleWith({Sm2Chute(0)});
  ok.state_run = 2;
  ok.state_seq = 41;
  ok.state_wall_time_ns = 1765700000000000123;
  ok.parachute_names = {"drogue"};
  session::SessionInfoView info;
  info.session_id = "s3";
  info.run = 2;
  ok.sessions = {info};
  idl::Reply reply;
  reply.request_id("r1");
  FillIdlReply("srv1", ok, 1765700000000000999, &reply);
  EXPECT_EQ(reply.request_id().to_string(), "r1") << "the caller's fields stay";
  EXPECT_EQ(reply.code(), idl::OK);
  EXPECT_EQ(reply.message(), "");
  EXPECT_EQ(reply.session_id().to_string(), "s3");
  ASSERT_EQ(reply.result_state().size(), 1u);
  const idl::State& state = reply.result_state()[0];
  EXPECT_EQ(state.session_id().to_string(), "s3");
  EXPECT_EQ(state.run(), 2u);
  EXPECT_EQ(state.seq(), 41u);
  EXPECT_EQ(state.wall_time_ns(), 1765700000000000123) << "the wall time it was streamed with";
  EXPECT_EQ(state.altitude_m(), 13300.5);
  ASSERT_EQ(state.parachutes().size(), 1u);
  EXPECT_EQ(state.parachutes()[0].name().to_string(), "drogue");
  ASSERT_EQ(reply.sessions().size(), 1u);
  EXPECT_EQ(reply.sessions()[0].wall_time_ns(), 1765700000000000999);

  session::CommandResult refused;
  refused.status = Status(StatusCode::kFailedPrecondition, "session 's3' is FINISHED");
  idl::Reply error;
  error.session_id("s9");
  FillIdlReply("srv1", refused, 0, &error);
  EXPECT_EQ(error.code(), idl::FAILED_PRECONDITION);
  EXPECT_EQ(error.message(), "session 's3' is FINISHED");
  EXPECT_EQ(error.session_id().to_string(), "s9") << "a result without a session keeps the ask's";
  EXPECT_TRUE(error.result_state().empty());
  EXPECT_TRUE(error.sessions().empty());
}

TEST(ServerConversionTest, ACampaignsTextAndProgressCrossTheWire) {
  // CREATE with a campaign: its text reaches the manager whole, through CDR.
  idl::Command command;
  command.kind(idl::CREATE);
  command.session_id("mc");
  const std::string text = "mission: ard.yaml\nruns: 8\nseed: 1\ndispersions: []\n";
  command.campaign_yaml(text);
  idl::CommandPubSubType command_type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      command_type.getSerializedSizeProvider(&command)());
  ASSERT_TRUE(command_type.serialize(&command, &payload));
  idl::Command received;
  ASSERT_TRUE(command_type.deserialize(&payload, &received));
  const StatusOr<session::CommandRequest> request = FromIdlCommand(received);
  ASSERT_TRUE(request.ok());
  EXPECT_EQ(request->campaign_yaml, text);

  session::CampaignProgressView p;
  p.session_id = "mc";
  p.run = 7;
  p.seq = 3;
  p.status = session::SessionStatus::kPaused;
  p.mission_name = "ard";
  p.runs_total = 8;
  p.runs_done = 5;
  p.runs_not_ok = 1;
  p.runs_on_ground = 4;
  p.current_run = 5;
  p.ground_north_mean_m = -120.25;
  p.ground_east_sigma_m = 33.5;
  p.touchdown_v_down_mean_m_s = 11.125;
  p.ellipse_semi_major_m = 410.5;
  p.ellipse_orientation_deg = 37.75;
  p.elapsed_wall_s = 2.5;
  idl::CampaignProgress out = ToIdlCampaignProgress("srv", p, 123);
  idl::CampaignProgressPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t progress(type.getSerializedSizeProvider(&out)());
  ASSERT_TRUE(type.serialize(&out, &progress));
  idl::CampaignProgress in;
  ASSERT_TRUE(type.deserialize(&progress, &in));
  EXPECT_EQ(in.server_id().to_string(), "srv");
  EXPECT_EQ(in.session_id().to_string(), "mc");
  EXPECT_EQ(in.run(), 7u);
  EXPECT_EQ(in.seq(), 3u);
  EXPECT_EQ(in.wall_time_ns(), 123);
  EXPECT_EQ(in.status(), idl::PAUSED);
  EXPECT_EQ(in.mission_name().to_string(), "ard");
  EXPECT_EQ(in.runs_total(), 8u);
  EXPECT_EQ(in.runs_done(), 5u);
  EXPECT_EQ(in.runs_not_ok(), 1u);
  EXPECT_EQ(in.runs_on_ground(), 4u);
  EXPECT_EQ(in.current_run(), 5);
  EXPECT_EQ(in.ground_north_mean_m(), -120.25);
  EXPECT_EQ(in.ground_east_sigma_m(), 33.5);
  EXPECT_EQ(in.touchdown_v_down_mean_m_s(), 11.125);
  EXPECT_EQ(in.ellipse_semi_major_m(), 410.5);
  EXPECT_EQ(in.ellipse_orientation_deg(), 37.75);
  EXPECT_EQ(in.elapsed_wall_s(), 2.5);
}

}  // namespace
}  // namespace parasim::transport
