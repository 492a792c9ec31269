// `parasim run --out`'s writer: sim::CsvWriter's rows, formatted and written on a thread of its
// own, so that the simulation does not wait for them while a second core is free (at 100 Hz the
// rows cost about half as much as the simulation itself: bench/README.md, parasim_output_bench).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim/results.h"

namespace parasim::app {

class BackgroundCsvWriter {
 public:
  /// Rows handed to the thread at a time.
  static constexpr std::size_t kBatchRows = 512;

  /// Writes to `fd` as sim::CsvWriter does (the same bytes); `fd` stays the caller's, to close
  /// after Finish.
  BackgroundCsvWriter(int fd, const std::vector<std::string>& parachute_names, bool canopy_attitude,
                      bool geodetic);
  /// Finish(), its result lost: call it to know.
  ~BackgroundCsvWriter();
  BackgroundCsvWriter(const BackgroundCsvWriter&) = delete;
  BackgroundCsvWriter& operator=(const BackgroundCsvWriter&) = delete;

  /// Copies the row's values out of the sample into the batch being filled (sim::CsvWriter::
  /// Gather: no allocation) and hands a full batch to the thread, waiting only while it is
  /// still busy with the two before. False once a write has failed (error() says why; the
  /// thread writes nothing more) or after Finish.
  bool Write(const sim::Sample& sample);
  /// Hands over the rest, waits for the thread to write everything and stop. False if a write
  /// failed. Once only; later calls return the same.
  bool Finish();
  /// The errno of the first failed write (0 if none).
  int error() const { return error_.load(std::memory_order_acquire); }
  /// The caller's time in handing batches over (waiting for the thread when it is behind) and
  /// in Finish: what the time history cost the caller beyond copying each row's values out
  /// (timed per batch, not per row: two clock reads a row would cost a twentieth of a run).
  std::chrono::steady_clock::duration caller_wait() const { return caller_wait_; }

 private:
  // kBatchRows rows' values, as sim::CsvWriter::Gather gives them: a compact copy (less to
  // carry from one core's cache to the other's than whole samples).
  struct Batch {
    std::vector<double> numbers;
    std::vector<physics::CanopyStatus> statuses;
    std::vector<int> stages;
    std::size_t rows = 0;
  };
  void Allocate(Batch& batch) const;
  void HandOver();  // filling_ to handed_, waiting while handed_ is taken
  void Run();       // the thread

  sim::CsvWriter writer_;  ///< the thread's, once started (its per-row state on lines of its own)
  // The caller's, on cache lines apart from the thread's (as writer_'s per-row state is).
  alignas(sim::CsvWriter::kCacheLinePairBytes) Batch filling_;
  // One row gathered, before it is streamed to filling_.
  std::vector<double> gathered_numbers_;
  std::vector<physics::CanopyStatus> gathered_statuses_;
  std::vector<int> gathered_stages_;
  alignas(sim::CsvWriter::kCacheLinePairBytes) std::mutex mutex_;
  std::condition_variable changed_;
  Batch handed_;              ///< under mutex_: for the thread to take
  bool handed_full_ = false;  ///< under mutex_
  bool done_ = false;         ///< under mutex_: no batch will follow
  std::atomic<int> error_{0};
  std::chrono::steady_clock::duration caller_wait_{0};
  bool finished_ = false;
  bool finish_ok_ = false;
  std::thread thread_;
};

}  // namespace parasim::app
