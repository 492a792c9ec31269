#include "app/background_csv_writer.h"

#include <utility>

namespace parasim::app {

BackgroundCsvWriter::BackgroundCsvWriter(int fd, const std::vector<std::string>& parachute_names,
                                         bool canopy_attitude, bool geodetic)
    : writer_(fd, parachute_names, canopy_attitude, geodetic) {
  Allocate(filling_);
  Allocate(handed_);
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
  const std::size_t parachutes = writer_.parachute_count();
  writer_.Gather(sample, &filling_.numbers[row * writer_.number_count()],
                 &filling_.statuses[row * parachutes], &filling_.stages[row * parachutes]);
  if (filling_.rows == kBatchRows) HandOver();
  return error() == 0;
}

void BackgroundCsvWriter::HandOver() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !handed_full_; });
  std::swap(filling_, handed_);
  handed_full_ = true;
  filling_.rows = 0;
  lock.unlock();
  changed_.notify_all();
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
  if (filling_.rows > 0) HandOver();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
  thread_.join();
  finish_ok_ = error() == 0;
  return finish_ok_;
}

}  // namespace parasim::app
