#pragma once
// splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014): a small, fully specified generator, so that what a seed draws (a tuner's
// perturbed plants, an identification's measurement noise) is the same on every platform.
#include <cmath>
#include <numbers>

namespace rtmanip::cli {

class SplitMix {
 public:
  explicit SplitMix(unsigned long long seed) : s_(seed) {}
  /// The next 64 bits.
  unsigned long long next() {
    s_ += 0x9e3779b97f4a7c15ULL;
    unsigned long long z = s_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [-1, 1).
  double uniform_pm1() {
    return 2.0 * static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0) - 1.0;
  }
  /// Standard normal, by Box and Muller (the cosine of each pair).
  double normal() {
    const double u1 = (static_cast<double>(next() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
    const double u2 = static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  unsigned long long s_;
};

}  // namespace rtmanip::cli
