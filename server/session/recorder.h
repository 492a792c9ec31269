// Full-rate recording of a session to the data directory, so that nothing a client missed is
// lost. Layout (docs/recording.md):
//   <data_dir>/<session_id>/<run>/state.csv    every sample, the columns of `parasim run --out`
//   <data_dir>/<session_id>/<run>/events.csv   seq,sim_time_s,wall_time_ns,name,kind,...
//   <data_dir>/<session_id>/<run>/session.yaml mission name, model, clock mode, settings
//   <data_dir>/<session_id>/<run>/checkpoint.txt the latest checkpoint of the simulation, if the
//                                                server takes them (WriteCheckpoint)
// where <run> is "<UTC start, yyyymmddTHHMMSSZ>-run-<n>" (n: the run number, Session::run_number),
// with "-2", "-3", ... appended if that folder exists already. The folders are also the server's
// memory of the run numbers it has used (HighestRecordedRun).
//
// Never lost, never overwritten, never outside data_dir:
// - The session folder is one identifier (common/identifier.h) below data_dir, and must be a real
//   folder there (a symlink is refused), checked after resolving data_dir's own symlinks.
// - Every run gets a folder of its own, made with one exclusive mkdir (EEXIST: the next name),
//   so a later session with the same id (after a server restart too) never reuses it, and its
//   files are created exclusively ("wx").
// - Whole lines: state.csv's rows are formatted by sim::CsvWriter (the writer of `parasim run
//   --out`) into its buffer and written out only as whole rows (kFlushInterval_ms of wall time
//   since the last flush, kFlushRows rows, a full buffer, every event, Close; the manager also
//   flushes after every command); events are written out as they come, before they are
//   streamed. What is written out survives a SIGKILL of the server; Close() also fsyncs. A kill
//   during a write (the kernel stops copying between pages) or a short write by the kernel (disk
//   full, a file size limit) can end a file inside a row: readers (sim::ReadTimeHistoryCsv,
//   ReadEventsCsv) drop a last line without its newline with a warning.
// - Every write is checked: the first failure is returned (and the recording should be closed);
//   a file whose write failed is cut back, at Close(), to the end of its last whole row.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "session/session.h"
#include "sim/results.h"

namespace parasim::session {

/// The run number in the name of a run folder ("20261221T211402Z-run-7", "...-run-7-2": 7), or
/// nothing for a name that is not one.
std::optional<uint32_t> RunOfFolderName(const std::string& name);

/// A new run folder <data_dir>/<session_id>/<UTC>-run-<run> with the checks and names of
/// Recorder::Open (for a campaign session, which records its runs.csv there): its path.
StatusOr<std::string> MakeRunFolder(const std::string& data_dir, const std::string& session_id,
                                    uint32_t run, int64_t wall_time_ns);

/// The highest run number among the run folders <data_dir>/<session id>/<run> (0 if none, or if
/// data_dir does not exist). Symbolic links are not followed; folders that cannot be read are
/// skipped with a warning. A server starts its run numbers above it.
uint32_t HighestRecordedRun(const std::string& data_dir);

/// The header line of events.csv (without its newline): written by Recorder, read by
/// ReadEventsCsv.
inline constexpr const char* kEventsCsvHeader =
    "seq,sim_time_s,wall_time_ns,name,kind,parachute,altitude_m,airspeed_m_s,load_factor_g,"
    "riser_force_N,message";

/// One row of a recording's events.csv, as Recorder::WriteEvent wrote it.
struct RecordedEvent {
  uint64_t seq = 0;
  double sim_time_s = 0;  ///< to the microsecond: the file has 6 decimals
  int64_t wall_time_ns = 0;
  std::string name;
  std::string kind;       ///< "timeline", "parachute_deployed", ... (docs/recording.md)
  std::string parachute;  ///< empty if none
  double altitude_m = 0, airspeed_m_s = 0, load_factor_g = 0, riser_force_N = 0;  ///< 9 digits
  std::string message;
};

struct RecordedEvents {
  std::vector<RecordedEvent> events;
  /// What was skipped and why (a torn last line), for the reader to show.
  std::vector<std::string> warnings;
};

/// Reads a recording's events.csv. Throws parasim::InputError naming the file, the line and the
/// column for anything that is not such a file. A last line without its end of line is a row cut
/// short (a server killed while writing it, docs/recording.md): dropped, with a warning in
/// `warnings`, as sim::ReadTimeHistoryCsv does for state.csv.
RecordedEvents ReadEventsCsv(const std::string& path);

/// What a run folder's session.yaml says (Recorder::Open wrote it).
struct RecordedRun {
  std::string folder;  ///< the run folder
  std::string session_id;
  uint32_t run = 0;
  uint32_t restored_from_run = 0;  ///< the run it continues from a checkpoint (RESTORE), or 0
  std::string mission_name, mission_file;
  std::string model;
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 1, stream_rate_hz = 50;
  int64_t created_wall_time_ns = 0, started_wall_time_ns = 0;
  /// Who is answerable for the session (CommandRequest::principal of its CREATE, with DDS
  /// Security; empty without, and in folders written before it was recorded): a restarted
  /// server offers the run back to this owner (docs/security.md, the hil role).
  std::string owner;
};

/// Reads <folder>/session.yaml. INVALID_ARGUMENT naming the file for one that is missing or is
/// not such a file.
StatusOr<RecordedRun> ReadRecordedRun(const std::string& folder);

/// The run folder of run `run` in data_dir (<data_dir>/<session id>/<start>-run-<run>), read
/// as ReadRecordedRun does. NOT_FOUND if no session folder holds it. Only folders directly
/// below data_dir's session folders are looked at, and symbolic links are not followed: a run
/// number can name nothing outside the data directory.
StatusOr<RecordedRun> FindRecordedRun(const std::string& data_dir, uint32_t run);

/// The journal of ended runs, <data_dir>/ended_runs.txt: one line "<run> <session id> <why>"
/// per run that ended (FINISHED, FAULTED, RESET, DELETE, an offer declined). A run that ends
/// otherwise (the server killed, or stopped by a signal) is not in it, and a restarted server
/// offers it back from its last checkpoint (OfferedRuns, docs/checkpoints.md).
inline constexpr const char* kEndedRunsFile = "ended_runs.txt";
/// Appends one line and fsyncs it. INTERNAL with the file and the reason if it cannot.
Status AppendEndedRun(const std::string& data_dir, uint32_t run, const std::string& session_id,
                      const std::string& why);

/// A run a restarted server offers back (docs/checkpoints.md): for every session folder of
/// data_dir, its newest run (the highest run number) if it has a checkpoint.txt and is not in
/// the journal of ended runs.
struct OfferedRun {
  RecordedRun recorded;
  std::string checkpoint;  ///< the blob of checkpoint.txt
  double sim_time_s = 0;   ///< of the checkpoint
};
/// The offers, in session id order; a folder that cannot be read (or a checkpoint that does not
/// decode) is skipped with a warning.
std::vector<OfferedRun> OfferedRuns(const std::string& data_dir);

class Recorder {
 public:
  /// Wall time between two flushes of state.csv while samples arrive (events flush at once).
  static constexpr int kFlushInterval_ms = 200;
  /// Rows between two flushes of state.csv at most.
  static constexpr int kFlushRows = 128;

