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
#pragma once

#include <cstdint>

namespace parasim::app {

inline constexpr int kWedgedExitCode = 70;  // EX_SOFTWARE (sysexits.h): an internal error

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
