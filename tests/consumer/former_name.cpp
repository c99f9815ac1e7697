// The former name of rtmanip::io and rtmanip::solvers, rtmanip::reference: its target, its
// headers (rtmanip/reference/) and its namespace still build and link.
#include <cmath>
#include <cstdio>

#include <rtmanip/reference/root_finding.hpp>
#include <rtmanip/reference/version.hpp>

int main() {
  const auto root = rtmanip::reference::find_root([](double x) { return x * x - 2.0; }, 0.0, 2.0);
  std::printf("consumer_former_name: rtmanip::reference %s, root of x^2 - 2 = %.15f\n",
              rtmanip::reference::version(), root.x);
  return std::abs(root.x - std::sqrt(2.0)) < 1e-12 ? 0 : 1;
}
