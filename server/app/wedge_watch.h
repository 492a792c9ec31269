// The server's last resort against a wedged transport. Fast DDS 2.9 can deadlock two of its own
// threads: the flow controller's, sending a writer's older samples (history to a new reader,
// repairs), against a discovery thread removing a reader that left from that writer (found by
// the soak: after minutes of clients joining and leaving, in the builtin endpoint discovery
// writer; fixed upstream after 2.9, eProsima/Fast-DDS pull requests 3468 and 5432;
// docs/transport.md, "Known faults"). From then on no client discovers the server and every
// thread that writes a sample blocks, the server's workers included: it never recovers. The
// watch sees the bridge's liveliness loop (a pass every 0.5 s, writing a health sample every
// second) stop, and the server exits with kWedgedExitCode, for its supervisor to start it again
// and offer its sessions back at their checkpoints (docs/checkpoints.md).
// The same deadlock can also take only the thread that processes discovery (the soak: a
// participant's removal against the builtin writer's flow controller), and the workers stream
// on to the clients already matched while no new one discovers the server. The bridge's
// discovery probe (ServerBridge::discovery_probes_passed) makes a participant every
// kDiscoveryProbePeriod_s and counts those the server discovered; the same watch on that count
// ends the server when none was for DiscoveryWatchLimit_s.
#pragma once

#include <algorithm>
#include <cstdint>

namespace parasim::app {

inline constexpr int kWedgedExitCode = 70;  // EX_SOFTWARE (sysexits.h): an internal error

/// A discovery probe every 10 s: a participant made and gone (its creation, discovery and
/// removal cost the server a few milliseconds).
inline constexpr double kDiscoveryProbePeriod_s = 10;

/// Checks (seconds) without a probe discovered before the server is taken for wedged: the
/// transport watchdog's, but at least three probe periods, so that a loaded machine's slow
/// discovery of one probe is no wedge.
inline int DiscoveryWatchLimit_s(int transport_watchdog_s) {
  return std::max(transport_watchdog_s, static_cast<int>(3 * kDiscoveryProbePeriod_s));
}

class WedgeWatch {
 public:
  /// Wedged once `limit_checks` checks in a row saw no pass.
  explicit WedgeWatch(int limit_checks) : limit_(limit_checks) {}

  /// One check of the loop's pass count (the caller checks once a second): true when the count
  /// has not moved for limit_checks checks in a row. A process that was stopped and continued
  /// (SIGSTOP, a debugger) loses at most one check to the stop, however long it lasted: the
  /// checks count the watch's own wake-ups, not wall time.
  bool Check(std::uint64_t passes) {
    if (!seen_ || passes != last_) {
      seen_ = true;
      last_ = passes;
      still_ = 0;
      return false;
    }
    return ++still_ >= limit_;
  }

 private:
  int limit_;
  bool seen_ = false;
  std::uint64_t last_ = 0;
  int still_ = 0;
};

}  // namespace parasim::app
