#include "app/background_csv_writer.h"

#include <cstdint>
#include <cstring>
#include <utility>

// Non-temporal stores where x86-64 has them; ThreadSanitizer does not see the intrinsics'
// stores, so its builds copy plainly and check the hand-over of every row.
#if defined(__SSE2__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define PARASIM_STREAMED_STORES 1
#include <emmintrin.h>
#endif

namespace parasim::app {
namespace {

// Copies n values to a batch with non-temporal stores. The batch's lines were last read by the
// writing thread, on the other core: ordinary stores each wait for their line to be taken back
// from that core's cache, and the simulation's own stores after them stall behind them
// (bench/README.md: SM1's ARD run with --out at 0.80 of the speed without it, 0.91 streamed).
// Streamed stores write whole lines without reading them first; the writing thread then reads
// them from memory, off the simulation's path.
template <typename T>
void StreamCopy(const T* from, std::size_t n, T* to) {
#ifdef PARASIM_STREAMED_STORES
  static_assert(sizeof(T) == 8 || sizeof(T) == 4);
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (sizeof(T) == 8) {
      long long bits;
      std::memcpy(&bits, &from[i], 8);
      _mm_stream_si64(reinterpret_cast<long long*>(&to[i]), bits);
    } else {
      int bits;
      std::memcpy(&bits, &from[i], 4);
      _mm_stream_si32(reinterpret_cast<int*>(&to[i]), bits);
    }
  }
#else
  std::memcpy(to, from, n * sizeof(T));
#endif
}

}  // namespace

BackgroundCsvWriter::BackgroundCsvWriter(int fd, const std::vector<std::string>& parachute_names,
                                         bool canopy_attitude, bool geodetic)
    : writer_(fd, parachute_names, canopy_attitude, geodetic) {
  Allocate(filling_);
  Allocate(handed_);
  gathered_numbers_.resize(writer_.number_count());
  gathered_statuses_.resize(writer_.parachute_count());
  gathered_stages_.resize(writer_.parachute_count());
  thread_ = std::thread([this] { Run(); });
}

void BackgroundCsvWriter::Allocate(Batch& batch) const {
  batch.numbers.resize(kBatchRows * writer_.number_count());
  batch.statuses.resize(kBatchRows * writer_.parachute_count());
  batch.stages.resize(kBatchRows * writer_.parachute_count());
}

BackgroundCsvWriter::~BackgroundCsvWriter() { Finish(); }

bool BackgroundCsvWriter::Write(const sim::Sample& sample) {
  if (finished_ || error() != 0) return false;
  const std::size_t row = filling_.rows++;
  const std::size_t parachutes = writer_.parachute_count(), numbers = writer_.number_count();
  writer_.Gather(sample, gathered_numbers_.data(), gathered_statuses_.data(),
                 gathered_stages_.data());
  StreamCopy(gathered_numbers_.data(), numbers, &filling_.numbers[row * numbers]);
  StreamCopy(gathered_statuses_.data(), parachutes, &filling_.statuses[row * parachutes]);
  StreamCopy(gathered_stages_.data(), parachutes, &filling_.stages[row * parachutes]);
  if (filling_.rows == kBatchRows) HandOver();
  return error() == 0;
}

void BackgroundCsvWriter::HandOver() {
#ifdef PARASIM_STREAMED_STORES
  _mm_sfence();  // the streamed rows before the batch is handed over (the lock orders them too)
#endif
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !handed_full_; });
  std::swap(filling_, handed_);
  handed_full_ = true;
  filling_.rows = 0;
  lock.unlock();
  changed_.notify_all();
  caller_wait_ += std::chrono::steady_clock::now() - start;
}

void BackgroundCsvWriter::Run() {
  Batch writing;
  Allocate(writing);
  const std::size_t numbers = writer_.number_count(), parachutes = writer_.parachute_count();
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return handed_full_ || done_; });
      if (!handed_full_) break;  // done, and nothing left
      std::swap(writing, handed_);
      handed_full_ = false;
    }
    changed_.notify_all();
    if (error() != 0) continue;  // drain, write nothing more
    for (std::size_t i = 0; i < writing.rows; ++i) {
      if (!writer_.WriteRow(&writing.numbers[i * numbers], &writing.statuses[i * parachutes],
                            &writing.stages[i * parachutes])) {
        break;
      }
    }
    writing.rows = 0;
    if (!writer_.ok()) error_.store(writer_.error(), std::memory_order_release);
  }
  if (error() == 0 && !writer_.Flush()) error_.store(writer_.error(), std::memory_order_release);
}

bool BackgroundCsvWriter::Finish() {
  if (finished_) return finish_ok_;
  finished_ = true;
  const auto start = std::chrono::steady_clock::now();
  if (filling_.rows > 0) HandOver();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
  thread_.join();
  caller_wait_ += std::chrono::steady_clock::now() - start;
  finish_ok_ = error() == 0;
  return finish_ok_;
}

}  // namespace parasim::app
