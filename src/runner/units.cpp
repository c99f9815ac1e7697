#include "units.hpp"

namespace rtmanip::cli {

std::vector<double> read_per_joint(const io::Params& p, std::string_view key, std::size_t n,
                                   double fallback) {
  if (!p.has(key)) {
    (void)p.number(key, fallback);  // marks the key as read
    return std::vector<double>(n, fallback);
  }
  return read_per_joint(p, key, n);
}

std::vector<double> read_per_joint(const io::Params& p, std::string_view key, std::size_t n) {
  if (p.is_list(key)) return p.numbers(key, n);
  return std::vector<double>(n, p.number(key));
}

}  // namespace rtmanip::cli
