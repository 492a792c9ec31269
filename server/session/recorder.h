// Full-rate recording of a session to the data directory, so that nothing a client missed is
// lost. Layout (docs/recording.md):
//   <data_dir>/<session_id>/run-<n>/state.csv    every sample, the columns of `parasim run --out`
//   <data_dir>/<session_id>/run-<n>/events.csv   seq,sim_time_s,wall_time_ns,name,kind,...
//   <data_dir>/<session_id>/run-<n>/session.yaml mission name, model, clock mode, settings
// Files are flushed at every event and closed on Close() (or destruction).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "session/session.h"
#include "sim/results.h"

namespace parasim::session {

class Recorder {
 public:
  Recorder() = default;
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Opens run-<run> of the session under data_dir (creating folders). Error if not writable.
  Status Open(const std::string& data_dir, const Session& session, int run);
  void WriteSample(const sim::Sample& sample);
  void WriteEvent(const SessionEvent& event, int64_t wall_time_ns);
  void Flush();
  void Close();
  bool is_open() const { return state_ != nullptr; }
  const std::string& folder() const { return folder_; }

 private:
  std::FILE* state_ = nullptr;
  std::FILE* events_ = nullptr;
  std::unique_ptr<sim::CsvWriter> writer_;
  std::string folder_;
};

}  // namespace parasim::session
