// CHECKPOINT and RESTORE end to end, and the sessions a killed server offers back: the real
// parasim-server as a separate process over DDS on loopback, driven by the client library, on a
// DDS domain of its own (docs/checkpoints.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "integration/client_support.h"
#include "parasim/client/parasim_client.h"
#include "process.h"
#include "session/recorder.h"
#include "sim/checkpoint.h"
#include "test_utilities/text_files.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ClockMode;
using client::CreateRequest;
using client::RestoreRequest;
using client::SessionStatus;

const std::string kServerExe = PARASIM_SERVER_EXE;

struct Server {
  std::string id;
  int domain = 0;
  std::string data_dir;
  std::unique_ptr<testing::Process> process;
};

Server StartServer(const std::string& id, int domain, bool keep_data,
                   const std::vector<std::string>& extra = {}, int lifetime = 0) {
  Server s;
  s.id = id;
  s.domain = domain;
  s.data_dir = ::testing::TempDir() + "/parasim_cr_" + id;
  if (!keep_data) std::filesystem::remove_all(s.data_dir);
  std::vector<std::string> argv = {
      kServerExe, "--loopback", "--domain", std::to_string(domain), "--server-id",
      id,         "--data-dir", s.data_dir, "--log-level",          "info"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  s.process = std::make_unique<testing::Process>(
      argv, ::testing::TempDir() + "/parasim_cr_" + id + "_" + std::to_string(lifetime) + ".log");
  EXPECT_TRUE(s.process->WaitForLog("ready", 20s)) << s.process->Log();
  return s;
}

using testing::Must;

std::unique_ptr<Client> MakeClient(const Server& server) {
  return testing::ConnectedClient(server.domain, server.id, "cr");
}

CreateRequest Lockstep(const std::string& id, const std::string& model = "sm1") {
  CreateRequest c;
  c.session_id = id;
  c.mission_name = "ard";
  c.model = model;
  c.clock_mode = ClockMode::kLockstep;
  return c;
}

using parasim::test::ReadFile;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// The run folder of run `run` (under data_dir/<session>).
std::string RunFolder(const std::string& data_dir, uint32_t run) {
  StatusOr<session::RecordedRun> r = session::FindRecordedRun(data_dir, run);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? r->folder : std::string();
}

// Every field of two states, compared bit for bit (EXPECT_EQ on doubles is exact).
void ExpectSameState(const client::StateSample& a, const client::StateSample& b) {
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  const double fa[] = {a.north_m,      a.east_m,     a.altitude_m,   a.v_north_m_s,
                       a.v_east_m_s,   a.v_down_m_s, a.airspeed_m_s, a.e0,
                       a.e1,           a.e2,         a.e3,           a.roll_deg,
                       a.pitch_deg,    a.yaw_deg,    a.p_deg_s,      a.q_deg_s,
                       a.r_deg_s,      a.alpha_deg,  a.beta_deg,     a.flight_path_deg,
                       a.load_factor_g};
  const double fb[] = {b.north_m,      b.east_m,     b.altitude_m,   b.v_north_m_s,
                       b.v_east_m_s,   b.v_down_m_s, b.airspeed_m_s, b.e0,
                       b.e1,           b.e2,         b.e3,           b.roll_deg,
                       b.pitch_deg,    b.yaw_deg,    b.p_deg_s,      b.q_deg_s,
                       b.r_deg_s,      b.alpha_deg,  b.beta_deg,     b.flight_path_deg,
                       b.load_factor_g};
  for (size_t i = 0; i < std::size(fa); ++i) EXPECT_EQ(fa[i], fb[i]) << "field " << i;
  ASSERT_EQ(a.parachutes.size(), b.parachutes.size());
  for (size_t i = 0; i < a.parachutes.size(); ++i) {
    const client::ParachuteState &p = a.parachutes[i], &q = b.parachutes[i];
    EXPECT_EQ(p.stage, q.stage);
    EXPECT_EQ(p.status, q.status);
    EXPECT_EQ(p.drag_area_m2, q.drag_area_m2);
    EXPECT_EQ(p.drag_N, q.drag_N);
    EXPECT_EQ(p.riser_force_N, q.riser_force_N);
    EXPECT_EQ(p.canopy_alpha_deg, q.canopy_alpha_deg);
    EXPECT_EQ(p.canopy_roll_deg, q.canopy_roll_deg);
    EXPECT_EQ(p.canopy_pitch_deg, q.canopy_pitch_deg);
    EXPECT_EQ(p.canopy_yaw_deg, q.canopy_yaw_deg);
    EXPECT_EQ(p.bridle_force_N, q.bridle_force_N);
  }
}

// The state.csv rows of `later` (a restored run, its first row the checkpoint's sample) are the
// rows of `earlier` from that sample on, character for character: every number in them is the
// shortest text that reads back as the same double, so equal text is equal bits. Returns how
// many rows were compared.
size_t ExpectRowsContinue(const std::string& earlier_csv, const std::string& later_csv) {
  const std::vector<std::string> a = Lines(ReadFile(earlier_csv));
  const std::vector<std::string> b = Lines(ReadFile(later_csv));
  EXPECT_GE(a.size(), 2u) << earlier_csv;
  EXPECT_GE(b.size(), 2u) << later_csv;
  if (a.size() < 2 || b.size() < 2) return 0;
  EXPECT_EQ(a[0], b[0]) << "the same columns";
  const auto first = std::find(a.begin() + 1, a.end(), b[1]);
  EXPECT_NE(first, a.end()) << "the restored run's first row (" << b[1]
                            << ") is not a row of the earlier run";
  if (first == a.end()) return 0;
  size_t compared = 0;
  for (auto i = first, j = b.begin() + 1; i != a.end() && j != b.end(); ++i, ++j) {
    EXPECT_EQ(*i, *j) << "row " << compared << " after the checkpoint";
    ++compared;
    if (*i != *j) break;
  }
  return compared;
}

TEST(CheckpointRestoreTest, ARestoredCheckpointGoesOnBitIdenticallyToTheRunThatTookIt) {
  const std::string id = "crb" + std::to_string(getpid());
  Server server = StartServer(id, testing::TestDomain(110), false);
  auto c = MakeClient(server);
  for (const std::string model : {"sm1", "sm2"}) {
    SCOPED_TRACE(model);
    const std::string original = "orig_" + model, copy = "copy_" + model;
    Must(c->Create(Lockstep(original, model)));
    // t1 = 3.5 s: the drogue's first stage is filling (the inflation watch and its peak, the
    // fill's end, the timeline's next events are all in the checkpoint).
    Must(c->RunUntilTime(original, 3.5, 30s));
    const client::ReplyResult checkpointed = Must(c->Checkpoint(original));
    ASSERT_TRUE(checkpointed.result_state.has_value());
    const uint32_t run = checkpointed.result_state->run;
    const double t1 = checkpointed.result_state->sim_time_s;
    EXPECT_NEAR(t1, 3.5, 0.011);
    EXPECT_TRUE(
        std::filesystem::is_regular_file(RunFolder(server.data_dir, run) + "/checkpoint.txt"));
    // The original goes on, uninterrupted, to t2 = 40 s (the drogue's disreef, its peaks).
    const client::ReplyResult straight = Must(c->RunUntilTime(original, 40, 60s));
    ASSERT_TRUE(straight.result_state.has_value());

    RestoreRequest restore;
    restore.session_id = copy;
    restore.restore_run = run;
    const client::ReplyResult restored = Must(c->Restore(restore));
    ASSERT_EQ(restored.sessions.size(), 1u);
    EXPECT_EQ(restored.sessions[0].status, SessionStatus::kPaused);
    EXPECT_EQ(restored.sessions[0].model, model);
    EXPECT_EQ(restored.sessions[0].clock_mode, ClockMode::kLockstep);
    EXPECT_GT(restored.sessions[0].run, straight.result_state->run) << "a new run";
    ASSERT_TRUE(restored.result_state.has_value());
    ExpectSameState(*restored.result_state, *checkpointed.result_state);  // at t1 exactly

    const client::ReplyResult continued = Must(c->RunUntilTime(copy, 40, 60s));
    ASSERT_TRUE(continued.result_state.has_value());
    ExpectSameState(*continued.result_state, *straight.result_state);
    // And every sample in between, from the two recordings.
    const size_t rows =
        ExpectRowsContinue(RunFolder(server.data_dir, run) + "/state.csv",
                           RunFolder(server.data_dir, restored.sessions[0].run) + "/state.csv");
    EXPECT_GT(rows, 3000u) << "36.5 s at the mission's 100 Hz";
    std::printf("%s: %zu rows after the checkpoint at %.2f s equal, character for character\n",
                model.c_str(), rows, t1);
    // The restored run's session.yaml names the run it continues.
    const StatusOr<session::RecordedRun> recorded =
        session::FindRecordedRun(server.data_dir, restored.sessions[0].run);
    ASSERT_TRUE(recorded.ok()) << recorded.status().ToString();
    EXPECT_EQ(recorded->restored_from_run, run);
    Must(c->Delete(original));
    Must(c->Delete(copy));
  }
  server.process->Terminate();
  EXPECT_TRUE(server.process->Wait(20s).has_value());
}

TEST(CheckpointRestoreTest, ACheckpointOfAnotherMissionAndOtherBadRestoresAreRefusedClearly) {
  const std::string id = "crr" + std::to_string(getpid());
  Server server = StartServer(id, testing::TestDomain(111), false);
  auto c = MakeClient(server);
  Must(c->Create(Lockstep("ard1")));
  Must(c->Step("ard1", 200));
  const client::ReplyResult checkpointed = Must(c->Checkpoint("ard1"));
  ASSERT_TRUE(checkpointed.result_state.has_value());
  const uint32_t run = checkpointed.result_state->run;

  // ARD's checkpoint with the ballistic mission: refused, naming both missions.
  RestoreRequest other;
  other.session_id = "wrong";
  other.restore_run = run;
  other.mission_name = "ballistic";
  StatusOr<client::ReplyResult> r = c->Restore(other);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->code, StatusCode::kInvalidArgument) << r->message;
  EXPECT_NE(r->message.find("belongs to mission 'ARD'"), std::string::npos) << r->message;
  EXPECT_NE(r->message.find("not to mission 'ballistic'"), std::string::npos) << r->message;
  EXPECT_NE(r->message.find("fnv1a64:"), std::string::npos) << r->message;
  // Nothing was created under that id.
  r = c->GetSession("wrong");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->code, StatusCode::kNotFound);

  // No such run; no run named; a run without a checkpoint; an id in use.
  RestoreRequest bad;
  bad.restore_run = 99999;
  r = c->Restore(bad);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->code, StatusCode::kNotFound) << r->message;
  EXPECT_NE(r->message.find("99999"), std::string::npos) << r->message;
  bad.restore_run = 0;
  r = c->Restore(bad);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->code, StatusCode::kInvalidArgument) << r->message;
  const client::ReplyResult plain = Must(c->Create(Lockstep("plain")));
  bad.restore_run = plain.sessions.at(0).run;
  r = c->Restore(bad);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->code, StatusCode::kNotFound) << r->message;
  EXPECT_NE(r->message.find("no checkpoint"), std::string::npos) << r->message;
  bad.session_id = "plain";
  bad.restore_run = run;
  r = c->Restore(bad);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->code, StatusCode::kAlreadyExists) << r->message;

  // CHECKPOINT of a finished run: nothing to go on from.
  CreateRequest afap = Lockstep("done");
  afap.mission_name = "ballistic";
  Must(c->Create(afap));
  Must(c->RunUntilAltitude("done", -1e9, 60s));
  r = c->Checkpoint("done");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->code, StatusCode::kFailedPrecondition) << r->message;

  // The good restore still works after all that.
  RestoreRequest good;
  good.session_id = "ard2";
  good.restore_run = run;
  const client::ReplyResult restored = Must(c->Restore(good));
  ASSERT_TRUE(restored.result_state.has_value());
  ExpectSameState(*restored.result_state, *checkpointed.result_state);
  server.process->Terminate();
  EXPECT_TRUE(server.process->Wait(20s).has_value());
}

