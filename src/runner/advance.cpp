#include "advance.hpp"

#include <cmath>
#include <sstream>

#include "divergence.hpp"
#include "rtmanip/io/format.hpp"

namespace rtmanip::cli {

IntegratorKind integrator_kind(const std::string& name) {
  if (name == "euler") return IntegratorKind::euler;
  if (name == "heun") return IntegratorKind::heun;
  if (name == "rk4") return IntegratorKind::rk4;
  if (name == "semi_implicit_euler") return IntegratorKind::semi_implicit_euler;
  if (name == "cvode") return IntegratorKind::cvode;
  throw std::invalid_argument("unknown integrator '" + name + "'");
}

double real_axis_bound(IntegratorKind kind) noexcept {
  switch (kind) {
    case IntegratorKind::euler: return ExplicitEuler::real_axis_bound;
    case IntegratorKind::heun: return Heun::real_axis_bound;
    case IntegratorKind::rk4: return Rk4::real_axis_bound;
    case IntegratorKind::semi_implicit_euler: return SemiImplicitEuler::real_axis_bound;
    case IntegratorKind::cvode: return 0.0;
  }
  return 0.0;
}

std::string stiffness_message(const Stiffness& s, const LoopSettings& ls) {
  const int substeps = ls.substeps < 1 ? 1 : ls.substeps;
  // h lambda scales with 1 / substeps.
  const auto needed =
      static_cast<long>(std::ceil(static_cast<double>(substeps) * s.ratio / s.bound));
  std::ostringstream m;
  m << s.what << ", times the step h = "
    << io::format_number(ls.sample_time / static_cast<double>(substeps), 3) << " s is "
    << io::format_number(s.ratio, 3) << ", beyond " << ls.integrator << "'s stability bound "
    << io::format_number(s.bound, 3) << " on the negative real axis (";
  if (s.what.find("friction") != std::string::npos)
    m << "rk4 and semi_implicit_euler integrate the friction implicitly; or ";
  m << "substeps >= " << needed << ")";
  return m.str();
}

DivergedError::DivergedError(double time, std::string state, std::string cause)
    : std::runtime_error([&] {
        return "the run diverged at t = " + io::format_number(time, 6) + " s: " + state +
               " is not finite (the first state to diverge)";
      }()),
      time_(time),
      state_(std::move(state)),
      cause_(std::move(cause)) {}

}  // namespace rtmanip::cli
