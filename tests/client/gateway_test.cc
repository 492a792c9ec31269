// parasim-gateway's parts without a network: the dictionary generated from the IDL and the
// missions, the Hub's latest values and bounded history, and the recordings read back.
// The references are independent of the code under test: the protocol tables of
// server/common/protocol.h (which a test of their own checks against the IDL), the client
// library's sample structs, and files written here by hand.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "common/protocol.h"
#include "gateway/dictionary.h"
#include "gateway/hub.h"
#include "gateway/recordings.h"
#include "test_utilities/run_command.h"

namespace parasim::gateway {
namespace {

namespace fs = std::filesystem;

IdlModule Idl() {
  StatusOr<IdlModule> idl = ParseIdl(EmbeddedIdl());
  EXPECT_TRUE(idl.ok()) << idl.status().ToString();
  return *idl;
}

std::vector<MissionFacts> Missions() {
  auto m = ReadMissionsDir(std::string(PARASIM_SOURCE_DIR) + "/config/missions");
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return *m;
}

template <typename Enum>
void ExpectEnumMatchesProtocol(const IdlModule& idl, const std::string& name) {
  ASSERT_EQ(idl.enums.count(name), 1u) << name;
  const auto& list = idl.enums.at(name);
  ASSERT_EQ(list.size(), protocol::kCount<Enum>) << name;
  for (std::size_t i = 0; i < list.size(); ++i) {
    EXPECT_EQ(list[i].name, protocol::IdlName(static_cast<Enum>(i))) << name << " " << i;
  }
}

TEST(GatewayDictionaryTest, IdlEnumerationsAreTheProtocolTables) {
  const IdlModule idl = Idl();
  ExpectEnumMatchesProtocol<protocol::ParachuteStatus>(idl, "ParachuteStatus");
  ExpectEnumMatchesProtocol<protocol::ClockMode>(idl, "ClockMode");
  ExpectEnumMatchesProtocol<protocol::SessionStatus>(idl, "SessionStatus");
  ExpectEnumMatchesProtocol<protocol::EventKind>(idl, "EventKind");
  ExpectEnumMatchesProtocol<protocol::CommandKind>(idl, "CommandKind");  // "_SET" is SET
  ExpectEnumMatchesProtocol<protocol::UntilKind>(idl, "UntilKind");
  EXPECT_EQ(idl.enums.at("ParachuteStatus")[0].comment, "packed, no drag");
  // A comment continued on the next line is one description.
  const std::vector<IdlEnumerator>& kinds = idl.enums.at("EventKind");
  const auto anomaly = std::find_if(kinds.begin(), kinds.end(),
                                    [](const IdlEnumerator& e) { return e.name == "ANOMALY"; });
  ASSERT_NE(anomaly, kinds.end());
  EXPECT_NE(anomaly->comment.find("not to be trusted"), std::string::npos) << anomaly->comment;
}

TEST(GatewayDictionaryTest, StateFieldsKeysAndContinuedComments) {
  const IdlModule idl = Idl();
  const auto& state = idl.structs.at("State");
  ASSERT_GE(state.size(), 3u);
  EXPECT_EQ(state[0].name, "server_id");
  EXPECT_TRUE(state[0].key);
  EXPECT_EQ(state[0].type, "string<64>");
  EXPECT_FALSE(state[2].key);
  const auto& chute = idl.structs.at("ParachuteState");
  const auto alpha = std::find_if(chute.begin(), chute.end(),
                                  [](const IdlField& f) { return f.name == "canopy_alpha_deg"; });
  ASSERT_NE(alpha, chute.end());
  EXPECT_NE(alpha->comment.find("in [0, 180]"), std::string::npos) << alpha->comment;
}

TEST(GatewayDictionaryTest, MalformedIdlIsRefusedWithTheLine) {
  StatusOr<IdlModule> bad = ParseIdl("module m {\nstruct S {\n  double x\n};\n};\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("line 3"), std::string::npos) << bad.status().message();
  EXPECT_FALSE(BuildDictionary(IdlModule{}, {}).ok());
}

TEST(GatewayDictionaryTest, EveryStreamedFieldIsAPointWithItsUnit) {
  const IdlModule idl = Idl();
  auto d = BuildDictionary(idl, Missions());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  // Every non-key State field but the parachute sequence.
  for (const IdlField& f : idl.structs.at("State")) {
    if (f.key || f.type.rfind("sequence", 0) == 0) continue;
    const Point* p = d->Find(f.name);
    ASSERT_NE(p, nullptr) << f.name;
    EXPECT_EQ(p->stream, "state");
  }
  // Every ParachuteState field but the name, for each parachute of the ARD mission.
  for (const char* chute : {"drogue", "main"}) {
    for (const IdlField& f : idl.structs.at("ParachuteState")) {
      if (f.name == "name") continue;
      const Point* p = d->Find(std::string(chute) + "." + f.name);
      ASSERT_NE(p, nullptr) << chute << "." << f.name;
      EXPECT_EQ(p->parachute, chute);
      // Every mission of the folder with such a parachute: ARD and its hardware-in-the-loop twin.
      EXPECT_NE(std::find(p->missions.begin(), p->missions.end(), "ARD"), p->missions.end());
    }
  }
  EXPECT_EQ(d->Find("altitude_m")->unit, "m");
  EXPECT_EQ(d->Find("v_down_m_s")->unit, "m/s");
  EXPECT_EQ(d->Find("p_deg_s")->unit, "deg/s");
  EXPECT_EQ(d->Find("drogue.drag_area_m2")->unit, "m²");
  EXPECT_EQ(d->Find("main.riser_force_N")->unit, "N");
  EXPECT_EQ(d->Find("load_factor_g")->unit, "g");
  EXPECT_EQ(d->Find("e0")->unit, "");
  EXPECT_EQ(d->Find("drogue.status")->type, "enum");
  EXPECT_EQ(d->Find("drogue.status")->enumeration, "ParachuteStatus");
  EXPECT_EQ(d->Find("drogue.stage")->type, "int16");
  EXPECT_EQ(d->Find("events.kind")->enumeration, "EventKind");
  EXPECT_EQ(d->Find("info.status")->enumeration, "SessionStatus");
  EXPECT_EQ(d->Find("events.message")->type, "string");
  EXPECT_EQ(d->Find("nonexistent"), nullptr);
  // The altitude range is the missions' (config/missions/ard.yaml: 13994 m to the ground at 0).
  ASSERT_TRUE(d->Find("altitude_m")->range.has_value());
  EXPECT_EQ(d->Find("altitude_m")->range->max, 13994.0);
  EXPECT_EQ(d->Find("altitude_m")->range->min, 0.0);
  EXPECT_EQ(d->Find("e2")->range->min, -1.0);
  EXPECT_EQ(d->Find("drogue.canopy_alpha_deg")->range->max, 180.0);
}

TEST(GatewayDictionaryTest, JsonHasEnumerationsByNameAndEveryPoint) {
  auto d = BuildDictionary(Idl(), Missions());
  ASSERT_TRUE(d.ok());
  const nlohmann::json j = nlohmann::json::parse(DictionaryJson(*d));
  EXPECT_EQ(j["format"], "parasim-dictionary");
  EXPECT_EQ(j["points"].size(), d->points.size());
  const auto& status = j["enumerations"]["ParachuteStatus"];
  ASSERT_EQ(status.size(), 4u);
  EXPECT_EQ(status[2]["value"], 2);
  EXPECT_EQ(status[2]["name"], "OPEN");
  std::set<std::string> keys;
  for (const auto& p : j["points"]) EXPECT_TRUE(keys.insert(p["key"].get<std::string>()).second);
}

TEST(GatewayHubTest, RowLayoutCoversTheDictionarysStatePoints) {
  auto d = BuildDictionary(Idl(), Missions());
  ASSERT_TRUE(d.ok());
  const auto layout = RowLayout::For({"drogue", "main"});
  for (const Point& p : d->points) {
    if (p.stream != "state") continue;
    if (p.key == "run" || p.key == "seq" || p.key == "wall_time_ns") continue;  // sample fields
    EXPECT_GE(layout->Column(p.key), 0) << p.key;
  }
  EXPECT_EQ(layout->keys.size(),
            RowLayout::StateKeys().size() + 2 * RowLayout::ParachuteKeys().size());
}

client::StateSample Sample(const std::string& session, std::uint32_t run, std::uint64_t seq) {
  client::StateSample s;
  s.server_id = "srv";
  s.session_id = session;
  s.run = run;
  s.seq = seq;
  s.sim_time_s = 0.02 * static_cast<double>(seq);
  s.wall_time_ns = 1'000'000'000 * static_cast<std::int64_t>(seq);
  s.altitude_m = 10000.0 - static_cast<double>(seq);
  s.v_down_m_s = 55.5;
  s.load_factor_g = 3.25;
  client::ParachuteState p;
  p.name = "drogue";
  p.stage = 1;
  p.status = client::ParachuteStatus::kOpen;
  p.riser_force_N = 12345.0;
  p.bridle_force_N = 7.0;
  s.parachutes.push_back(p);
  return s;
}

TEST(GatewayHubTest, RowHoldsEachFieldInItsColumn) {
  const client::StateSample s = Sample("s1", 1, 7);
  const auto layout = RowLayout::For({"drogue", "main"});
  const StateRow row = ToRow(s, *layout);
  EXPECT_EQ(row.values[layout->Column("altitude_m")], s.altitude_m);
  EXPECT_EQ(row.values[layout->Column("v_down_m_s")], 55.5);
  EXPECT_EQ(row.values[layout->Column("load_factor_g")], 3.25);
  EXPECT_EQ(row.values[layout->Column("sim_time_s")], s.sim_time_s);
  EXPECT_EQ(row.values[layout->Column("drogue.status")], 2.0);  // OPEN
  EXPECT_EQ(row.values[layout->Column("drogue.stage")], 1.0);
  EXPECT_EQ(row.values[layout->Column("drogue.riser_force_N")], 12345.0);
  EXPECT_EQ(row.values[layout->Column("drogue.bridle_force_N")], 7.0);
  EXPECT_TRUE(std::isnan(row.values[layout->Column("main.riser_force_N")]));  // not in the sample
}

TEST(GatewayHubTest, LatestValuesByVersionAndBoundedHistory) {
  HubOptions o;
  o.history_samples = 10;
  Hub hub(o);
  for (std::uint64_t i = 1; i <= 25; ++i) hub.OnState(Sample("s1", 1, i));
  hub.OnState(Sample("s2", 1, 1));
  const KeyExpr all("parasim/**");
  auto changed = hub.StatesChanged(all, 0);
  ASSERT_EQ(changed.size(), 2u);
  const std::uint64_t v = std::max(changed[0].version, changed[1].version);
  EXPECT_TRUE(hub.StatesChanged(all, v).empty());  // nothing new since
  hub.OnState(Sample("s1", 1, 26));
  auto newer = hub.StatesChanged(all, v);
  ASSERT_EQ(newer.size(), 1u);
  EXPECT_EQ(newer[0].row.seq, 26u);  // only the newest: 25 was superseded, never queued
  EXPECT_EQ(hub.StatesChanged(KeyExpr("parasim/srv/s2/state"), 0).size(), 1u);
  EXPECT_TRUE(hub.StatesChanged(KeyExpr("parasim/other/*/state"), 0).empty());

  auto h = hub.StateHistory("srv", "s1", 0, std::numeric_limits<std::int64_t>::max());
  ASSERT_EQ(h.rows.size(), 10u);
  EXPECT_EQ(h.rows.front().seq, 17u);
  EXPECT_EQ(h.rows.back().seq, 26u);
  auto window = hub.StateHistory("srv", "s1", 20'000'000'000, 22'000'000'000);
  ASSERT_EQ(window.rows.size(), 3u);
  EXPECT_EQ(window.rows.front().seq, 20u);
  // A new run replaces the old one's history.
  hub.OnState(Sample("s1", 2, 27));
  EXPECT_EQ(hub.StateHistory("srv", "s1", 0, std::numeric_limits<std::int64_t>::max()).rows.size(),
            1u);
  client::SessionGone gone;
  gone.server_id = "srv";
  gone.session_id = "s1";
  gone.disposed = true;
  hub.OnSessionGone(gone);
  EXPECT_FALSE(hub.Knows("srv", "s1"));
  EXPECT_TRUE(hub.Knows("srv", "s2"));
}

TEST(GatewayHubTest, EventCursorCountsWhatASlowReaderLost) {
  HubOptions o;
  o.event_log = 5;
  Hub hub(o);
  std::uint64_t cursor = hub.EventCursor();
  for (std::uint64_t i = 1; i <= 8; ++i) {
    client::EventSample e;
    e.server_id = "srv";
    e.session_id = "s1";
    e.run = 1;
    e.seq = i;
    e.name = "e" + std::to_string(i);
    hub.OnEvent(e);
    if (i == 8) hub.OnEvent(e);  // a repeated sample (transient-local) is not logged twice
  }
  std::uint64_t lost = 0;
  auto events = hub.EventsSince(KeyExpr("parasim/srv/*/events"), &cursor, 100, &lost);
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(lost, 3u);
  EXPECT_EQ(events.front().name, "e4");
  EXPECT_TRUE(hub.EventsSince(KeyExpr("parasim/**"), &cursor, 100, &lost).empty());
}

TEST(GatewayRecordingsTest, WallTimeFromAnchors) {
  const std::vector<WallAnchor> a = {{10.0, 1'000'000'000}, {20.0, 3'000'000'000}};
  EXPECT_EQ(EstimateWallTime(a, 15.0, 1.0), 2'000'000'000);  // interpolated
  EXPECT_EQ(EstimateWallTime(a, 5.0, 1.0), 1'000'000'000 - 5'000'000'000);
  EXPECT_EQ(EstimateWallTime(a, 30.0, 10.0), 3'000'000'000 + 1'000'000'000);  // at the scale
}

TEST(GatewayRecordingsTest, ReadsAHandWrittenRunFolder) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("gateway_rec_" + std::to_string(::getpid())) / "s1" /
                       "20261224T010203Z-run-4";
  fs::create_directories(dir);
  std::ofstream(dir / "session.yaml") << "session_id: s1\nrun: 4\nclock_mode: REAL_TIME\n"
                                         "time_scale: 2\n";
  std::ofstream(dir / "events.csv")
      << "seq,sim_time_s,wall_time_ns,name,kind,parachute,altitude_m,airspeed_m_s,load_factor_g,"
         "riser_force_N,message\n"
         "1,0.000000,1000000000,\"mortar_fire\",timeline,\"\",1000,50,1,0,\"a, quoted "
         "\"\"message\"\"\"\n"
         "2,1.000000,1500000000,\"drogue.deployed\",parachute_deployed,\"drogue\",990,50,1,0,"
         "\"\"\n";
  std::ofstream(dir / "state.csv")
      << "time_s,altitude_m,airspeed_m_s,drogue.status,drogue.stage,drogue.riser_force_N\n"
         "0,1000,50,stowed,-1,0\n"
         "0.5,995,50,stowed,-1,0\n"
         "1,990,50,inflating,0,100\n"
         "3,970,49,open,0,2000\n"
         "3.5,96";  // cut short by a kill
  auto runs = ListRuns((dir.parent_path().parent_path()).string(), "s1");
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ((*runs)[0].run, 4u);
  EXPECT_FALSE(ListRuns(dir.string(), "../x").ok());
  auto r = ReadRun((*runs)[0], "srv", "s1", {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->rows.size(), 4u);
  EXPECT_EQ(r->warnings.size(), 1u);
  const auto& l = *r->layout;
  EXPECT_EQ(r->rows[2].values[l.Column("drogue.status")], 1.0);  // inflating
  EXPECT_EQ(r->rows[3].values[l.Column("drogue.status")], 2.0);  // open
  EXPECT_EQ(r->rows[3].values[l.Column("drogue.riser_force_N")], 2000.0);
  EXPECT_EQ(r->rows[3].values[l.Column("altitude_m")], 970.0);
  EXPECT_TRUE(std::isnan(r->rows[0].values[l.Column("v_down_m_s")]));  // no such column
  // Wall times: between the events interpolated, after them at the time scale 2.
  EXPECT_EQ(r->rows[0].wall_time_ns, 1'000'000'000);
  EXPECT_EQ(r->rows[1].wall_time_ns, 1'250'000'000);
  EXPECT_EQ(r->rows[3].wall_time_ns, 1'500'000'000LL + 1'000'000'000LL);
  ASSERT_EQ(r->events.size(), 2u);
  EXPECT_EQ(r->events[0].message, "a, quoted \"message\"");
  EXPECT_EQ(r->events[1].kind, client::EventKind::kParachuteDeployed);
  EXPECT_EQ(r->events[1].parachute_name, "drogue");
  EXPECT_EQ(r->events[1].run, 4u);
}

TEST(GatewayCliTest, BadFlagsAreBadUsageWithAMessage) {
  struct Case {
    const char* flags;
    const char* message;
  };
  const Case cases[] = {
      {"--max-connections 0",
       "--max-connections: `0` is not allowed: a finite number greater than 0"},
      // CLI11 alone read -5 into the unsigned limit as 2^64 - 5.
      {"--max-connections -5", "--max-connections: `-5` is not allowed"},
      {"--idle-timeout nan", "--idle-timeout: `nan` is not allowed"},
      {"--www /no/such/folder", "--www: Directory does not exist: /no/such/folder"},
      {"--no-such-flag", "--no-such-flag"},  // CLI11's exit code was 109
  };
  for (const Case& c : cases) {
    const testing::CommandResult r =
        testing::RunCommand(PARASIM_GATEWAY, std::string("--loopback --port 0 ") + c.flags);
    EXPECT_EQ(r.exit_code, 2) << c.flags << ": " << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.flags << ": " << r.output;
  }
}

}  // namespace
}  // namespace parasim::gateway