// Every file below a run folder, with its bytes.
std::map<std::string, std::string> Snapshot(const std::string& folder) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(folder)) {
    if (e.is_regular_file()) out[e.path().string()] = ReadFile(e.path().string());
  }
  return out;
}

const client::SessionInfoSample* Listed(const client::ReplyResult& list, const std::string& id) {
  for (const client::SessionInfoSample& s : list.sessions) {
    if (s.session_id == id) return &s;
  }
  return nullptr;
}

TEST(CheckpointRestoreTest, AKilledServerOffersItsSessionsBackAtTheirLastCheckpoint) {
  const std::string id = "crk" + std::to_string(getpid());
  const int domain = testing::TestDomain(112);
  const std::vector<std::string> every_5s = {"--checkpoint-interval", "5"};
  std::map<std::string, uint32_t> old_run;
  std::map<std::string, std::string> old_files;
  {
    Server server = StartServer(id, domain, false, every_5s, 1);
    auto c = MakeClient(server);
    CreateRequest rt;
    rt.session_id = "rt";
    rt.mission_name = "ard";
    rt.clock_mode = ClockMode::kRealTime;
    rt.time_scale = 8;
    old_run["rt"] = Must(c->Create(rt)).sessions.at(0).run;
    old_run["ls"] = Must(c->Create(Lockstep("ls"))).sessions.at(0).run;
    Must(c->RunUntilTime("ls", 23, 30s));  // checkpoints at 5, 10, 15, 20 s
    Must(c->Start("rt"));
    // Killed mid-run, once the real-time session is past a few checkpoints.
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    double t = 0;
    while (t < 17 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(100ms);
      StatusOr<client::ReplyResult> g = c->GetSession("rt");
      if (g.ok() && g->result_state) t = g->result_state->sim_time_s;
    }
    ASSERT_GE(t, 17) << "the real-time session did not get past 17 s within 20 s";
    server.process->Kill();
    ASSERT_TRUE(server.process->Wait(20s).has_value());
  }
  std::map<std::string, double> checkpoint_time;
  for (const auto& [session_id, run] : old_run) {
    const std::string folder = RunFolder(::testing::TempDir() + "/parasim_cr_" + id, run);
    const std::map<std::string, std::string> files = Snapshot(folder);
    old_files.insert(files.begin(), files.end());
    StatusOr<sim::SimulationState> state =
        sim::DecodeCheckpoint(ReadFile(folder + "/checkpoint.txt"));
    ASSERT_TRUE(state.ok()) << state.status().ToString();
    checkpoint_time[session_id] = state->t_s;
  }
  EXPECT_NEAR(checkpoint_time["ls"], 20, 0.011);
  EXPECT_GE(checkpoint_time["rt"], 15 - 0.011);

  std::map<std::string, uint32_t> restored_run;
  {
    Server server = StartServer(id, domain, true, every_5s, 2);
    ASSERT_TRUE(server.process->WaitForLog("offering session 'rt' back", 1s))
        << server.process->Log();
    auto c = MakeClient(server);
    const client::ReplyResult list = Must(c->List());
    for (const auto& [session_id, run] : old_run) {
      const client::SessionInfoSample* offered = Listed(list, session_id);
      ASSERT_NE(offered, nullptr) << session_id << " is not listed";
      EXPECT_EQ(offered->status, SessionStatus::kOffered);
      EXPECT_EQ(offered->run, run);
      EXPECT_EQ(offered->sim_time_s, checkpoint_time[session_id]);
      EXPECT_EQ(offered->mission_name, "ARD");
    }
    EXPECT_EQ(Listed(list, "rt")->clock_mode, ClockMode::kRealTime);
    EXPECT_EQ(Listed(list, "rt")->time_scale, 8);
    // An offered id is not free, and an offered session takes no other command.
    StatusOr<client::ReplyResult> r = c->Create(Lockstep("rt"));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->code, StatusCode::kAlreadyExists) << r->message;
    r = c->Step("ls", 1);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->code, StatusCode::kFailedPrecondition) << r->message;
    EXPECT_NE(r->message.find("OFFERED"), std::string::npos) << r->message;

    for (const auto& [session_id, run] : old_run) {
      RestoreRequest take;
      take.session_id = session_id;
      const client::ReplyResult restored = Must(c->Restore(take));
      ASSERT_EQ(restored.sessions.size(), 1u);
      EXPECT_EQ(restored.sessions[0].status, SessionStatus::kPaused);
      EXPECT_GT(restored.sessions[0].run, old_run["rt"]);
      EXPECT_GT(restored.sessions[0].run, old_run["ls"]);
      ASSERT_TRUE(restored.result_state.has_value());
      EXPECT_EQ(restored.result_state->sim_time_s, checkpoint_time[session_id]);
      restored_run[session_id] = restored.sessions[0].run;
      // Taken: a second RESTORE of the id finds the session.
      r = c->Restore(take);
      ASSERT_TRUE(r.ok());
      EXPECT_NE(r->code, StatusCode::kOk);
    }
    // Continued (a PAUSED session steps whatever its clock mode) to where the killed run's
    // recording ends: sample for sample the killed run, with the same periodic checkpoints.
    for (const auto& [session_id, run] : old_run) {
      const std::string old_folder = RunFolder(server.data_dir, run);
      const std::vector<std::string> rows = Lines(ReadFile(old_folder + "/state.csv"));
      ASSERT_GE(rows.size(), 2u);
      const double last_t = std::stod(rows.back().substr(0, rows.back().find(',')));
      Must(c->RunUntilTime(session_id, last_t, 60s));
      const size_t compared =
          ExpectRowsContinue(old_folder + "/state.csv",
                             RunFolder(server.data_dir, restored_run[session_id]) + "/state.csv");
      EXPECT_GE(static_cast<double>(compared), (last_t - checkpoint_time[session_id]) * 100 - 1)
          << session_id;
      std::printf("%s: restored at %.2f s, %zu rows to the killed run's last (%.2f s) equal\n",
                  session_id.c_str(), checkpoint_time[session_id], compared, last_t);
    }
    // The old runs' files are byte for byte what the kill left.
    for (const auto& [path, bytes] : old_files) EXPECT_EQ(ReadFile(path), bytes) << path;
    // DELETE declines an offer; a clean shutdown leaves the live runs to be offered again.
    Must(c->Delete("ls"));
    server.process->Terminate();
    ASSERT_TRUE(server.process->Wait(20s).has_value());
  }
  {
    Server server = StartServer(id, domain, true, every_5s, 3);
    auto c = MakeClient(server);
    const client::ReplyResult list = Must(c->List());
    ASSERT_NE(Listed(list, "rt"), nullptr);
    EXPECT_EQ(Listed(list, "rt")->status, SessionStatus::kOffered);
    EXPECT_EQ(Listed(list, "rt")->run, restored_run["rt"]);
    EXPECT_EQ(Listed(list, "ls"), nullptr) << "deleted: its run ended";
    // Declining the offer frees the id.
    Must(c->Delete("rt"));
    Must(c->Create(Lockstep("rt")));
    server.process->Terminate();
    ASSERT_TRUE(server.process->Wait(20s).has_value());
  }
  for (const auto& [path, bytes] : old_files) EXPECT_EQ(ReadFile(path), bytes) << path;
}

