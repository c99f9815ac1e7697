#pragma once
// The progress line a long run shows on stderr (run.hpp, realtime.hpp).
#include <algorithm>
#include <chrono>
#include <cstdio>

namespace rtmanip::cli {

/// A progress line on stderr for runs expected to last more than about 2 s.
class Progress {
 public:
  Progress(bool enabled, long total) : enabled_(enabled), total_(total) {
    start_ = std::chrono::steady_clock::now();
  }
  ~Progress() {
    if (shown_) std::fputs("\r\033[K", stderr);
  }
  void update(long k, double t, double t_end) {
    if (!enabled_ || (k & 4095) != 0 || k == 0) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double frac = static_cast<double>(k) / static_cast<double>(total_);
    const double eta = elapsed * (1.0 - frac) / std::max(frac, 1e-12);
    if (!shown_ && (elapsed < 0.5 || elapsed + eta < 2.0)) return;
    if (elapsed - last_ < 0.2) return;
    last_ = elapsed;
    shown_ = true;
    std::fprintf(stderr, "\r  %5.1f %%  t = %.6g / %.6g s  ETA %.0f s ", 100.0 * frac, t, t_end,
                 eta);
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  long total_;
  std::chrono::steady_clock::time_point start_;
  double last_ = 0.0;
  bool shown_ = false;
};

}  // namespace rtmanip::cli
