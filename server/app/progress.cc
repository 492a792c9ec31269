#include "app/progress.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace parasim::app {

namespace {
double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ProgressBar::ProgressBar(std::FILE* stream)
    : stream_(stream), enabled_(isatty(fileno(stream)) == 1) {}

void ProgressBar::Update(double fraction, const std::string& label) {
  if (!enabled_) return;
  const double now = NowS();
  if (now - last_draw_s_ < 0.1) return;
  last_draw_s_ = now;
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stream_, "\r[%s] %3.0f%% %s\x1b[K", bar.c_str(),
               100 * std::clamp(fraction, 0.0, 1.0), label.c_str());
  std::fflush(stream_);
  drawn_ = true;
}

void ProgressBar::Done() {
  if (enabled_ && drawn_) {
    std::fprintf(stream_, "\r\x1b[K");
    std::fflush(stream_);
  }
}

}  // namespace parasim::app
