// A checkpoint of one simulation: everything Simulation (sim/simulation.h) and its descent model
// hold that the rest of the run depends on, taken at an integrator stop, and its one text form
// (the blob). Simulation::Checkpoint and Simulation::Restore use it; nothing else writes or reads
// the format, and no file is touched here (the caller stores the blob).
//
// Why a stop. IDA's history (its step sizes, order and divided differences) is not part of a
// checkpoint: the run that checkpoints restarts its integrator at the checkpoint's time from
// (t, y), with fresh derivatives, exactly as it does at every event, and a simulation restored
// from the blob makes the very same restart. From there the two compute the same bits. A run
// that never checkpointed goes on without that restart: it differs from them by what a restart
// changes, well within the integrator's tolerances, like a run with one event more.
//
// The blob (version kCheckpointVersion) is text, one item per line, "key value ...":
//   parasim-checkpoint 2
//   mission "fnv1a64:..."            the mission's fingerprint (mission::Mission::fingerprint)
//   mission_name "ARD"
//   model sm1
//   ...                              every field of SimulationState, in its order, by its name
//   checksum fnv1a64:...             of every byte before this line
// Numbers are exact: doubles as C99 hexadecimal floats ("0x1.8p+1", "inf"), integers in decimal;
// strings in double quotes with '%', '"', spaces, control and non-ASCII bytes as %XX; a list
// gives its length first ("events 12", then its items). The checksum finds a corrupted or
// truncated blob; the mission's fingerprint, a blob restored onto another mission.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "mission/mission.h"
#include "physics/sm1.h"
#include "sensors/sensors.h"
#include "sim/descent_model.h"
#include "sim/results.h"
#include "solver/ida_integrator.h"

namespace parasim::sim {

/// The version of the blob's format this build writes and reads; a blob of another is refused.
/// 2: the pending commands (pyros in flight), the sensor truth of the current sample and the
/// session's hardware-in-the-loop state (HilState) were added.
inline constexpr int kCheckpointVersion = 2;

/// Per parachute: what operators did to it, for the timeline's precedence rules (Simulation).
struct CommandTrace {
  std::optional<double> deployed_s, disreefed_s, released_s, bridles_cut_s;
};

/// One inflation of a parachute, watched for its peak load (Simulation::StartInflation).
struct InflationWatch {
  bool open = false;
  bool filled = false;  ///< the stage's fill has ended: the peak is near
  int stage = 0;        ///< 0-based stage inflating
  bool has_peak = false;
  EventRecord peak;  ///< the sample of the largest riser force so far
};

/// A command scheduled and not yet applied (Simulation::ScheduleCommand): a pyro channel fired
/// whose device has not functioned yet.
struct ScheduledCommand {
  double due_s = 0;  ///< when its actions apply
  std::string name;
  std::vector<mission::Action> actions;
};

/// One sensor of a session between two samples (session::Session; docs/hil.md): its walking
/// biases, its lag, its random streams and where it is on its own sampling grid.
struct SensorChannelState {
  sensors::ImuState imu;
  sensors::BarometerState barometer;
  sensors::GnssState gnss;
  double next_due_s = 0;   ///< the next sample at the first output sample at or after this
  double last_time_s = 0;  ///< of its previous sample (the bias walk's and the lag's dt)
  bool sampled = false;    ///< it has taken a sample in this run
};

/// What a hardware-in-the-loop session holds beyond its simulation that its later samples depend
/// on. The simulation carries it through its checkpoints without reading it; the session checks
/// it against the mission's sensors and pyro channels.
struct HilState {
  std::vector<SensorChannelState> sensors;          ///< per mission sensor, in the mission's order
  std::vector<sensors::GnssTruth> gnss_history;     ///< what the GNSS latency reads, oldest first
  std::vector<std::optional<double>> pyro_fired_s;  ///< per mission pyro channel: when it fired
};

/// Everything a Simulation holds that the rest of its run depends on, at an integrator stop
/// (members of the same names in Simulation).
struct SimulationState {
  // Which run: the mission (as given to the Simulation, before SM2's calibration), the model and
  // the options that change what the run computes.
  std::string mission_fingerprint;
  std::string mission_name;  ///< for messages
  ModelKind model = ModelKind::kSm1;
  std::optional<double> stop_altitude_m;
  double output_interval_s = 0;
  double max_time_s = 0;
  double sample_origin_s = 0;
  long sample_index = 0;

  // The integrator restarts here: at t_s from y (its y' made consistent), in this mode.
  double t_s = 0;
  std::vector<double> y;
  physics::Sm1Mode mode;

  // The timeline.
  std::vector<double> atmosphere_kinks_m;
  std::vector<bool> event_fired;
  std::vector<std::optional<double>> event_due_s;
  std::vector<double> fill_end_s;
  std::vector<CommandTrace> commanded;
  std::vector<int> timeline_disreefs;
  std::vector<int> timeline_bridles_cut;
  std::vector<InflationWatch> inflations;
  std::vector<bool> line_stretch_pending;

  // The outputs so far and what watches them.
  Sample current;
  std::vector<EventRecord> events;
  Peaks peaks;
  std::vector<std::string> warnings;
  std::vector<std::string> anomalies;
  std::vector<std::optional<double>> active_since_s;
  std::vector<bool> riser_loaded;
  std::vector<bool> strain_reported;
  long riser_switches = 0;
  solver::IdaStats solver_stats;  ///< the integrator's counters so far (diagnostics)

  DescentModelState model_state;

  std::vector<ScheduledCommand> pending_commands;  ///< in order of scheduling
  HilState hil;  ///< the session's (Simulation::Checkpoint's argument), empty without one
};

/// The blob of a state (header comment).
std::string EncodeCheckpoint(const SimulationState& state);

/// The state of a blob. INVALID_ARGUMENT, naming the line and what was expected there, for
/// anything that is not a blob of this version: empty, truncated (no checksum line at its end),
/// corrupted (the checksum differs), another version, or a line that does not parse. Whether
/// the state fits a mission is Simulation::Restore's to check.
StatusOr<SimulationState> DecodeCheckpoint(const std::string& blob);

}  // namespace parasim::sim
