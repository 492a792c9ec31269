// The recording's events.csv read back (ReadEventsCsv): the events a session emitted, field by
// field; quoting; a torn last line dropped with a warning; anything else an error naming the line.
#include "session/recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "common/error.h"
#include "session/session_manager.h"

namespace parasim::session {
namespace {

struct EventSink : ManagerSink {
  std::mutex mutex;
  std::vector<SessionEvent> events;
  void OnState(const std::string&, uint32_t, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {}
  void OnEvent(const SessionInfoView&, const SessionEvent& event, int64_t) override {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(event);
  }
  void OnInfo(const SessionInfoView&, int64_t) override {}
  void OnDeleted(const std::string&, int64_t) override {}
};

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const std::string kHeader = std::string(kEventsCsvHeader) + "\n";

TEST(RecorderTest, ReadEventsCsvGivesBackEveryEventTheSessionEmitted) {
  const std::string dir = ::testing::TempDir() + "/parasim_recorder_events";
  std::filesystem::remove_all(dir);
  EventSink sink;
  {
    ManagerOptions o;
    o.missions_dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
    o.data_dir = dir;
    SessionManager manager(o, &sink);
    CommandRequest create;
    create.kind = CommandKind::kCreate;
    create.session_id = "ev";
    create.mission_name = "ard";
    create.clock_mode = ClockMode::kLockstep;
    ASSERT_TRUE(manager.Execute(create).status.ok());
    CommandRequest step;
    step.kind = CommandKind::kStep;
    step.session_id = "ev";
    step.step_samples = 2000;  // 20 s: the drogue's snatch, inflation and peak load
    ASSERT_TRUE(manager.Execute(step).status.ok());
    manager.Stop();
  }
  std::vector<std::string> runs;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/ev")) {
    runs.push_back(e.path().string());
  }
  ASSERT_EQ(runs.size(), 1u);
  const RecordedEvents read = ReadEventsCsv(runs[0] + "/events.csv");
  EXPECT_TRUE(read.warnings.empty());
  std::lock_guard<std::mutex> lock(sink.mutex);
  ASSERT_GE(sink.events.size(), 5u);
  ASSERT_EQ(read.events.size(), sink.events.size());
  bool some_parachute = false;
  for (size_t i = 0; i < read.events.size(); ++i) {
    const RecordedEvent& r = read.events[i];
    const SessionEvent& e = sink.events[i];
    EXPECT_EQ(r.seq, e.seq);
    EXPECT_EQ(r.name, e.name);
    EXPECT_EQ(r.parachute, e.parachute_name);
    EXPECT_EQ(r.message, e.message);
    EXPECT_NEAR(r.sim_time_s, e.sim_time_s, 5e-7);  // 6 decimals
    EXPECT_NEAR(r.altitude_m, e.altitude_m, 1e-8 * std::abs(e.altitude_m) + 1e-9);
    EXPECT_NEAR(r.riser_force_N, e.riser_force_N, 1e-8 * std::abs(e.riser_force_N) + 1e-9);
    EXPECT_GT(r.wall_time_ns, 0);
    if (e.kind == EventKind::kParachuteDeployed) {
      EXPECT_EQ(r.kind, "parachute_deployed");
      some_parachute = true;
    }
    if (e.kind == EventKind::kTimelineEvent) {
      EXPECT_EQ(r.kind, "timeline") << r.name;
    }
  }
  EXPECT_TRUE(some_parachute);
}

TEST(RecorderTest, ReadEventsCsvUnquotesFieldsWithCommasAndQuotes) {
  const std::string path =
      WriteFile("parasim_events_quoted.csv",
                kHeader + "7,1.500000,123,\"a, \"\"b\"\"\",command,\"\",100,2,3,4,\"x,y\"\n" +
                    "8,2.000000,124,\"\",fault,\"main\",-1e-07,0,0,0,\"\"\n");
  const RecordedEvents read = ReadEventsCsv(path);
  ASSERT_EQ(read.events.size(), 2u);
  EXPECT_EQ(read.events[0].seq, 7u);
  EXPECT_EQ(read.events[0].sim_time_s, 1.5);
  EXPECT_EQ(read.events[0].wall_time_ns, 123);
  EXPECT_EQ(read.events[0].name, "a, \"b\"");
  EXPECT_EQ(read.events[0].kind, "command");
  EXPECT_EQ(read.events[0].parachute, "");
  EXPECT_EQ(read.events[0].altitude_m, 100.0);
  EXPECT_EQ(read.events[0].riser_force_N, 4.0);
  EXPECT_EQ(read.events[0].message, "x,y");
  EXPECT_EQ(read.events[1].parachute, "main");
  EXPECT_EQ(read.events[1].altitude_m, -1e-7);
  EXPECT_EQ(read.events[1].message, "");
}

TEST(RecorderTest, ReadEventsCsvDropsATornLastLineWithAWarning) {
  const std::string whole = "1,0.000000,5,\"mortar_fire\",timeline,\"\",13994,170,0.68,0,\"\"\n";
  const std::string path =
      WriteFile("parasim_events_torn.csv", kHeader + whole + "2,3.340000,6,\"drogue_sn");
  const RecordedEvents read = ReadEventsCsv(path);
  ASSERT_EQ(read.events.size(), 1u);
  EXPECT_EQ(read.events[0].name, "mortar_fire");
  ASSERT_EQ(read.warnings.size(), 1u);
  EXPECT_NE(read.warnings[0].find(":3: the last line has no end of line"), std::string::npos)
      << read.warnings[0];
  // The same row whole reads, with no warning; a header alone is an empty recording.
  EXPECT_TRUE(
      ReadEventsCsv(WriteFile("parasim_events_whole.csv", kHeader + whole)).warnings.empty());
  EXPECT_TRUE(ReadEventsCsv(WriteFile("parasim_events_header.csv", kHeader)).events.empty());
}

TEST(RecorderTest, ReadEventsCsvNamesTheLineAndColumnOfAnythingElse) {
  auto message = [](const std::string& name, const std::string& text) -> std::string {
    try {
      ReadEventsCsv(WriteFile(name, text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message("parasim_events_e1.csv", "").find(": empty file"), std::string::npos);
  EXPECT_NE(message("parasim_events_e2.csv", "time_s,north_m\n1,2\n")
                .find(":1: not a recording's events.csv"),
            std::string::npos);
  const std::string row = "1,0.000000,5,\"m\",timeline,\"\",1,2,3,4,\"\"\n";
  EXPECT_NE(
      message("parasim_events_e3.csv", kHeader + row + "2,0.1,5,\"m\",timeline,\"\",1\n" + row)
          .find(":3: expected 11 fields, got 7"),
      std::string::npos);
  EXPECT_NE(
      message("parasim_events_e4.csv", kHeader + "2,zero,5,\"m\",timeline,\"\",1,2,3,4,\"\"\n")
          .find(":2: sim_time_s: not a number: 'zero'"),
      std::string::npos);
  EXPECT_NE(message("parasim_events_e5.csv", kHeader + "-2,0,5,\"m\",timeline,\"\",1,2,3,4,\"\"\n")
                .find(":2: seq: not an integer"),
            std::string::npos);
  EXPECT_NE(message("parasim_events_e6.csv", kHeader + "2,0,5,\"m,timeline,\"\",1,2,3,4,\"\"\n")
                .find(":2: a quoted field is not closed"),
            std::string::npos);
  EXPECT_NE(message("parasim_events_e7.csv", kHeader + "2,0,5,\"m\"x,timeline,\"\",1,2,3,4,\"\"\n")
                .find(":2: a quoted field is not closed"),
            std::string::npos);
  EXPECT_NE(message("parasim_events_e8.csv", kHeader + "2,0,5,\"m\",,\"\",1,2,3,4,\"\"\n")
                .find(":2: kind: no event kind"),
            std::string::npos);
}

}  // namespace
}  // namespace parasim::session
