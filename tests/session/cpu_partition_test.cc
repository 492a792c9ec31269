#include "session/cpu_partition.h"

#include <gtest/gtest.h>

#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

namespace parasim::session {
namespace {

TEST(CpuPartitionTest, TheBulkThreadsSpareTheLowestCpuOnlyWhenThereAreTwoOrMore) {
  using Cpus = std::vector<int>;
  EXPECT_EQ(CpusSparingTheLowest({}), Cpus{});
  EXPECT_EQ(CpusSparingTheLowest({3}), Cpus{3});  // one CPU: nothing to spare
  EXPECT_EQ(CpusSparingTheLowest({0, 1}), Cpus{1});
  EXPECT_EQ(CpusSparingTheLowest({5, 2, 7}), (Cpus{5, 7}));  // the lowest, not the first listed
  EXPECT_EQ(CpusSparingTheLowest({1, 1, 2}), Cpus{2});
}

// The calling thread's CPUs, in increasing order (sched_getaffinity of the thread itself).
std::vector<int> CallingThreadsCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

// Run on a thread of its own, so that the pin does not outlive the test.
TEST(CpuPartitionTest, PartitionPinsTheCallingThreadToItsLowestCpuAndLeavesTheRestToBulk) {
  CpuPartition partition;
  std::vector<int> before, after;
  std::thread([&] {
    before = CallingThreadsCpus();
    partition = PartitionThisThreadsCpus();
    after = CallingThreadsCpus();
  }).join();
  if (before.size() < 2) GTEST_SKIP() << "needs two CPUs, this process may use " << before.size();
  EXPECT_EQ(partition.why_not, "");
  EXPECT_EQ(partition.interactive, before.front());
  EXPECT_EQ(partition.bulk, std::vector<int>(before.begin() + 1, before.end()));
  EXPECT_EQ(after, std::vector<int>{before.front()});
}

TEST(CpuPartitionTest, OnOneCpuPartitionPinsNothingAndSaysWhy) {
  CpuPartition partition;
  std::vector<int> one, after;
  std::thread([&] {
    const int cpu = CallingThreadsCpus().back();
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    ASSERT_EQ(sched_setaffinity(0, sizeof set, &set), 0);
    one = CallingThreadsCpus();
    partition = PartitionThisThreadsCpus();
    after = CallingThreadsCpus();
  }).join();
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(partition.interactive, -1);
  EXPECT_TRUE(partition.bulk.empty());
  EXPECT_NE(partition.why_not.find("cpu_partition needs two or more CPUs, this process has 1"),
            std::string::npos)
      << partition.why_not;
  EXPECT_EQ(after, one);
}

TEST(CpuPartitionTest, SplitsOnlyWhileBulkWorkFitsAndTheInteractiveThreadsNeedLittleCpu) {
  // No bulk work: never split, whatever the use.
  EXPECT_FALSE(SplitNext(false, 0, 1, 0.0));
  EXPECT_FALSE(SplitNext(true, 0, 1, 0.0));
  // More bulk jobs than bulk CPUs: a split would cost them a CPU.
  EXPECT_FALSE(SplitNext(false, 2, 1, 0.0));
  EXPECT_FALSE(SplitNext(true, 2, 1, 0.0));
  EXPECT_TRUE(SplitNext(false, 2, 3, 0.0));
  // Bulk work that fits: split below kSplitBelowCpus, stay split up to kJoinAboveCpus.
  EXPECT_TRUE(SplitNext(false, 1, 1, 0.1));
  EXPECT_FALSE(SplitNext(false, 1, 1, kSplitBelowCpus));
  EXPECT_FALSE(SplitNext(false, 1, 1, 0.45));  // between the two: as it is
  EXPECT_TRUE(SplitNext(true, 1, 1, 0.45));
  EXPECT_TRUE(SplitNext(true, 1, 1, kJoinAboveCpus));
  EXPECT_FALSE(SplitNext(true, 1, 1, 0.55));  // 500 real-time sessions use this much
  // Not measured yet (infinity): not split.
  EXPECT_FALSE(SplitNext(false, 1, 1, std::numeric_limits<double>::infinity()));
  EXPECT_LT(kSplitBelowCpus, kJoinAboveCpus);
}

TEST(CpuPartitionTest, WhileBulkDoesNothingOnOneCpuAndSaysWhy) {
  WhileBulkCpuPartition one({3});
  EXPECT_FALSE(one.usable());
  EXPECT_NE(one.why_not().find("cpu_partition needs two or more CPUs, this process has 1"),
            std::string::npos)
      << one.why_not();
  one.Update(1, 0);
  one.Update(1, 300'000'000);
  EXPECT_FALSE(one.split());
  WhileBulkCpuPartition two({1, 0, 1});
  EXPECT_TRUE(two.usable());
  EXPECT_EQ(two.why_not(), "");
  EXPECT_EQ(two.interactive_cpu(), 0);
  EXPECT_EQ(two.bulk_cpus(), std::vector<int>{1});
}

// The CPUs a thread of this process may use, from /proc (its Cpus_allowed_list).
std::vector<int> CpusOfThread(pid_t tid) {
  std::ifstream in("/proc/self/task/" + std::to_string(tid) + "/status");
  std::string line;
  std::vector<int> cpus;
  while (std::getline(in, line)) {
    if (line.rfind("Cpus_allowed_list:", 0) != 0) continue;
    std::string list = line.substr(line.find(':') + 1);
    size_t at = 0;
    while (at < list.size()) {
      size_t comma = list.find(',', at);
      if (comma == std::string::npos) comma = list.size();
      const std::string range = list.substr(at, comma - at);
      const size_t dash = range.find('-');
      const int lo = std::stoi(range.substr(0, dash));
      const int hi = dash == std::string::npos ? lo : std::stoi(range.substr(dash + 1));
      for (int cpu = lo; cpu <= hi; ++cpu) cpus.push_back(cpu);
      at = comma + 1;
    }
  }
  return cpus;
}

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A bulk thread reporting one bulk job: once the interactive threads' use has been measured
// over a window (and found small: they sleep), the bulk thread is moved to every CPU but the
// lowest and every other thread to the lowest; a thread started while split inherits it; when
// the bulk work has ended for kHold_ns they are all back on every CPU. Two jobs on one bulk
// CPU end the split at once; so does an interactive thread that burns a CPU (it needs more
// than kJoinAboveCpus).
TEST(CpuPartitionTest, WhileBulkMovesTheThreadsApartAndBack) {
  const std::vector<int> all = ThisThreadsCpus();
  if (all.size() < 2) GTEST_SKIP() << "needs two CPUs, this process may use " << all.size();
  WhileBulkCpuPartition partition(all);
  const std::vector<int> bulk(all.begin() + 1, all.end());
  const int bulk_cpus = static_cast<int>(bulk.size());
  const pid_t main_tid = gettid();

  std::atomic<bool> burn{false}, stop{false}, spawn{false}, spawned{false};
  std::atomic<pid_t> other_tid{0};
  std::vector<int> started_split;
  std::thread interactive([&] {
    other_tid = gettid();
    while (!stop) {
      if (spawn && !spawned) {
        std::thread([&] { started_split = CpusOfThread(gettid()); }).join();
        spawned = true;
      } else if (burn) {
        volatile double x = 0;
        for (int i = 0; i < 100000; ++i) x = x + 1e-9 * i;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
  });
  while (other_tid == 0) std::this_thread::yield();

  std::vector<int> bulk_before, bulk_split, main_split, other_split, bulk_joined, main_joined,
      other_joined, main_heavy;
  bool split_after_window = false, split_before_window = true, joined_after_hold = false,
       split_while_held = false, joined_when_heavy = false, split_with_too_many = true;
  // Reports `jobs` every 5 ms until `done` or 2 s.
  auto report_until = [&](int jobs, auto done) {
    for (const int64_t t0 = SteadyNs(); !done() && SteadyNs() - t0 < 2'000'000'000;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      partition.Update(jobs, SteadyNs());
    }
  };
  std::thread([&] {
    ASSERT_EQ(partition.AddThisBulkThread(), "");
    bulk_before = CpusOfThread(gettid());
    // One job for a window and more, the interactive threads asleep.
    const int64_t start = SteadyNs();
    partition.Update(1, start);
    split_before_window = partition.split();
    report_until(
        1, [&] { return SteadyNs() - start > WhileBulkCpuPartition::kWindow_ns + 50'000'000; });
    split_after_window = partition.split();
    bulk_split = CpusOfThread(gettid());
    main_split = CpusOfThread(main_tid);
    other_split = CpusOfThread(other_tid);
    spawn = true;  // the interactive thread starts one
    while (!spawned) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // The job ends: still split within kHold_ns, joined after.
    const auto hold = std::chrono::nanoseconds(WhileBulkCpuPartition::kHold_ns);
    std::this_thread::sleep_for(hold / 2);
    partition.Update(0, SteadyNs());
    split_while_held = partition.split();
    std::this_thread::sleep_for(hold / 2 + std::chrono::milliseconds(20));
    partition.Update(0, SteadyNs());
    joined_after_hold = !partition.split();
    bulk_joined = CpusOfThread(gettid());
    main_joined = CpusOfThread(main_tid);
    other_joined = CpusOfThread(other_tid);
    // Split again, then more jobs than bulk CPUs.
    report_until(1, [&] { return partition.split(); });
    partition.Update(bulk_cpus + 1, SteadyNs());
    split_with_too_many = partition.split();
    // Split again, then an interactive thread burns its CPU.
    report_until(1, [&] { return partition.split(); });
    burn = true;
    report_until(1, [&] { return !partition.split(); });
    joined_when_heavy = !partition.split();
    main_heavy = CpusOfThread(main_tid);
    burn = false;
  }).join();
  stop = true;
  interactive.join();

  EXPECT_EQ(bulk_before, all) << "not split before any bulk work";
  EXPECT_FALSE(split_before_window) << "not before the interactive use is measured";
  EXPECT_TRUE(split_after_window);
  EXPECT_EQ(bulk_split, bulk);
  EXPECT_EQ(main_split, std::vector<int>{all.front()});
  EXPECT_EQ(other_split, std::vector<int>{all.front()});
  EXPECT_EQ(started_split, std::vector<int>{all.front()}) << "a thread started while split";
  EXPECT_TRUE(split_while_held);
  EXPECT_TRUE(joined_after_hold);
  EXPECT_EQ(bulk_joined, all);
  EXPECT_EQ(main_joined, all);
  EXPECT_EQ(other_joined, all);
  EXPECT_FALSE(split_with_too_many) << "more bulk jobs than bulk CPUs";
  EXPECT_EQ(partition.splits(), 3u);
  EXPECT_TRUE(joined_when_heavy) << "a thread burning a CPU needs more than kJoinAboveCpus";
  EXPECT_EQ(main_heavy, all);
}

}  // namespace
}  // namespace parasim::session
