// What a simulation produces (MODEL.md, "Results"): samples at the output rate, the event log,
// the peaks; and their text forms (CSV time history, event table).
#pragma once

#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "physics/sm1.h"

namespace parasim::sim {

struct ParachuteSample {
  physics::CanopyStatus status = physics::CanopyStatus::kStowed;
  int stage = 0;              ///< 1-based reefing stage in progress, 0 before snatch
  double drag_area_m2 = 0;    ///< C_D S of the cluster (efficiencies applied but eta)
  double canopy_force_N = 0;  ///< canopy drag D_P
  double riser_force_N = 0;
  double strain = 0;     ///< delta / l_0
  double speed_m_s = 0;  ///< V_p
  double added_mass_kg = 0;
  bool taut = false;
  // SM2 only (has_canopy_attitude): the canopy's own attitude and angle of attack.
  bool has_canopy_attitude = false;
  double canopy_alpha_deg = 0;  ///< total angle of attack of the canopy
  double canopy_roll_deg = 0, canopy_pitch_deg = 0, canopy_yaw_deg = 0;  ///< 3-2-1, Earth to C
  double bridle_force_N = 0;  ///< sum of the bridle tensions
};

struct Sample {
  double time_s = 0;
  double north_m = 0, east_m = 0, altitude_m = 0;
  double v_north_m_s = 0, v_east_m_s = 0, v_down_m_s = 0;
  double airspeed_m_s = 0;
  double mach = 0;
  double dynamic_pressure_Pa = 0;
  double density_kg_m3 = 0;
  double alpha_deg = 0, beta_deg = 0, flight_path_deg = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double e0 = 1, e1 = 0, e2 = 0, e3 = 0;
  double p_deg_s = 0, q_deg_s = 0, r_deg_s = 0;
  double load_factor_g = 0;
  double mass_kg = 0;
  double path_length_m = 0;
  /// Round Earth only (north_m, east_m are then arcs from the start; altitude_m geodetic).
  bool has_geodetic = false;
  double latitude_deg = 0, longitude_deg = 0;
  std::vector<ParachuteSample> parachutes;
};

/// What an event record is about, set where the simulation records it. The first group are the
/// causes, the run's log (`parasim run`'s event table lists them); the parachute kinds are what
/// happens to a parachute, whether a timeline entry or a command made it happen.
enum class EventKind {
  kTimeline,     ///< a mission timeline entry fired (named after it); a skipped action says so
  kCommand,      ///< an operator command acted (named command_deploy, command_set_wind, ...)
  kTouchdown,    ///< the end of the descent: the ground ("ground") or the stop altitude
  kAnomaly,      ///< a physically implausible result ("anomaly"; Simulation::anomalies())
  kDeployed,     ///< a parachute left its bag: it enters the model at full line length
  kLineStretch,  ///< its riser first carried load after the deployment: the snatch begins
  kInflated,     ///< a reefing stage reached its full drag area (the end of its fill)
  kDisreefed,    ///< the next reefing stage started
  kReleased,     ///< the parachute left the vehicle (released, or its last bridle cut)
  kBridleCut,    ///< one or more bridles cut (the last ones: released as well)
  kPeakLoad,     ///< the largest riser force of one inflation (see EventRecord)
};

/// "timeline", "command", "touchdown", "anomaly", "deployed", "line_stretch", "inflated",
/// "disreefed", "released", "bridle_cut", "peak_load".
const char* EventKindName(EventKind kind);
/// The causes (timeline, command, touchdown, anomaly): what the run's event table lists.
bool IsRunLogKind(EventKind kind);

/// One event of a run. Records are kept in the order they are made; all hold the flight
/// condition at time_s. A kPeakLoad record holds the sample of the largest riser force of one
/// inflation of a parachute: from the start of a stage (its snatch or disreef) through the end
/// of its fill, and on while the force still rises after it (the elastic riser lags the canopy),
/// at the output samples and the fill's end, like the run's Peaks. It is made when that
/// inflation has peaked (or when the next stage, a release or the end of the run cuts it short),
/// so its time is earlier than that of the records made just before it.
struct EventRecord {
  std::string name;
  EventKind kind = EventKind::kTimeline;
  /// The parachute concerned (its name in the mission), empty if none; a timeline entry's is
  /// that of its parachute actions when they all concern one parachute.
  std::string parachute;
  std::string what;  ///< the actions, e.g. "snatch drogue; mass 2690 kg"
  double time_s = 0;
  double altitude_m = 0;
  double airspeed_m_s = 0;
  double load_factor_g = 0;
  double riser_force_N = 0;  ///< total riser force on the payload
  /// kPeakLoad: the parachute's own riser force at the peak (riser_force_N is the total).
  double parachute_riser_force_N = 0;
};

struct Peak {
  double value = 0;
  double time_s = 0;
  double altitude_m = 0;
};

struct Peaks {
  Peak load_factor_g;
  std::vector<Peak> riser_force_N;   ///< per parachute
  std::vector<Peak> canopy_force_N;  ///< per parachute
  void Update(const Sample& s);
};

const char* CanopyStatusName(physics::CanopyStatus status);

/// CSV time history: one header line of column names with units (`altitude_m`,
/// `drogue.riser_force_N`, ...), then one line per sample. With canopy_attitude (SM2), five
/// columns per parachute follow the others (`drogue.canopy_alpha_deg`, ...). With geodetic (a
/// round Earth), `latitude_deg` and `longitude_deg` end the line.
class CsvWriter {
 public:
  CsvWriter(std::FILE* file, const std::vector<std::string>& parachute_names,
            bool canopy_attitude = false, bool geodetic = false);
  /// Returns false once any write to the file has failed (the stream's error indicator, set by
  /// every failing fputs/fputc/fwrite, including a buffer flush: disk full, I/O error); errno then
  /// holds the reason. The header row's writes are checked the same way.
  bool Write(const Sample& sample);
  bool ok() const { return std::ferror(file_) == 0; }
  static std::vector<std::string> ColumnNames(const std::vector<std::string>& parachute_names,
                                              bool canopy_attitude = false, bool geodetic = false);

 private:
  std::FILE* file_;
  size_t parachute_count_;
  bool canopy_attitude_;
  bool geodetic_;
};

/// A time history read back from a CSV written by CsvWriter (a `parasim run --out` file or a
/// server recording): the samples and the parachute names of its columns.
struct TimeHistory {
  std::vector<std::string> parachute_names;
  std::vector<Sample> samples;
  /// What was skipped and why (a torn last line), for the reader to show.
  std::vector<std::string> warnings;
};
/// Throws parasim::InputError naming the file, line and column for anything that is not such a
/// file. A last line without its end of line is a row cut short (a recording whose server was
/// killed while writing, docs/recording.md): it is dropped, with a warning in `warnings`.
TimeHistory ReadTimeHistoryCsv(const std::string& path);

/// The records of the run's log (IsRunLogKind), one line each: the parachute records that
/// follow from them (deployed, line stretch, inflated, peak load, ...) are left out.
void PrintEventTable(std::ostream& os, const std::vector<EventRecord>& events);
void PrintPeaks(std::ostream& os, const Peaks& peaks,
                const std::vector<std::string>& parachute_names);

}  // namespace parasim::sim
