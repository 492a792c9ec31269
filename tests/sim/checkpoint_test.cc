// Checkpoints of a simulation (sim/checkpoint.h, Simulation::Checkpoint and Restore): on the ARD
// mission with SM1 and SM2, a run that checkpoints at several moments and goes on to the ground,
// and a copy restored from each of its checkpoints, compute the same samples (every double, bit
// for bit) and the same events; a blob that is not a checkpoint, or one of another mission, is
// refused with a message that says so.
#include "sim/checkpoint.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/fingerprint.h"
#include "mission/mission_loader.h"
#include "common/text_file.h"
#include "sim/simulation.h"
#include "test_utilities/missions.h"

namespace parasim::sim {
namespace {

const std::string kArd = std::string(PARASIM_SOURCE_DIR) + "/config/missions/ard.yaml";

std::shared_ptr<const mission::Mission> Ard() {
  static const auto ard = std::make_shared<const mission::Mission>(mission::LoadMission(kArd));
  return ard;
}

// The ARD mission with text changed (another mission as far as a checkpoint is concerned).
std::shared_ptr<const mission::Mission> ArdWith(const std::string& from, const std::string& to) {
  std::string text = ReadRegularTextFile(kArd, kMaxMissionFileBytes, "mission");
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return std::make_shared<const mission::Mission>(mission::LoadMissionFromString(
      text, "ard-variant.yaml", std::string(PARASIM_SOURCE_DIR) + "/config/missions"));
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The first line where two blobs differ, both versions, or "" if they are the same.
std::string FirstDifferentLine(const std::string& a, const std::string& b) {
  std::istringstream la(a), lb(b);
  std::string x, y;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(la, x));
    const bool more_b = static_cast<bool>(std::getline(lb, y));
    if (!more_a && !more_b) return "";
    if (!more_a || !more_b || x != y) {
      return "line " + std::to_string(line) + ": '" + x.substr(0, 120) + "' vs '" +
             y.substr(0, 120) + "'";
    }
  }
}

// Every field of two samples, the doubles bit for bit; the first difference, or "".
std::string Difference(const Sample& a, const Sample& b) {
  const std::pair<const char*, std::pair<double, double>> payload[] = {
      {"time_s", {a.time_s, b.time_s}},
      {"north_m", {a.north_m, b.north_m}},
      {"east_m", {a.east_m, b.east_m}},
      {"altitude_m", {a.altitude_m, b.altitude_m}},
      {"v_north_m_s", {a.v_north_m_s, b.v_north_m_s}},
      {"v_east_m_s", {a.v_east_m_s, b.v_east_m_s}},
      {"v_down_m_s", {a.v_down_m_s, b.v_down_m_s}},
      {"airspeed_m_s", {a.airspeed_m_s, b.airspeed_m_s}},
      {"mach", {a.mach, b.mach}},
      {"dynamic_pressure_Pa", {a.dynamic_pressure_Pa, b.dynamic_pressure_Pa}},
      {"density_kg_m3", {a.density_kg_m3, b.density_kg_m3}},
      {"alpha_deg", {a.alpha_deg, b.alpha_deg}},
      {"beta_deg", {a.beta_deg, b.beta_deg}},
      {"flight_path_deg", {a.flight_path_deg, b.flight_path_deg}},
      {"roll_deg", {a.roll_deg, b.roll_deg}},
      {"pitch_deg", {a.pitch_deg, b.pitch_deg}},
      {"yaw_deg", {a.yaw_deg, b.yaw_deg}},
      {"e0", {a.e0, b.e0}},
      {"e1", {a.e1, b.e1}},
      {"e2", {a.e2, b.e2}},
      {"e3", {a.e3, b.e3}},
      {"p_deg_s", {a.p_deg_s, b.p_deg_s}},
      {"q_deg_s", {a.q_deg_s, b.q_deg_s}},
      {"r_deg_s", {a.r_deg_s, b.r_deg_s}},
      {"load_factor_g", {a.load_factor_g, b.load_factor_g}},
      {"mass_kg", {a.mass_kg, b.mass_kg}},
      {"path_length_m", {a.path_length_m, b.path_length_m}},
      {"latitude_deg", {a.latitude_deg, b.latitude_deg}},
      {"longitude_deg", {a.longitude_deg, b.longitude_deg}},
  };
  for (const auto& [name, values] : payload) {
    if (!SameBits(values.first, values.second)) {
      return std::string(name) + ": " + std::to_string(values.first) + " vs " +
             std::to_string(values.second);
    }
  }
  if (a.has_geodetic != b.has_geodetic) return "has_geodetic";
  if (a.parachutes.size() != b.parachutes.size()) return "parachute count";
  for (size_t i = 0; i < a.parachutes.size(); ++i) {
    const ParachuteSample& p = a.parachutes[i];
    const ParachuteSample& q = b.parachutes[i];
    if (p.status != q.status || p.stage != q.stage || p.taut != q.taut ||
        p.has_canopy_attitude != q.has_canopy_attitude) {
      return "parachute " + std::to_string(i) + " status, stage or flags";
    }
    const double pv[] = {p.drag_area_m2,     p.canopy_force_N,  p.riser_force_N,
                         p.strain,           p.speed_m_s,       p.added_mass_kg,
                         p.canopy_alpha_deg, p.canopy_roll_deg, p.canopy_pitch_deg,
                         p.canopy_yaw_deg,   p.bridle_force_N};
    const double qv[] = {q.drag_area_m2,     q.canopy_force_N,  q.riser_force_N,
                         q.strain,           q.speed_m_s,       q.added_mass_kg,
                         q.canopy_alpha_deg, q.canopy_roll_deg, q.canopy_pitch_deg,
                         q.canopy_yaw_deg,   q.bridle_force_N};
    for (size_t k = 0; k < std::size(pv); ++k) {
      if (!SameBits(pv[k], qv[k]))
        return "parachute " + std::to_string(i) + " value " + std::to_string(k);
    }
  }
  return "";
}

std::string Difference(const EventRecord& a, const EventRecord& b) {
  if (a.name != b.name || a.kind != b.kind || a.parachute != b.parachute || a.what != b.what) {
    return "'" + a.name + "' (" + a.what + ") vs '" + b.name + "' (" + b.what + ")";
  }
  for (auto [x, y] : {std::pair{a.time_s, b.time_s},
                      {a.altitude_m, b.altitude_m},
                      {a.airspeed_m_s, b.airspeed_m_s},
                      {a.load_factor_g, b.load_factor_g},
                      {a.riser_force_N, b.riser_force_N},
                      {a.parachute_riser_force_N, b.parachute_riser_force_N}}) {
    if (!SameBits(x, y)) return a.name + ": a flight value differs";
  }
  return "";
}

// A run to its end that checkpoints at the first sample at or after each of `at_s`: its blobs,
// and its samples from its first checkpoint on (the checkpoint's own sample first), or from the
// start with `from_now`.
struct CheckpointedRun {
  std::vector<Sample> samples;
  std::vector<std::string> blobs;
  std::vector<double> blob_times_s;
  std::vector<EventRecord> events;
  Peaks peaks;
  std::vector<std::string> warnings;
};

CheckpointedRun RunTo(Simulation& simulation, const std::vector<double>& at_s,
                      bool from_now = false) {
  CheckpointedRun run;
  size_t next = 0;
  while (true) {
    while (next < at_s.size() && simulation.current().time_s >= at_s[next] - 1e-9) {
      std::string blob;
      const Status s = simulation.Checkpoint(&blob);
      EXPECT_TRUE(s.ok()) << s.ToString();
      run.blobs.push_back(blob);
      run.blob_times_s.push_back(simulation.current().time_s);
      ++next;
    }
    if (from_now || !run.blobs.empty()) run.samples.push_back(simulation.current());
    StatusOr<bool> more = simulation.Advance();
    EXPECT_TRUE(more.ok()) << more.status().ToString();
    if (!more.ok() || !*more) break;
  }
  run.events = simulation.events();
  run.peaks = simulation.peaks();
  run.warnings = simulation.warnings();
  return run;
}

// A blob without the integrator's counters (and so without its checksum).
std::string WithoutCounters(const std::string& blob) {
  std::istringstream lines(blob);
  std::string line, out;
  while (std::getline(lines, line)) {
    if (line.rfind("solver.", 0) != 0 && line.rfind("checksum ", 0) != 0) out += line + "\n";
  }
  return out;
}

// The original checkpoints at every time of `at_s`; a copy restored from its k-th checkpoint
// checkpoints at the later ones too (each checkpoint restarts the integrator): every copy must
// compute the original's samples, events, peaks, warnings and later blobs exactly.
void ExpectRestoredCopiesContinueExactly(std::shared_ptr<const mission::Mission> mission,
                                         SimulationOptions options, const std::vector<double>& at_s,
                                         const std::function<void(Simulation&)>& before = {}) {
  Simulation original(mission, options);
  ASSERT_TRUE(original.Initialize().ok());
  if (before) before(original);
  const CheckpointedRun a = RunTo(original, at_s);
  ASSERT_EQ(a.blobs.size(), at_s.size());
  ASSERT_TRUE(original.finished());
  for (size_t k = 0; k < a.blobs.size(); ++k) {
    std::printf("[ blob     ] %s t = %.2f s: %zu bytes\n", ModelName(options.model),
                a.blob_times_s[k], a.blobs[k].size());
  }
  for (size_t k = 0; k < a.blobs.size(); ++k) {
    SCOPED_TRACE("restored from the checkpoint at t = " + std::to_string(a.blob_times_s[k]) + " s");
    StatusOr<std::unique_ptr<Simulation>> restored = Simulation::Restore(mission, a.blobs[k]);
    ASSERT_TRUE(restored.ok()) << restored.status().ToString();
    Simulation& copy = **restored;
    EXPECT_EQ(copy.model_kind(), options.model);
    EXPECT_EQ(copy.current().time_s, a.blob_times_s[k]);
    // Restored and checkpointed again at once: the same state (the restart's counters aside).
    {
      StatusOr<std::unique_ptr<Simulation>> again = Simulation::Restore(mission, a.blobs[k]);
      ASSERT_TRUE(again.ok());
      std::string blob;
      ASSERT_TRUE((*again)->Checkpoint(&blob).ok());
      EXPECT_EQ(FirstDifferentLine(WithoutCounters(a.blobs[k]), WithoutCounters(blob)), "");
    }
    const std::vector<double> later(at_s.begin() + static_cast<std::ptrdiff_t>(k) + 1, at_s.end());
    const CheckpointedRun b = RunTo(copy, later, /*from_now=*/true);
    // The same blobs at the same later moments, byte for byte, counters included.
    ASSERT_EQ(b.blobs.size(), a.blobs.size() - k - 1);
    for (size_t j = 0; j < b.blobs.size(); ++j) {
      EXPECT_EQ(FirstDifferentLine(a.blobs[k + 1 + j], b.blobs[j]), "") << "blob " << k + 1 + j;
    }
    // Every sample from the checkpoint to the ground.
    const size_t offset = static_cast<size_t>(
        std::find_if(a.samples.begin(), a.samples.end(),
                     [&](const Sample& s) { return s.time_s == a.blob_times_s[k]; }) -
        a.samples.begin());
    ASSERT_EQ(b.samples.size(), a.samples.size() - offset);
    for (size_t i = 0; i < b.samples.size(); ++i) {
      const std::string d = Difference(a.samples[offset + i], b.samples[i]);
      ASSERT_EQ(d, "") << "sample at t = " << b.samples[i].time_s;
    }
    ASSERT_EQ(b.events.size(), a.events.size());
    for (size_t i = 0; i < a.events.size(); ++i) {
      ASSERT_EQ(Difference(a.events[i], b.events[i]), "") << "event " << i;
    }
    EXPECT_TRUE(SameBits(b.peaks.load_factor_g.value, a.peaks.load_factor_g.value));
    for (size_t i = 0; i < a.peaks.riser_force_N.size(); ++i) {
      EXPECT_TRUE(SameBits(b.peaks.riser_force_N[i].value, a.peaks.riser_force_N[i].value));
      EXPECT_TRUE(SameBits(b.peaks.riser_force_N[i].time_s, a.peaks.riser_force_N[i].time_s));
    }
    EXPECT_EQ(b.warnings, a.warnings);
    EXPECT_EQ(copy.finish_reason(), original.finish_reason());
  }
}

// Before the drogue (snatch 3.34 s); under the drogue's first stage as it fills (by 3.8 s); at
// the drogue's disreef, an event at a sample's time; between events, under the reefed drogue;
// under the mains as their second stage fills (88.3 s), and under the full mains.
const std::vector<double> kArdMoments_s = {2.0, 3.5, 9.34, 40.0, 88.5, 300.0};

TEST(CheckpointTest, Sm1RestoredCopiesContinueBitIdenticalToTheGround) {
  ExpectRestoredCopiesContinueExactly(Ard(), {}, kArdMoments_s);
}

TEST(CheckpointTest, Sm2RestoredCopiesContinueBitIdenticalToTheGround) {
  SimulationOptions sm2;
  sm2.model = ModelKind::kSm2;
  ExpectRestoredCopiesContinueExactly(Ard(), sm2, kArdMoments_s);
}

// SM2's gust field is extended as the run goes (with the altitudes met): its samples and its
// generator's state travel with the checkpoint.
TEST(CheckpointTest, Sm2WithTurbulenceCarriesTheGustFieldOver) {
  SimulationOptions sm2;
  sm2.model = ModelKind::kSm2;
  sm2.max_time_s = 100;
  const auto turbulent =
      ArdWith("\nsm2:\n", "\nsm2:\n  turbulence: {seed: 7, exceedance: moderate}\n");
  ExpectRestoredCopiesContinueExactly(turbulent, sm2, {3.5, 40.0, 88.5});
  // The field is really there: a run without it differs.
  Simulation calm(Ard(), sm2), gusty(turbulent, sm2);
  ASSERT_TRUE(calm.Initialize().ok() && gusty.Initialize().ok());
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(calm.Advance().ok() && gusty.Advance().ok());
  EXPECT_NE(calm.current().airspeed_m_s, gusty.current().airspeed_m_s);
}

// What operators did travels too: a wind set by command (the model's), a drogue deployed by
// command before the timeline's snatch (which is then skipped, and says so), a sample interval
// changed by command.
TEST(CheckpointTest, CommandsBeforeTheCheckpointShapeTheRestoredRunAsTheOriginal) {
  ExpectRestoredCopiesContinueExactly(Ard(), {}, {3.2, 9.0, 120.0}, [](Simulation& s) {
    for (int i = 0; i < 150; ++i) ASSERT_TRUE(s.Advance().ok());
    ASSERT_TRUE(s.SetWind(physics::WindProfile({{0, 5, -3}, {20000, 25, 10}})).ok());
    for (int i = 0; i < 150; ++i) ASSERT_TRUE(s.Advance().ok());
    ASSERT_TRUE(s.Deploy("drogue").ok());  // t = 3.0 s
    ASSERT_TRUE(s.SetOutputInterval(0.02).ok());
  });
}

// A command scheduled and not yet applied (a pyro in flight: ScheduleCommand) travels with the
// checkpoint and acts once, at its time, in the original and in every copy: the drogue's
// reefing cutters fired at 1.5 s with a 6 s delay, in flight at the checkpoints of 3.2 and 6 s.
TEST(CheckpointTest, ACommandInFlightActsOnceAtItsTimeInTheRestoredRunsToo) {
  mission::Action disreef;
  disreef.kind = mission::ActionKind::kDisreef;
  disreef.parachute = "drogue";
  ExpectRestoredCopiesContinueExactly(Ard(), {}, {3.2, 6.0, 40.0}, [&](Simulation& s) {
    for (int i = 0; i < 150; ++i) ASSERT_TRUE(s.Advance().ok());
    ASSERT_TRUE(s.ScheduleCommand("pyro_cutters", {disreef}, 6.0).ok());
    EXPECT_EQ(s.pending_commands(), 1u);
  });
  // In a copy of the checkpoint at 3.2 s: pending, then applied at 7.5 s exactly, once.
  Simulation original(Ard());
  ASSERT_TRUE(original.Initialize().ok());
  for (int i = 0; i < 150; ++i) ASSERT_TRUE(original.Advance().ok());
  ASSERT_TRUE(original.ScheduleCommand("pyro_cutters", {disreef}, 6.0).ok());
  for (int i = 0; i < 170; ++i) ASSERT_TRUE(original.Advance().ok());
  std::string blob;
  ASSERT_TRUE(original.Checkpoint(&blob).ok());
  EXPECT_NE(blob.find("\npending_commands 1\npending.due_s 0x1.ep+2\n"), std::string::npos);
  StatusOr<std::unique_ptr<Simulation>> copy = Simulation::Restore(Ard(), blob);
  ASSERT_TRUE(copy.ok()) << copy.status().ToString();
  EXPECT_EQ((*copy)->pending_commands(), 1u);
  while ((*copy)->current().time_s < 10) ASSERT_TRUE((*copy)->Advance().ok());
  EXPECT_EQ((*copy)->pending_commands(), 0u);
  int applied = 0;
  for (const EventRecord& e : (*copy)->events()) {
    if (e.name != "pyro_cutters") continue;
    ++applied;
    EXPECT_EQ(e.time_s, 7.5);
  }
  EXPECT_EQ(applied, 1);
  // A pending command on a parachute the mission does not have is refused.
  const std::string bad = [&] {
    std::string b = blob;
    const std::string from = "pending.actions 1\naction.kind disreef\naction.parachute \"drogue\"";
    const size_t at = b.find(from);
    EXPECT_NE(at, std::string::npos);
    b.replace(at, from.size(),
              "pending.actions 1\naction.kind disreef\naction.parachute \"drogeu\"");
    const size_t checksum = b.rfind("\nchecksum ");
    b.resize(checksum + 1);
    return b + "checksum " + Fingerprint().Add(b).Text() + "\n";
  }();
  StatusOr<std::unique_ptr<Simulation>> refused = Simulation::Restore(Ard(), bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("a pending command 'pyro_cutters' on a parachute "
                                            "'drogeu' the mission does not have"),
            std::string::npos)
      << refused.status().message();
}

// ---- refusals --------------------------------------------------------------------------------

// A blob taken at the drogue's inflation.
std::string ArdBlob(ModelKind model = ModelKind::kSm1) {
  SimulationOptions options;
  options.model = model;
  Simulation simulation(Ard(), options);
  EXPECT_TRUE(simulation.Initialize().ok());
  for (int i = 0; i < 350; ++i) EXPECT_TRUE(simulation.Advance().ok());
  std::string blob;
  EXPECT_TRUE(simulation.Checkpoint(&blob).ok());
  return blob;
}

Status RestoreStatus(const std::string& blob,
                     std::shared_ptr<const mission::Mission> mission = Ard()) {
  StatusOr<std::unique_ptr<Simulation>> r = Simulation::Restore(std::move(mission), blob);
  return r.ok() ? OkStatus() : r.status();
}

// The blob's lines edited as `edit` says, with its checksum made right again: what the parser
// itself then finds.
std::string Edited(std::string blob, const std::string& from, const std::string& to) {
  const size_t at = blob.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  blob.replace(at, from.size(), to);
  const size_t checksum = blob.rfind("\nchecksum ");
  blob.resize(checksum + 1);
  return blob + "checksum " + Fingerprint().Add(blob).Text() + "\n";
}

TEST(CheckpointTest, ABlobIsSelfDescribingTextWithExactNumbers) {
  const std::string blob = ArdBlob();
  EXPECT_EQ(blob.rfind("parasim-checkpoint 2\nmission \"fnv1a64:", 0), 0u) << blob.substr(0, 80);
  EXPECT_NE(blob.find("\nmission_name \"ARD\"\nmodel sm1\n"), std::string::npos);
  EXPECT_NE(blob.find("\nt_s 0x1.cp+1\n"), std::string::npos);  // 3.5 exactly
  EXPECT_NE(blob.find("\nevent.name \"drogue_snatch\"\n"), std::string::npos);
  EXPECT_NE(blob.find("\nmode.parachute.status inflating\n"), std::string::npos);
  const StatusOr<SimulationState> state = DecodeCheckpoint(blob);
  ASSERT_TRUE(state.ok()) << state.status().ToString();
  EXPECT_EQ(state->t_s, 3.5);
  EXPECT_EQ(state->mission_fingerprint, Ard()->fingerprint);
  EXPECT_EQ(EncodeCheckpoint(*state), blob);  // decoding and encoding again: the same bytes
}

TEST(CheckpointTest, ATruncatedOrCorruptedBlobIsRefusedWithAClearError) {
  const std::string blob = ArdBlob();
  auto message = [](const Status& s) {
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
    return s.message();
  };
  EXPECT_NE(message(RestoreStatus("")).find("the checkpoint is empty"), std::string::npos);
  EXPECT_NE(message(RestoreStatus("hello\n")).find("does not begin with 'parasim-checkpoint'"),
            std::string::npos);
  for (size_t cut : {blob.size() / 2, blob.size() - 1, blob.rfind("checksum"), size_t{30}}) {
    const std::string m = message(RestoreStatus(blob.substr(0, cut)));
    EXPECT_NE(m.find("it is truncated"), std::string::npos) << cut << ": " << m;
  }
  std::string flipped = blob;
  const size_t digit = flipped.find("\nt_s 0x1.c") + 9;
  flipped[digit] = 'd';  // 3.5 -> 3.625
  EXPECT_NE(message(RestoreStatus(flipped)).find("it is corrupted (its checksum"),
            std::string::npos);
  std::string version = blob;
  version.replace(0, 20, "parasim-checkpoint 9");
  EXPECT_NE(message(RestoreStatus(version)).find("format version '9'; this build reads 2"),
            std::string::npos);
  // The version before (no pending commands, sensors or pyro channels): refused, not misread.
  version.replace(0, 20, "parasim-checkpoint 1");
  EXPECT_NE(
      message(RestoreStatus(version)).find("(line 1): format version '1'; this build reads 2"),
      std::string::npos);
  // Lines that do not parse, the checksum right: the line and what was expected there.
  EXPECT_NE(message(RestoreStatus(Edited(blob, "\nmodel sm1\n", "\nmodel sm3\n")))
                .find("(line 4): 'sm3' is not a value of model"),
            std::string::npos);
  EXPECT_NE(message(RestoreStatus(Edited(blob, "\nt_s ", "\ntime ")))
                .find("expected 't_s', found 'time'"),
            std::string::npos);
  EXPECT_NE(message(RestoreStatus(Edited(blob, "\nt_s 0x1.cp+1\n", "\nt_s fast\n")))
                .find("'fast' is not a number"),
            std::string::npos);
  EXPECT_NE(message(RestoreStatus(Edited(blob, "\nevents ", "\nevents 99999")))
                .find("items, but the blob ends before"),
            std::string::npos);
  // Parsed, but not a state this mission can be in.
  EXPECT_NE(message(RestoreStatus(Edited(blob, "mode.parachute.stage 0", "mode.parachute.stage 7")))
                .find("does not fit mission 'ARD' with model sm1: parachute drogue in a stage"),
            std::string::npos);
  EXPECT_NE(message(RestoreStatus(Edited(blob, "\nmodel sm1\n", "\nmodel sm2\n")))
                .find("does not fit mission 'ARD' with model sm2: a state of"),
            std::string::npos);
}

TEST(CheckpointTest, ABlobOfAnotherMissionIsRefusedNamingBoth) {
  const std::string blob = ArdBlob();
  // Another initial altitude, another name: other missions.
  for (const auto& other :
       {ArdWith("altitude_m: 13994                      # [P] at mortar fire", "altitude_m: 13990"),
        ArdWith("name: ARD", "name: ARD-copy")}) {
    const Status s = RestoreStatus(blob, other);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find("the checkpoint belongs to mission 'ARD' (fnv1a64:"),
              std::string::npos)
        << s.message();
    EXPECT_NE(s.message().find("not to mission '" + other->name + "' (" + other->fingerprint),
              std::string::npos)
        << s.message();
  }
  // The same text loaded again is the same mission.
  EXPECT_TRUE(
      RestoreStatus(blob, std::make_shared<const mission::Mission>(mission::LoadMission(kArd)))
          .ok());
  // A mission built in code has no fingerprint: it can neither be checkpointed nor restored onto.
  physics::LongitudinalCoefficients c;
  c.cx = 1;
  auto ballistic = std::make_shared<const mission::Mission>(testing::BallisticMission(1.0, c));
  EXPECT_NE(RestoreStatus(blob, ballistic).message().find("(no fingerprint"), std::string::npos);
  Simulation unnamed(ballistic);
  std::string none;
  EXPECT_EQ(unnamed.Checkpoint(&none).code(), StatusCode::kFailedPrecondition);  // before init
  ASSERT_TRUE(unnamed.Initialize().ok());
  const Status s = unnamed.Checkpoint(&none);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("has no fingerprint"), std::string::npos) << s.message();
}