// Hardware in the loop (docs/hil.md): the sensor streams of a run read on the bus, keyed by
// (sensor, sim time).
using Readings = std::map<std::pair<std::string, double>, client::SensorReading>;

// Steps `session` to `until_s` in steps of 0.25 s, taking its sensor samples after each (the
// reader keeps 256 a sensor: 25 IMU samples a step stay far below) until the IMU's of the
// boundary is in.
void StepCollecting(Client& c, client::SensorReader& reader, const std::string& session,
                    double until_s, Readings* out) {
  for (int guard = 0; guard < 1000; ++guard) {
    const client::ReplyResult r = Must(c.StepFor(session, 0.25));
    if (!r.result_state) return;
    const double t = r.result_state->sim_time_s;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    bool boundary = false;
    while (!boundary && std::chrono::steady_clock::now() < deadline) {
      for (client::SensorReading& x : reader.Take()) {
        boundary |= x.sensor_name == "imu" && x.sim_time_s == t;
        out->emplace(std::make_pair(x.sensor_name, x.sim_time_s), x);
      }
      if (!boundary) std::this_thread::sleep_for(1ms);
    }
    EXPECT_TRUE(boundary) << session << ": no IMU sample of " << t << " s";
    if (t + 1e-9 >= until_s) return;
  }
}

