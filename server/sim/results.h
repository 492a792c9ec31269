// What a simulation produces (MODEL.md, "Results"): samples at the output rate, the event log,
// the peaks; and their text forms (CSV time history, event table).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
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
  // What sensors respond to (sensors/sensors.h; docs/hil.md). Not in the time history or a
  // checkpoint: a restored simulation's first sample has them zero.
  Eigen::Vector3d specific_force_B_m_s2 = Eigen::Vector3d::Zero();  ///< (aero + riser) / m
  Eigen::Vector3d angular_acceleration_B_rad_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d cg_B_m = Eigen::Vector3d::Zero();  ///< the payload's CG now
  double static_pressure_Pa = 0;
  /// Round Earth only (north_m, east_m are then arcs from the start; altitude_m geodetic).
  bool has_geodetic = false;
  double latitude_deg = 0, longitude_deg = 0;
  std::vector<ParachuteSample> parachutes;
};

/// A numeric column of a time history: its name (the quantity and its unit) and the member of
/// the record that holds it.
template <typename Record>
struct NumberColumn {
  const char* name;
  double Record::*member;
};

/// The one list of a time history's number columns and their order (sim::CsvWriter writes them,
/// ReadTimeHistoryCsv reads them, a checkpoint keeps a sample in the same order): first the
/// payload's, then per parachute its status, its stage and kParachuteLoadColumns (named
/// "<parachute>.<name>"), then with SM2 kCanopyColumns per parachute, then with a round Earth
/// latitude_deg and longitude_deg.
inline constexpr NumberColumn<Sample> kPayloadColumns[] = {
    {"time_s", &Sample::time_s},
    {"north_m", &Sample::north_m},
    {"east_m", &Sample::east_m},
    {"altitude_m", &Sample::altitude_m},
    {"v_north_m_s", &Sample::v_north_m_s},
    {"v_east_m_s", &Sample::v_east_m_s},
    {"v_down_m_s", &Sample::v_down_m_s},
    {"airspeed_m_s", &Sample::airspeed_m_s},
    {"mach", &Sample::mach},
    {"dynamic_pressure_Pa", &Sample::dynamic_pressure_Pa},
    {"density_kg_m3", &Sample::density_kg_m3},
    {"alpha_deg", &Sample::alpha_deg},
    {"beta_deg", &Sample::beta_deg},
    {"flight_path_deg", &Sample::flight_path_deg},
    {"roll_deg", &Sample::roll_deg},
    {"pitch_deg", &Sample::pitch_deg},
    {"yaw_deg", &Sample::yaw_deg},
    {"e0", &Sample::e0},
    {"e1", &Sample::e1},
    {"e2", &Sample::e2},
    {"e3", &Sample::e3},
    {"p_deg_s", &Sample::p_deg_s},
    {"q_deg_s", &Sample::q_deg_s},
    {"r_deg_s", &Sample::r_deg_s},
    {"load_factor_g", &Sample::load_factor_g},
    {"mass_kg", &Sample::mass_kg},
    {"path_length_m", &Sample::path_length_m},
};
inline constexpr NumberColumn<ParachuteSample> kParachuteLoadColumns[] = {
    {"drag_area_m2", &ParachuteSample::drag_area_m2},
    {"canopy_force_N", &ParachuteSample::canopy_force_N},
    {"riser_force_N", &ParachuteSample::riser_force_N},
    {"strain", &ParachuteSample::strain},
    {"speed_m_s", &ParachuteSample::speed_m_s},
    {"added_mass_kg", &ParachuteSample::added_mass_kg},
};
inline constexpr NumberColumn<ParachuteSample> kCanopyColumns[] = {
    {"canopy_alpha_deg", &ParachuteSample::canopy_alpha_deg},
    {"canopy_roll_deg", &ParachuteSample::canopy_roll_deg},
    {"canopy_pitch_deg", &ParachuteSample::canopy_pitch_deg},
    {"canopy_yaw_deg", &ParachuteSample::canopy_yaw_deg},
    {"bridle_force_N", &ParachuteSample::bridle_force_N},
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
///
/// Every number is the shortest text that reads back as the identical double
/// (FormatShortest: std::to_chars' shortest form), the time included. The one writer of both
/// `parasim run --out` and the server's recordings: rows are formatted into a buffer of its own
/// (allocated once; no allocation per row) and written to the file descriptor with write(2) in
/// large blocks, always of whole rows: when the buffer cannot take another row, and at Flush.
/// A column whose value has the same bits as in the row before reuses its text.
class CsvWriter {
 public:
  static constexpr std::size_t kDefaultBufferBytes = std::size_t{256} << 10;
  /// A repeated number's text is copied as this many bytes (its longest), whatever its length.
  static constexpr std::size_t kCellCopyBytes = 24;
  /// Two cache lines: x86's adjacent-line prefetch moves lines in pairs between cores.
  static constexpr std::size_t kCacheLinePairBytes = 128;

  /// Writes to `fd`, which stays the caller's (to close, fsync, ...): the file is taken to be
  /// empty and written only by this writer (whole_row_bytes counts from its start). The header
  /// row is buffered at once. `buffer_bytes` is raised to hold at least three rows.
  CsvWriter(int fd, const std::vector<std::string>& parachute_names, bool canopy_attitude = false,
            bool geodetic = false, std::size_t buffer_bytes = kDefaultBufferBytes);
  /// Flushes what is buffered (a failure is then lost: call Flush to know).
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Appends one row. False once any write has failed (disk full, I/O error, a file size
  /// limit: error() tells why); nothing more is written then.
  bool Write(const Sample& sample);

  /// A row's values in the order of its columns: number_count() numbers, and a status and a
  /// stage per parachute. Gather copies them out of a sample and touches nothing of the writer
  /// (another thread may call it while one writes: app::BackgroundCsvWriter); WriteRow appends
  /// their row, as Write does.
  std::size_t number_count() const { return cells_.size(); }
  std::size_t parachute_count() const { return parachute_count_; }
  void Gather(const Sample& sample, double* numbers, physics::CanopyStatus* statuses,
              int* stages) const;
  bool WriteRow(const double* numbers, const physics::CanopyStatus* statuses, const int* stages);
  /// Writes out every buffered row. False once any write has failed.
  bool Flush();
  bool ok() const { return error_ == 0; }
  /// The errno of the first failed write (0 if none).
  int error() const { return error_; }
  /// The length of the file up to the end of its last whole row: the bytes written, or after a
  /// failed write (which may have written part of a row) the bytes before that part.
  std::uint64_t whole_row_bytes() const { return whole_row_bytes_; }

  static std::vector<std::string> ColumnNames(const std::vector<std::string>& parachute_names,
                                              bool canopy_attitude = false, bool geodetic = false);

 private:
  // One numeric column of the last row: the bits of its value and where its text is, in the
  // buffer (a whole row back: long since stored, so it is read back at full speed) or, before
  // the first row, kZeroText.
  struct Cell {
    std::uint64_t bits = 0;  // +0.0
    const char* text = kZeroText;
    std::size_t length = 1;
  };
  static constexpr char kZeroText[kCellCopyBytes] = "0";
  char* PutNumber(char* out, double value, Cell& cell);
  bool WriteOut(const char* data, std::size_t size);

  // Fixed at construction, and all that Gather and the counts read: another thread may read
  // them for every row while this writer's thread writes rows.
  int fd_;
  std::size_t parachute_count_;
  bool canopy_attitude_;
  bool geodetic_;
  std::size_t max_row_bytes_;  ///< a row's longest text, plus FormatShortest's room
  std::size_t capacity_;
  std::unique_ptr<char[]> buffer_;
  std::vector<Cell> cells_;  ///< one per numeric column, in their order (the texts change)
  // Write's row, Gathered.
  std::vector<double> numbers_;
  std::vector<physics::CanopyStatus> statuses_;
  std::vector<int> stages_;
  // Changed by every row: on cache lines of their own, apart from the fields above, so that a
  // thread gathering rows does not take a cache miss on each as the writing thread changes
  // these (bench/README.md: `--out` at 0.70 of the speed without it before, 0.77 after). The
  // alignment also pads the class to a multiple of the pair: nothing after it shares them.
  alignas(kCacheLinePairBytes) std::size_t used_ = 0;  ///< the end of the rows in the buffer
  std::size_t flushed_ = 0;  ///< the end of those written out (Flush rewinds both if it can)
  std::uint64_t whole_row_bytes_ = 0;
  int error_ = 0;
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
