// The wall-clock side of `parasim run`'s stall check: a run whose simulated time advances less
// than kStallRate simulated seconds per wall second, sustained over kStallWindow_s of wall time,
// has stopped making progress (the ARD mission runs at several thousand). Fed the simulated time
// by the simulation's progress_check hook (sim/simulation.h): the simulation reads no clock. The
// clock is a template parameter so that the tests can drive it.
#pragma once

#include <chrono>
#include <cstdio>

#include "common/status.h"

namespace parasim::app {

constexpr double kStallRate = 1e-3;    ///< simulated s per wall s
constexpr double kStallWindow_s = 10;  ///< of wall time

template <typename Clock = std::chrono::steady_clock>
class StallWatch {
 public:
  /// OK, or RESOURCE_EXHAUSTED saying how far the simulated time got over the last window.
  Status Check(double t_s) {
    const typename Clock::time_point now = Clock::now();
    if (!started_) {
      started_ = true;
      window_wall_ = now;
      window_t_s_ = t_s;
      return OkStatus();
    }
    const double wall_s = std::chrono::duration<double>(now - window_wall_).count();
    if (wall_s < kStallWindow_s) return OkStatus();
    const double advanced_s = t_s - window_t_s_;
    if (advanced_s < kStallRate * wall_s) {
      char text[320];
      std::snprintf(text, sizeof text,
                    "no progress: the simulated time advanced %.3g s in the last %.1f s of wall "
                    "time (from t = %.6g s to %.6g s; at least %g simulated s per wall s are "
                    "needed): the step size has collapsed",
                    advanced_s, wall_s, window_t_s_, t_s, kStallRate);
      return Status(StatusCode::kResourceExhausted, text);
    }
    window_wall_ = now;
    window_t_s_ = t_s;
    return OkStatus();
  }

 private:
  bool started_ = false;
  typename Clock::time_point window_wall_{};
  double window_t_s_ = 0;
};

}  // namespace parasim::app