// Every reading of `b` is `a`'s of the same sensor and time, every field bit for bit, and `b`
// has all of `a`'s after t_from (a restored session's sensor writer is new, made with its first
// catalog entry: the reader has matched it before the first step). Returns how many were
// compared.
size_t ExpectSameReadings(const Readings& a, const Readings& b, double t_from) {
  size_t compared = 0;
  for (const auto& [key, y] : b) {
    EXPECT_GT(key.second, t_from) << "a sample of the checkpoint's time or before";
    const auto it = a.find(key);
    if (it == a.end()) {
      ADD_FAILURE() << key.first << " at " << key.second << " s: not in the original run";
      continue;
    }
    const client::SensorReading& x = it->second;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(x.specific_force_m_s2[i], y.specific_force_m_s2[i]) << key.first << key.second;
      EXPECT_EQ(x.angular_rate_rad_s[i], y.angular_rate_rad_s[i]) << key.first << key.second;
    }
    EXPECT_EQ(x.pressure_Pa, y.pressure_Pa) << key.second;
    EXPECT_EQ(x.pressure_altitude_m, y.pressure_altitude_m) << key.second;
    EXPECT_EQ(x.fix_time_s, y.fix_time_s) << key.second;
    EXPECT_EQ(x.north_m, y.north_m) << key.second;
    EXPECT_EQ(x.altitude_m, y.altitude_m) << key.second;
    EXPECT_EQ(x.v_down_m_s, y.v_down_m_s) << key.second;
    ++compared;
  }
  for (const auto& [key, x] : a) {
    if (key.second > t_from + 1e-9) {
      EXPECT_TRUE(b.count(key)) << key.first << key.second;
    }
  }
  return compared;
}

