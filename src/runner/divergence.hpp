#pragma once
// A run whose state became non-finite stops at that sample (RunRecorder, recorder.hpp) with
// a DivergedError: the command line exits with 4 (apps/main.cpp), a sweep or tune records a
// failed sample, the Python module raises rtmanip.DivergedError. Outputs are not committed,
// so nothing partial is left behind.
#include <stdexcept>
#include <string>

namespace rtmanip::cli {

class DivergedError : public std::runtime_error {
 public:
  /// what(): "the run diverged at t = <time> s: <state> is not finite (the first state to
  /// diverge)"; cause(): one line naming the probable cause.
  DivergedError(double time, std::string state, std::string cause);
  [[nodiscard]] double time() const noexcept { return time_; }
  /// The state column that diverged first (e.g. "joint7_dot_rad_s").
  [[nodiscard]] const std::string& state() const noexcept { return state_; }
  [[nodiscard]] const std::string& cause() const noexcept { return cause_; }

 private:
  double time_;
  std::string state_;
  std::string cause_;
};

}  // namespace rtmanip::cli
