#include "session/cpu_partition.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace parasim::session {

std::vector<int> CpusSparingTheLowest(std::vector<int> allowed) {
  std::sort(allowed.begin(), allowed.end());
  allowed.erase(std::unique(allowed.begin(), allowed.end()), allowed.end());
  if (allowed.size() >= 2) allowed.erase(allowed.begin());
  return allowed;
}

std::vector<int> ThisThreadsCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

namespace {

cpu_set_t SetOf(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int cpu : cpus) CPU_SET(cpu, &set);
  return set;
}

double Seconds(const timespec& t) { return static_cast<double>(t.tv_sec) + 1e-9 * t.tv_nsec; }

}  // namespace

std::string PinThisThread(const std::vector<int>& cpus) {
  const cpu_set_t set = SetOf(cpus);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  return rc == 0 ? std::string() : std::strerror(rc);
}

CpuPartition PartitionThisThreadsCpus() {
  CpuPartition partition;
  const std::vector<int> allowed = ThisThreadsCpus();
  const std::vector<int> bulk = CpusSparingTheLowest(allowed);
  if (bulk.size() == allowed.size()) {
    partition.why_not = fmt::format(
        "cpu_partition needs two or more CPUs, this process has {}; every thread runs on every "
        "CPU",
        allowed.size());
  } else if (const std::string error = PinThisThread({allowed.front()}); !error.empty()) {
    partition.why_not = fmt::format(
        "cpu_partition cannot pin the server to CPU {}: {}; every thread runs on every CPU",
        allowed.front(), error);
  } else {
    partition.interactive = allowed.front();
    partition.bulk = bulk;
  }
  return partition;
}

bool SplitNext(bool split_now, int bulk_jobs, int bulk_cpus, double interactive_cpus) {
  if (bulk_jobs <= 0 || bulk_jobs > bulk_cpus) return false;
  return split_now ? interactive_cpus <= kJoinAboveCpus : interactive_cpus < kSplitBelowCpus;
}

WhileBulkCpuPartition::WhileBulkCpuPartition(std::vector<int> allowed, bool bulk_apart)
    : bulk_apart_(bulk_apart) {
  std::sort(allowed.begin(), allowed.end());
  allowed.erase(std::unique(allowed.begin(), allowed.end()), allowed.end());
  allowed_ = std::move(allowed);
  if (allowed_.size() >= 2) bulk_cpus_ = CpusSparingTheLowest(allowed_);
}

std::string WhileBulkCpuPartition::why_not() const {
  if (usable()) return "";
  return fmt::format(
      "cpu_partition needs two or more CPUs, this process has {}; every thread runs on every CPU",
      allowed_.size());
}

std::string WhileBulkCpuPartition::AddThisBulkThread() {
  clockid_t clock;
  const bool has_clock = pthread_getcpuclockid(pthread_self(), &clock) == 0;
  std::lock_guard<std::mutex> lock(mutex_);
  bulk_tids_.push_back(static_cast<pid_t>(syscall(SYS_gettid)));
  if (has_clock) bulk_clocks_.push_back(clock);
  return split_ || (bulk_apart_ && usable()) ? PinThisThread(bulk_cpus_) : "";
}

double WhileBulkCpuPartition::InteractiveCpuSeconds() const {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  double seconds = Seconds(t);
  for (clockid_t clock : bulk_clocks_) {
    if (clock_gettime(clock, &t) == 0) seconds -= Seconds(t);
  }
  return seconds;
}

void WhileBulkCpuPartition::MoveThreads(bool split) {
  const cpu_set_t interactive = SetOf(split ? std::vector<int>{allowed_.front()} : allowed_);
  const cpu_set_t bulk = SetOf(split || bulk_apart_ ? bulk_cpus_ : allowed_);
  std::error_code error;
  int moved = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", error)) {
    pid_t tid = 0;
    try {
      tid = static_cast<pid_t>(std::stol(task.path().filename().string()));
    } catch (const std::exception&) {
      continue;
    }
    const bool is_bulk = std::find(bulk_tids_.begin(), bulk_tids_.end(), tid) != bulk_tids_.end();
    const cpu_set_t& set = is_bulk ? bulk : interactive;
    // A thread that has just ended (ESRCH) needs nothing; threads started afterwards inherit
    // the mask of the thread that starts them.
    if (sched_setaffinity(tid, sizeof set, &set) == 0) ++moved;
  }
  if (split) {
    spdlog::debug(
        "cpu_partition: bulk work on CPU {}, {} threads on CPU {} (they used {:.2f} of a CPU)",
        fmt::join(bulk_cpus_, ","), moved, allowed_.front(), interactive_cpus_);
  } else {
    spdlog::debug("cpu_partition: {} threads back on every CPU", moved);
  }
}

void WhileBulkCpuPartition::Update(int bulk_jobs, int64_t steady_ns) {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !usable()) return;  // another bulk thread is at it
  // Bulk work counts as running until kHold_ns after the last job was seen.
  if (bulk_jobs > 0) {
    last_bulk_work_ns_ = steady_ns;
    last_bulk_jobs_ = bulk_jobs;
  } else if (last_bulk_work_ns_ < 0 || steady_ns - last_bulk_work_ns_ >= kHold_ns) {
    last_bulk_jobs_ = 0;
  }
  const int64_t since = steady_ns - window_start_ns_;
  if (window_start_ns_ < 0 || since >= 2 * kWindow_ns) {
    // No measure of the recent use (the first call, or none for a while: bulk work arriving
    // after a pause): a new window, and no split before it has been measured.
    window_start_ns_ = steady_ns;
    window_start_cpu_s_ = InteractiveCpuSeconds();
    interactive_cpus_ = std::numeric_limits<double>::infinity();
  } else if (since >= kWindow_ns) {
    const double cpu_s = InteractiveCpuSeconds();
    interactive_cpus_ = (cpu_s - window_start_cpu_s_) / (1e-9 * static_cast<double>(since));
    window_start_ns_ = steady_ns;
    window_start_cpu_s_ = cpu_s;
  }
  const bool next =
      SplitNext(split_, last_bulk_jobs_, static_cast<int>(bulk_cpus_.size()), interactive_cpus_);
  if (next == split_) return;
  MoveThreads(next);
  split_ = next;
  if (next) ++splits_;
}

bool WhileBulkCpuPartition::split() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return split_;
}

uint64_t WhileBulkCpuPartition::splits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return splits_;
}

}  // namespace parasim::session
