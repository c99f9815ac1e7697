#include "rtmanip/io/format.hpp"

#include <cmath>
#include <cstdio>

namespace rtmanip::io {
namespace {

std::string printed(const char* format, int digits, double v) {
  const int n = std::snprintf(nullptr, 0, format, digits, v);
  std::string s(static_cast<std::size_t>(n > 0 ? n : 0), '\0');
  if (n > 0) std::snprintf(s.data(), s.size() + 1, format, digits, v);
  return s;
}

}  // namespace

std::string format_number(double v, int significant) {
  return printed("%.*g", significant < 1 ? 1 : significant, v);
}

std::string format_fixed(double v, int decimals) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return printed("%.*f", decimals < 0 ? 0 : decimals, v);
}

}  // namespace rtmanip::io