TEST(CheckpointRestoreTest, SensorsAndAPyroInFlightGoOnBitIdenticallyAfterRestoreAndAfterAKill) {
  const std::string id = "crh" + std::to_string(getpid());
  const int domain = testing::TestDomain(113);
  const std::vector<std::string> every_2s = {"--checkpoint-interval", "2"};
  CreateRequest create = Lockstep("a");
  create.mission_name = "ard_hil";
  Readings a, b, k;
  uint32_t run_a = 0, run_b = 0, run_k = 0;
  const double t1 = 3.0;
  {
    Server server = StartServer(id, domain, false, every_2s, 1);
    auto c = MakeClient(server);
    client::SensorReader sensors_a = c->OpenSensors("a");
    run_a = Must(c->Create(create)).sessions.at(0).run;
    ASSERT_TRUE(sensors_a.WaitForWriter(10s).ok());
    StepCollecting(*c, sensors_a, "a", 1.0, &a);
    // The mortar fired at 1.0 s functions at 4.34 s: in flight at the checkpoints of 2 s
    // (periodic) and 3 s (CHECKPOINT).
    Must(c->Fire("a", "mortar"));
    StepCollecting(*c, sensors_a, "a", t1, &a);
    const client::ReplyResult checkpointed = Must(c->Checkpoint("a"));
    ASSERT_TRUE(checkpointed.result_state.has_value());
    EXPECT_EQ(checkpointed.result_state->sim_time_s, t1);
    // RESTORE takes the run's latest checkpoint: the copies are made now, before run A's
    // periodic checkpoints at 4, 6 and 8 s replace it. "b" goes on next to A; "k" is killed
    // with the server 0.5 s after its restore: its own first checkpoint (the one it was made
    // from, the mortar in flight) is what the next lifetime offers.
    client::SensorReader sensors_b = c->OpenSensors("b");
    RestoreRequest restore;
    restore.session_id = "b";
    restore.restore_run = run_a;
    const client::ReplyResult restored = Must(c->Restore(restore));
    run_b = restored.sessions.at(0).run;
    ASSERT_TRUE(sensors_b.WaitForWriter(10s).ok());
    ASSERT_TRUE(restored.result_state.has_value());
    EXPECT_EQ(restored.result_state->sim_time_s, t1);
    restore.session_id = "k";
    const client::ReplyResult restored_k = Must(c->Restore(restore));
    run_k = restored_k.sessions.at(0).run;
    Must(c->StepFor("k", 0.5));

    StepCollecting(*c, sensors_a, "a", 8.0, &a);
    // The mortar has fired in the checkpointed run: the copy's FIRE of it fires nothing.
    const client::ReplyResult again = Must(c->Fire("b", "mortar"));
    EXPECT_NE(again.message.find("already fired at t = 1 s"), std::string::npos) << again.message;
    StepCollecting(*c, sensors_b, "b", 8.0, &b);
    const size_t readings = ExpectSameReadings(a, b, t1);
    const size_t rows = ExpectRowsContinue(RunFolder(server.data_dir, run_a) + "/state.csv",
                                           RunFolder(server.data_dir, run_b) + "/state.csv");
    EXPECT_GT(readings, 700u);  // 5 s: 500 IMU, 250 baro, 50 GNSS samples, less the first step
    EXPECT_GE(rows, 500u);
    std::printf("RESTORE: %zu sensor samples and %zu rows after %.1f s equal, bit for bit\n",
                readings, rows, t1);
    server.process->Kill();
    ASSERT_TRUE(server.process->Wait(20s).has_value());
  }
  {
    Server server = StartServer(id, domain, true, every_2s, 2);
    auto c = MakeClient(server);
    const client::ReplyResult list = Must(c->List());
    const client::SessionInfoSample* offered = Listed(list, "k");
    ASSERT_NE(offered, nullptr);
    EXPECT_EQ(offered->status, SessionStatus::kOffered);
    EXPECT_EQ(offered->run, run_k);
    EXPECT_EQ(offered->sim_time_s, t1);
    client::SensorReader sensors_k = c->OpenSensors("k");
    RestoreRequest take;
    take.session_id = "k";
    const uint32_t run_k2 = Must(c->Restore(take)).sessions.at(0).run;
    ASSERT_TRUE(sensors_k.WaitForWriter(10s).ok());
    StepCollecting(*c, sensors_k, "k", 8.0, &k);
    const size_t readings = ExpectSameReadings(a, k, t1);
    const size_t rows = ExpectRowsContinue(RunFolder(server.data_dir, run_a) + "/state.csv",
                                           RunFolder(server.data_dir, run_k2) + "/state.csv");
    EXPECT_GT(readings, 700u);
    EXPECT_GE(rows, 500u);
    std::printf("offered after a kill: %zu sensor samples and %zu rows after %.1f s equal\n",
                readings, rows, t1);
    server.process->Terminate();
    ASSERT_TRUE(server.process->Wait(20s).has_value());
  }
}

}  // namespace
}  // namespace parasim