// The session's hardware-in-the-loop part (HilState) is carried as given: encoded, decoded and
// encoded again, the same bytes and the same values, random streams included.
TEST(CheckpointTest, TheSessionsSensorAndPyroStateRoundTripsExactly) {
  StatusOr<SimulationState> decoded = DecodeCheckpoint(ArdBlob());
  ASSERT_TRUE(decoded.ok());
  SimulationState* state = &decoded.value();
  SensorChannelState c;
  c.imu.accelerometer_bias = {0.1, -0.2, 1.0 / 3.0};
  c.imu.gyroscope_bias = {1e-5, 0, -7e-300};
  c.imu.noise = physics::NormalGenerator(42);
  (void)c.imu.noise.Next();  // a deviate kept: the polar method's spare
  c.barometer.started = true;
  c.barometer.lagged_pressure_Pa = 14123.456789;
  c.barometer.noise = physics::NormalGenerator(43);
  c.gnss.noise = physics::NormalGenerator(44);
  c.next_due_s = 3.51;
  c.last_time_s = 3.5;
  c.sampled = true;
  state->hil.sensors = {c, SensorChannelState{}};
  sensors::GnssTruth truth;
  truth.time_s = 3.4;
  truth.north_m = 12.5;
  truth.altitude_m = 13500.25;
  truth.v_E_m_s = {1, 2, 170.125};
  state->hil.gnss_history = {truth, truth};
  state->hil.pyro_fired_s = {0.5, std::nullopt, 3.25};
  const std::string blob = EncodeCheckpoint(*state);
  EXPECT_NE(blob.find("\nhil.sensors 2\n"), std::string::npos);
  EXPECT_NE(blob.find("\nhil.pyro_fired_s 3 0x1p-1 none 0x1.ap+1\n"), std::string::npos);
  StatusOr<SimulationState> back = DecodeCheckpoint(blob);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(EncodeCheckpoint(*back), blob);
  ASSERT_EQ(back->hil.sensors.size(), 2u);
  const SensorChannelState& d = back->hil.sensors[0];
  EXPECT_EQ(d.imu.accelerometer_bias, c.imu.accelerometer_bias);
  EXPECT_EQ(d.imu.gyroscope_bias, c.imu.gyroscope_bias);
  EXPECT_EQ(d.barometer.lagged_pressure_Pa, c.barometer.lagged_pressure_Pa);
  EXPECT_TRUE(d.barometer.started && d.sampled);
  EXPECT_EQ(d.next_due_s, 3.51);
  // The streams go on with the same deviates.
  physics::NormalGenerator x = c.imu.noise, y = d.imu.noise;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(x.Next(), y.Next()) << i;
  EXPECT_EQ(back->hil.gnss_history.size(), 2u);
  EXPECT_EQ(back->hil.gnss_history[1].v_E_m_s.z(), 170.125);
  EXPECT_EQ(back->hil.pyro_fired_s, state->hil.pyro_fired_s);
}

TEST(CheckpointTest, AFinishedRunHasNothingToCheckpoint) {
  SimulationOptions options;
  options.max_time_s = 1;
  Simulation simulation(Ard(), options);
  ASSERT_TRUE(simulation.Run(nullptr).ok());
  std::string blob;
  const Status s = simulation.Checkpoint(&blob);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("the run has ended (maximum time reached)"), std::string::npos)
      << s.message();
}

}  // namespace
}  // namespace parasim::sim
