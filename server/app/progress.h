// A one-line progress bar on a terminal; silent when the stream is not a terminal.
#pragma once

#include <cstdio>
#include <string>

namespace parasim::app {

class ProgressBar {
 public:
  /// Draws on `stream` only if it is a terminal.
  explicit ProgressBar(std::FILE* stream);
  /// fraction in [0, 1]; redraws at most every 100 ms.
  void Update(double fraction, const std::string& label);
  void Done();
  /// Whether anything is drawn at all (callers skip formatting labels when not).
  bool enabled() const { return enabled_; }

 private:
  std::FILE* stream_;
  bool enabled_;
  double last_draw_s_ = -1;
  bool drawn_ = false;
};

}  // namespace parasim::app
