#pragma once
// How the server's threads share the CPUs between interactive work (the transport, the workers:
// lockstep STEPs, real-time ticks, replies) and bulk work (the bulk threads: long STEPs and
// RUN_UNTILs past their first slice, as-fast-as-possible sessions). Linux CPU affinity.
//
// Why: on a machine whose CPUs report no shared cache (a VM), the kernel places a waking thread
// on an idle CPU only among its own, so a lockstep STEP's threads often wake on the CPU a bulk
// thread holds and wait for it; a nice value or SCHED_IDLE alone does not keep them apart
// (docs/hil.md, README "Performance").

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <sys/types.h>
#include <time.h>

namespace parasim::session {

/// ServerConfig::cpu_partition's values, in the order the help and the errors list them: off;
/// always (PartitionThisThreadsCpus); while_bulk (WhileBulkCpuPartition).
inline const std::vector<std::string> kCpuPartitionModes = {"off", "always", "while_bulk"};

/// The CPUs of `allowed` but its lowest, if it has two or more; otherwise `allowed` as it is
/// (ManagerOptions::bulk_spare_cpu), sorted, each once.
std::vector<int> CpusSparingTheLowest(std::vector<int> allowed);

/// The calling thread's CPUs (its affinity mask), in increasing order; empty if unreadable.
std::vector<int> ThisThreadsCpus();

/// Pins the calling thread to `cpus`; an error message, or "" if it is pinned.
std::string PinThisThread(const std::vector<int>& cpus);

/// What PartitionThisThreadsCpus did: the CPU the calling thread is pinned to and the CPUs for
/// the bulk threads (ManagerOptions::bulk_cpus), or, if nothing was pinned, an empty `bulk` and
/// why not.
struct CpuPartition {
  int interactive = -1;
  std::vector<int> bulk;
  std::string why_not;
};

/// Splits the calling thread's CPUs between interactive and bulk work for good (ServerConfig::
/// cpu_partition "always"): pins the calling thread to the lowest of them, so that every thread
/// it starts afterwards (the transport's, the workers) runs there, and leaves the others to the
/// bulk threads. With fewer than two CPUs, or if the thread cannot be pinned, it pins nothing.
CpuPartition PartitionThisThreadsCpus();

/// Whether the CPUs should be split for the next while (WhileBulkCpuPartition): only while bulk
/// work runs and fits on the bulk CPUs (`bulk_jobs`, the bulk sessions queued or in a slice, at
/// most `bulk_cpus`: the split then costs it nothing, one job runs on one CPU), and only while
/// the interactive threads need at most part of one CPU, so that their confinement to one costs
/// them little. `interactive_cpus`: the CPU time the interactive threads used over the last
/// window, in CPUs (0.5: half of one; infinity: not measured yet). Split below kSplitBelowCpus,
/// joined again above kJoinAboveCpus (a little hysteresis against a use that wavers). The
/// bounds leave room: a lockstep client stepping as fast as it can uses 0.28-0.36 of a CPU,
/// 500 real-time sessions at 50 Hz 0.55, and their events arrive in bursts that need both CPUs.
inline constexpr double kSplitBelowCpus = 0.4;
inline constexpr double kJoinAboveCpus = 0.5;
bool SplitNext(bool split_now, int bulk_jobs, int bulk_cpus, double interactive_cpus);

/// ServerConfig::cpu_partition "while_bulk": while bulk work runs, fits on every CPU but the
/// lowest, and the interactive threads use little CPU (SplitNext), the bulk threads are moved to
/// every CPU but the lowest and every other thread of the process to the lowest; otherwise every
/// thread runs on every CPU. The split ends when the bulk work has ended (after kHold_ns without
/// any, so that a client's consecutive RUN_UNTILs do not move the threads back and forth), when
/// more bulk jobs run than the bulk CPUs hold, or when the interactive threads need more CPU.
/// Thread-safe: the bulk threads call it.
class WhileBulkCpuPartition {
 public:
  static constexpr int64_t kWindow_ns = 200'000'000;  // the interactive CPU use measured over
  static constexpr int64_t kHold_ns = 200'000'000;

  /// `allowed`: the CPUs the process may use (its main thread's, before any is pinned).
  /// `bulk_apart`: the bulk threads keep to bulk_cpus() when not split too (bulk_spare_cpu).
  explicit WhileBulkCpuPartition(std::vector<int> allowed, bool bulk_apart = false);

  /// Two or more CPUs; otherwise it does nothing (why_not says why).
  bool usable() const { return !bulk_cpus_.empty(); }
  std::string why_not() const;
  const std::vector<int>& bulk_cpus() const { return bulk_cpus_; }
  int interactive_cpu() const { return allowed_.empty() ? -1 : allowed_.front(); }

  /// Called by each bulk thread as it starts: its CPU time is bulk work, and it moves with the
  /// split (pinned to bulk_cpus() if the CPUs are split now: an error message, or "").
  std::string AddThisBulkThread();

  /// Called by the bulk threads between slices and when they wait: `bulk_jobs`, the bulk
  /// sessions queued or in a slice; `steady_ns`, the monotonic clock. Moves the threads when
  /// SplitNext says so.
  void Update(int bulk_jobs, int64_t steady_ns);

  bool split() const;
  /// How many times the threads were moved to the lowest CPU (for tests and the log).
  uint64_t splits() const;

 private:
  // CPU seconds of the whole process and of the bulk threads.
  double InteractiveCpuSeconds() const;
  void MoveThreads(bool split);

  std::vector<int> allowed_;
  std::vector<int> bulk_cpus_;
  bool bulk_apart_ = false;
  mutable std::mutex mutex_;
  std::vector<pid_t> bulk_tids_;
  std::vector<clockid_t> bulk_clocks_;
  bool split_ = false;
  uint64_t splits_ = 0;
  int64_t window_start_ns_ = -1;
  double window_start_cpu_s_ = 0;
  double interactive_cpus_ = 0;  // over the last whole window
  int64_t last_bulk_work_ns_ = -1;
  int last_bulk_jobs_ = 0;  // the bulk jobs last seen, 0 once kHold_ns has passed without any
};

}  // namespace parasim::session
