// The server's recordings (docs/recording.md) read back for history: a session's runs under
// <data_dir>/<session_id>/<start>-run-<n>/, their state.csv as state rows and their events.csv
// as events. Plain files, no DDS: the gateway reads the data directory of a server on its host.
//
// state.csv has simulated time only. A row's wall time is estimated from anchors whose wall time
// is known: the recorded events (each carries the server's wall_time_ns) and the samples the
// gateway itself received; between two anchors it is interpolated linearly in simulated time,
// outside them extrapolated at the run's time scale (1 for a clock that is not real time).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "gateway/hub.h"

namespace parasim::gateway {

struct RunFolder {
  std::string path;
  std::uint32_t run = 0;
};

/// The run folders of `session_id` under `data_dir`, oldest first (folder names sort in time);
/// empty if there are none. INVALID_ARGUMENT for a session id that is not an identifier.
StatusOr<std::vector<RunFolder>> ListRuns(const std::string& data_dir,
                                          const std::string& session_id);

struct WallAnchor {
  double sim_time_s = 0;
  std::int64_t wall_time_ns = 0;
};

struct RecordedRun {
  std::uint32_t run = 0;
  std::string clock_mode;  // session.yaml's, e.g. "REAL_TIME"
  double time_scale = 1;
  std::shared_ptr<const RowLayout> layout;
  std::vector<StateRow> rows;  // wall_time_ns estimated (see above)
  std::vector<client::EventSample> events;
  std::vector<std::string> warnings;  // a torn last line, unreadable cells
};

/// Reads a run folder. `extra_anchors` (the gateway's own samples of that run) refine the wall
/// times. Files larger than `max_bytes` are refused (RESOURCE_EXHAUSTED), a missing or malformed
/// state.csv is INVALID_ARGUMENT naming the file and line.
StatusOr<RecordedRun> ReadRun(const RunFolder& folder, const std::string& server_id,
                              const std::string& session_id,
                              const std::vector<WallAnchor>& extra_anchors,
                              std::uint64_t max_bytes = 512ull << 20);

/// Wall time at `sim_time_s` from anchors sorted by simulated time (see above).
std::int64_t EstimateWallTime(const std::vector<WallAnchor>& anchors, double sim_time_s,
                              double seconds_per_wall_second);

}  // namespace parasim::gateway