  Recorder() = default;
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Creates a new run folder for run `run` of the session under data_dir (data_dir itself is
  /// created if missing) and opens its files. INVALID_ARGUMENT if the session id is not an
  /// identifier or its folder is not a plain folder inside data_dir; INTERNAL if the folder or a
  /// file cannot be created or written. `wall_time_ns` (since the epoch) names the run folder;
  /// `owner` goes into session.yaml (RecordedRun::owner).
  Status Open(const std::string& data_dir, const Session& session, uint32_t run,
              int64_t wall_time_ns, const std::string& owner = {});
  /// Appends one row (whole). Not OK once a write failed (the reason, with the file).
  Status WriteSample(const sim::Sample& sample);
  /// Appends one event and flushes both files.
  Status WriteEvent(const SessionEvent& event, int64_t wall_time_ns);
  /// Replaces the run folder's checkpoint.txt with `blob` (sim/checkpoint.h), atomically: written
  /// to .checkpoint.txt.tmp, fsynced, renamed over it, the folder fsynced; a kill at any moment
  /// leaves the previous checkpoint or this one, whole. The recording's rows up to the
  /// checkpoint's sample are flushed first, so that the recording never ends before its
  /// checkpoint. INTERNAL with the file and the reason if a step fails (the recording itself
  /// goes on). Nothing without an open recording.
  Status WriteCheckpoint(const std::string& blob);
  Status Flush();
  /// Flushes, fsyncs and closes; the first failure among those, if any.
  Status Finish();
  /// Finish(), with a failure logged as a warning (Delete, shutdown: nobody to answer to).
  void Close();
  bool is_open() const { return state_fd_ >= 0; }
  /// The run folder of the open (or last) recording.
  const std::string& folder() const { return folder_; }

 private:
  Status WriteError(const char* file, int error_number) const;

  int state_fd_ = -1;
  std::FILE* events_ = nullptr;
  std::unique_ptr<sim::CsvWriter> writer_;  ///< state.csv's rows, while state_fd_ is open
  std::string folder_;
  int rows_since_flush_ = 0;
  long events_flushed_bytes_ = 0;  ///< ftell(events_) at the last successful flush: a row boundary
  bool state_failed_ = false, events_failed_ = false;
  std::chrono::steady_clock::time_point last_flush_;
};

}  // namespace parasim::session
