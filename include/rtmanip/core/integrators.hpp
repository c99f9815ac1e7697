#pragma once
// Fixed-step integrators over any Plant. Each method is a stateless tag type with a static
// noexcept step(); stage buffers are fixed-size locals, so no step ever allocates.
//
//   ExplicitEuler      order 1
//   Heun               order 2 (explicit trapezoid, RK2)
//   Rk4                order 4 (classic Runge-Kutta)
//   SemiImplicitEuler  order 1, symplectic; MechanicalPlant only (state [q, q_dot])
#include <string_view>

#include "rtmanip/core/plant.hpp"

namespace rtmanip {

namespace detail {
/// The stage point x + c k, formed one component at a time: the same arithmetic as the
/// vector expression, but no component waits for the slowest component of k. For a
/// mechanical plant q + c q_dot is ready before q_ddot is, so the next stage's work on q
/// (a sin, a mass matrix) overlaps the end of this one; packet arithmetic would join the
/// components and serialise the stages. Pendulum RK4 step: 53 ns with the vector
/// expression, 36.5 ns with this, 34.6 ns written by hand on scalars (bench_core).
template <class State, class S>
[[nodiscard]] inline State stage_point(const State& x, S c, const State& k) noexcept {
  State out = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) out(i) += c * k(i);
  return out;
}
}  // namespace detail

struct ExplicitEuler {
  static constexpr int order = 1;
  static constexpr std::string_view name = "euler";
  template <Plant P>
  [[nodiscard]] static typename P::State step(const P& p, typename P::Scalar t,
                                              const typename P::State& x,
                                              const typename P::Input& u,
                                              typename P::Scalar h) noexcept {
    return x + h * p.derivative(t, x, u);
  }
};

struct Heun {
  static constexpr int order = 2;
  static constexpr std::string_view name = "heun";
  template <Plant P>
  [[nodiscard]] static typename P::State step(const P& p, typename P::Scalar t,
                                              const typename P::State& x,
                                              const typename P::Input& u,
                                              typename P::Scalar h) noexcept {
    using S = typename P::Scalar;
    const typename P::State k1 = p.derivative(t, x, u);
    const typename P::State k2 = p.derivative(t + h, detail::stage_point(x, h, k1), u);
    return x + (h / S(2)) * (k1 + k2);
  }
};

struct Rk4 {
  static constexpr int order = 4;
  static constexpr std::string_view name = "rk4";
  template <Plant P>
  [[nodiscard]] static typename P::State step(const P& p, typename P::Scalar t,
                                              const typename P::State& x,
                                              const typename P::Input& u,
                                              typename P::Scalar h) noexcept {
    return step_from(p, t, x, p.derivative(t, x, u), u, h);
  }
  /// The same step with its first stage k1 = derivative(t, x, u) already evaluated.
  template <Plant P>
  [[nodiscard]] static typename P::State step_from(const P& p, typename P::Scalar t,
                                                   const typename P::State& x,
                                                   const typename P::State& k1,
                                                   const typename P::Input& u,
                                                   typename P::Scalar h) noexcept {
    using S = typename P::Scalar;
    using State = typename P::State;
    const S h2 = h / S(2);
    const State k2 = p.derivative(t + h2, detail::stage_point(x, h2, k1), u);
    const State k3 = p.derivative(t + h2, detail::stage_point(x, h2, k2), u);
    const State k4 = p.derivative(t + h, detail::stage_point(x, h, k3), u);
    return x + (h / S(6)) * (k1 + S(2) * k2 + S(2) * k3 + k4);
  }
};

/// Symplectic (semi-implicit) Euler: q_dot += h q_ddot(q, q_dot); q += h q_dot_new.
/// For a separable Hamiltonian it keeps the energy error bounded over long runs.
struct SemiImplicitEuler {
  static constexpr int order = 1;
  static constexpr std::string_view name = "semi_implicit_euler";
  template <MechanicalPlant P>
  [[nodiscard]] static typename P::State step(const P& p, typename P::Scalar t,
                                              const typename P::State& x,
                                              const typename P::Input& u,
                                              typename P::Scalar h) noexcept {
    constexpr int n = P::kDof;
    const typename P::State dx = p.derivative(t, x, u);
    typename P::State out;
    out.template tail<n>() = x.template tail<n>() + h * dx.template tail<n>();
    out.template head<n>() = x.template head<n>() + h * out.template tail<n>();
    return out;
  }
};

template <class M, class P>
concept FixedStepMethod = Plant<P> && requires(const P& p, typename P::Scalar t,
                                               const typename P::State& x,
                                               const typename P::Input& u) {
  { M::step(p, t, x, u, t) } -> std::same_as<typename P::State>;
};

/// Advances x over one sample of length h in `substeps` equal plant steps, holding u.
template <class Method, Plant P>
  requires FixedStepMethod<Method, P>
void advance(const P& p, typename P::Scalar t, typename P::State& x,
             const typename P::Input& u, typename P::Scalar h, int substeps = 1) noexcept {
  using S = typename P::Scalar;
  const int k = substeps < 1 ? 1 : substeps;
  const S hs = h / static_cast<S>(k);
  for (int i = 0; i < k; ++i) {
    x = Method::step(p, t + static_cast<S>(i) * hs, x, u, hs);
  }
}

/// An advancer object for the simulation loop: a fixed-step method with sub-stepping.
/// The loop calls advance(plant, t, x, u, h) once per controller sample.
template <class Method>
struct FixedStep {
  int substeps = 1;
  template <Plant P>
    requires FixedStepMethod<Method, P>
  void advance(const P& p, typename P::Scalar t, typename P::State& x,
               const typename P::Input& u, typename P::Scalar h) noexcept {
    rtmanip::advance<Method>(p, t, x, u, h, substeps);
  }
};

}  // namespace rtmanip
