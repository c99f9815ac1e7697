#pragma once
// Fixed-step integrators over any Plant. Each method is a stateless tag type with a static
// noexcept step(); stage buffers are fixed-size locals, so no step ever allocates.
//
//   ExplicitEuler      order 1
//   Heun               order 2 (explicit trapezoid, RK2)
//   Rk4                order 4 (classic Runge-Kutta)
//   SemiImplicitEuler  order 1, symplectic; MechanicalPlant only (state [q, q_dot])
//
// Joint friction (core/plant.hpp, SeparableFrictionPlant: SerialArmPlant, DrivenSerialArm).
// A maker's URDF damping on a light link (the xArm 7's wrist: 2 N m s/rad viscous and 1 N m
// Coulomb smoothed over 0.01 rad/s, slope 102 N m s/rad at rest, on about 1.4e-4 kg m^2)
// has time constants M/D of 1e-6..1e-5 s, far inside any explicit method's stability bound
// at h = 1 ms (h D / M up to 700 against 2.785 for RK4). On a plant that offers its friction
// separately and has some, Rk4 and SemiImplicitEuler treat tau_f implicitly and everything
// else explicitly (an implicit-explicit, IMEX, scheme); on a plant without friction they are
// the plain methods above, bit for bit.
//   Rk4: the additive Runge-Kutta pair ARK4(3)6L[2]SA of Kennedy and Carpenter ("Additive
//     Runge-Kutta schemes for convection-diffusion-reaction equations", Appl. Numer. Math.
//     44 (2003) 139-181; the coefficients of SUNDIALS ARKODE's ARK436L2SA tables): a
//     six-stage explicit method on the rigid-body (and drive) dynamics and an ESDIRK
//     (explicit first stage, gamma = 1/4) on M q_ddot = -tau_f(q_dot), sharing the weights.
//     Order 4 (the coupling conditions hold), the implicit part L-stable and stiffly
//     accurate, so friction of any stiffness is damped and a joint held by friction stays on
//     its quasi-steady velocity tau_f(q_dot) = tau - C q_dot - g. The explicit part's
//     stability region reaches 4.23 on the negative real axis and 4.00 on the imaginary axis
//     (RK4's: 2.785 and 2.83). Cost: six frictionless derivatives, five mass matrices and
//     five small Newton solves per step, against four derivatives.
//   SemiImplicitEuler: q_dot' = q_dot + h (q_ddot_0 - M^-1 tau_f(q_dot')), q' = q + h q_dot',
//     q_ddot_0 the frictionless acceleration at (q, q_dot): backward Euler in the friction,
//     symplectic Euler in the rest. Order 1, L-stable in the friction. Its first full Newton
//     step is MuJoCo's linearised "implicitfast" step (M + h D) dq_dot = h M q_ddot; it is
//     iterated to convergence because a linearised Coulomb tanh does not stop a joint: on the
//     wrist above it leaves a +-0.44 rad/s limit cycle, where the converged step stops it.
// Each implicit stage solves M (v - a) + k tau_f(v) = 0 for v (k = h gamma, a the stage's
// explicit part) by Newton's method on the diagonal slope D, M + k D symmetric positive
// definite (Cholesky), with a backtracking line search on |residual|^2 (Newton's direction
// always descends it), at most 20 iterations of at most 30 halvings: the step is bounded and
// noexcept. Strang splitting of the friction flow (the other design considered) is order 2
// and, with a held torque against stiff damping, lets a joint creep at the wrong velocity
// (-0.66 rad/s where the joint's quasi-steady velocity is +0.0054 rad/s on the wrist above
// under 0.5 N m), since the explicit sub-step alone accelerates the light link by h tau / M.
//
// Stability on the negative real axis, for the explicit treatment of a joint's damping D
// over its inertia M (h D / M): explicit Euler 2, Heun 2, RK4 2.785 (the real root of
// x^3 - 4 x^2 + 12 x - 24), symplectic Euler 2 (its velocity update is explicit Euler);
// none where the friction is implicit. The command line warns when a scenario is beyond it
// (src/runner/advance.hpp).
#include <Eigen/Cholesky>

#include <array>
#include <limits>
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

/// The velocity v with M (v - a) + k tau_f(v) = 0: an implicit (backward Euler) step of
/// length k of M v' = -tau_f(v) from a, q frozen. Newton's method from `v` on the diagonal
/// slope D(v): (M + k D) d = -g, M + k D symmetric positive definite (M is, D >= 0), with a
/// backtracking line search on |g|^2 (Armijo, 1e-4) since Newton on a tanh overshoots from
/// its flat part; stops when a step is below 64 eps (1 + |v|) (max norm), after
/// kMaxIterations, or when no halving decreases |g|^2 (round-off). A non-finite input
/// returns non-finite.
template <SeparableFrictionPlant P>
[[nodiscard]] Vector<typename P::Scalar, P::kDof> implicit_friction_velocity(
    const P& p, const SquareMatrix<typename P::Scalar, P::kDof>& M,
    const Vector<typename P::Scalar, P::kDof>& a, typename P::Scalar k,
    Vector<typename P::Scalar, P::kDof> v) noexcept {
  using S = typename P::Scalar;
  using Joint = Vector<S, P::kDof>;
  using Mat = SquareMatrix<S, P::kDof>;
  constexpr int kMaxIterations = 20;
  constexpr int kMaxHalvings = 30;
  const S tol = S(64) * std::numeric_limits<S>::epsilon();
  Joint g = M * (v - a) + k * Joint(p.friction(v));
  S r = g.squaredNorm();
  for (int it = 0; it < kMaxIterations && r > S(0); ++it) {
    Mat H = M;
    H.diagonal() += k * Joint(p.friction_slope(v));
    const Eigen::LLT<Mat> llt(H);
    const Joint d = -llt.solve(g);
    if (!d.allFinite()) break;
    if (d.cwiseAbs().maxCoeff() <= tol * (S(1) + v.cwiseAbs().maxCoeff())) {
      v += d;
      break;
    }
    S step = S(1);
    bool accepted = false;
    for (int ls = 0; ls < kMaxHalvings && !accepted; ++ls, step *= S(0.5)) {
      const Joint vt = v + step * d;
      const Joint gt = M * (vt - a) + k * Joint(p.friction(vt));
      const S rt = gt.squaredNorm();
      if (rt <= (S(1) - S(2e-4) * step) * r) {
        v = vt;
        g = gt;
        r = rt;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  return v;
}

/// ARK4(3)6L[2]SA (Kennedy and Carpenter 2003): explicit A_E, implicit A_I (diagonal
/// gamma = 1/4, explicit first stage), shared weights b and nodes c.
struct Ark436 {
  static constexpr int stages = 6;
  static constexpr double gamma = 0.25;
  static constexpr double c[stages] = {0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0};
  static constexpr double b[stages] = {
      82889.0 / 524892.0, 0.0, 15625.0 / 83664.0, 69875.0 / 102672.0, -2260.0 / 8211.0, 0.25};
  static constexpr double ae[stages][stages] = {
      {0, 0, 0, 0, 0, 0},
      {0.5, 0, 0, 0, 0, 0},
      {13861.0 / 62500.0, 6889.0 / 62500.0, 0, 0, 0, 0},
      {-116923316275.0 / 2393684061468.0, -2731218467317.0 / 15368042101831.0,
       9408046702089.0 / 11113171139209.0, 0, 0, 0},
      {-451086348788.0 / 2902428689909.0, -2682348792572.0 / 7519795681897.0,
       12662868775082.0 / 11960479115383.0, 3355817975965.0 / 11060851509271.0, 0, 0},
      {647845179188.0 / 3216320057751.0, 73281519250.0 / 8382639484533.0,
       552539513391.0 / 3454668386233.0, 3354512671639.0 / 8306763924573.0, 4040.0 / 17871.0, 0}};
  static constexpr double ai[stages][stages] = {
      {0, 0, 0, 0, 0, 0},
      {0.25, 0.25, 0, 0, 0, 0},
      {8611.0 / 62500.0, -1743.0 / 31250.0, 0.25, 0, 0, 0},
      {5012029.0 / 34652500.0, -654441.0 / 2922500.0, 174375.0 / 388108.0, 0.25, 0, 0},
      {15267082809.0 / 155376265600.0, -71443401.0 / 120774400.0, 730878875.0 / 902184768.0,
       2285395.0 / 8070912.0, 0.25, 0},
      {82889.0 / 524892.0, 0.0, 15625.0 / 83664.0, 69875.0 / 102672.0, -2260.0 / 8211.0, 0.25}};
};

/// One ARK4(3)6L[2]SA step of a SeparableFrictionPlant: explicit part f_E(x) =
/// frictionless_derivative(x), implicit part f_I(x) = [0; -M(q)^-1 tau_f(q_dot); 0]. The
/// implicit part moves only q_dot, so each stage's q and z are explicit, and stage i solves
/// M(q_i) (v_i - a_i) + h gamma tau_f(v_i) = 0 (implicit_friction_velocity, from the last
/// stage's velocity); its implicit slope is (v_i - a_i) / (h gamma), no second solve.
template <SeparableFrictionPlant P>
[[nodiscard]] typename P::State ark436_step(const P& p, typename P::Scalar t,
                                            const typename P::State& x, const typename P::Input& u,
                                            typename P::Scalar h) noexcept {
  using S = typename P::Scalar;
  using State = typename P::State;
  constexpr int n = P::kDof;
  using Joint = Vector<S, n>;
  using Mat = SquareMatrix<S, n>;
  using T = Ark436;
  std::array<State, T::stages> ke;
  std::array<Joint, T::stages> ki;
  Joint v_last = x.template segment<n>(n);
  const S hg = h * S(T::gamma);
  for (int i = 0; i < T::stages; ++i) {
    const auto si = static_cast<std::size_t>(i);
    State y = x;
    for (int j = 0; j < i; ++j) {
      const S c = h * S(T::ae[i][j]);
      const State& k = ke[static_cast<std::size_t>(j)];
      for (Eigen::Index m = 0; m < y.size(); ++m) y(m) += c * k(m);
    }
    Joint a = y.template segment<n>(n);
    for (int j = 0; j < i; ++j) a += (h * S(T::ai[i][j])) * ki[static_cast<std::size_t>(j)];
    const Mat M = p.mass_matrix(Joint(y.template head<n>()));
    if (i == 0) {
      ki[si] = -Eigen::LLT<Mat>(M).solve(Joint(p.friction(a)));
    } else {
      const Joint v = implicit_friction_velocity(p, M, a, hg, v_last);
      ki[si] = (v - a) / hg;
      a = v;
    }
    y.template segment<n>(n) = a;
    v_last = a;
    ke[si] = p.frictionless_derivative(t + S(T::c[i]) * h, y, u);
  }
  State out = x;
  for (int i = 0; i < T::stages; ++i) {
    const S w = h * S(T::b[i]);
    if (w == S(0)) continue;
    const auto si = static_cast<std::size_t>(i);
    for (Eigen::Index m = 0; m < out.size(); ++m) out(m) += w * ke[si](m);
    out.template segment<n>(n) += w * ki[si];
  }
  return out;
}

}  // namespace detail

struct ExplicitEuler {
  static constexpr int order = 1;
  static constexpr std::string_view name = "euler";
  /// h lambda reached on the negative real axis (|1 - x| <= 1); friction explicit.
  static constexpr double real_axis_bound = 2.0;
  static constexpr bool implicit_friction = false;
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
  static constexpr double real_axis_bound = 2.0;  ///< |1 - x + x^2/2| <= 1
  static constexpr bool implicit_friction = false;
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

/// Classic RK4; on a SeparableFrictionPlant with friction, ARK4(3)6L[2]SA with the friction
/// implicit (order 4, see the header comment).
struct Rk4 {
  static constexpr int order = 4;
  static constexpr std::string_view name = "rk4";
  /// The real root of x^3 - 4 x^2 + 12 x - 24 (where 1 - x + x^2/2 - x^3/6 + x^4/24 = 1).
  static constexpr double real_axis_bound = 2.785293563405282;
  static constexpr bool implicit_friction = true;  ///< on a SeparableFrictionPlant
  template <Plant P>
  [[nodiscard]] static typename P::State step(const P& p, typename P::Scalar t,
                                              const typename P::State& x,
                                              const typename P::Input& u,
                                              typename P::Scalar h) noexcept {
    return step_from(p, t, x, p.derivative(t, x, u), u, h);
  }
  /// The same step with its first stage k1 = derivative(t, x, u) already evaluated (on a
  /// plant with friction the ARK step, which does not use k1: the same result as step()).
  template <Plant P>
  [[nodiscard]] static typename P::State step_from(const P& p, typename P::Scalar t,
                                                   const typename P::State& x,
                                                   const typename P::State& k1,
                                                   const typename P::Input& u,
                                                   typename P::Scalar h) noexcept {
    if constexpr (SeparableFrictionPlant<P>) {
      if (p.has_friction()) return detail::ark436_step(p, t, x, u, h);
    }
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
/// For a separable Hamiltonian it keeps the energy error bounded over long runs. On a
/// SeparableFrictionPlant with friction the velocity update is implicit in tau_f:
/// M(q) (q_dot_new - q_dot - h q_ddot_0) + h tau_f(q_dot_new) = 0, q_ddot_0 frictionless
/// (see the header comment).
struct SemiImplicitEuler {
  static constexpr int order = 1;
  static constexpr std::string_view name = "semi_implicit_euler";
  static constexpr double real_axis_bound = 2.0;   ///< explicit Euler in the velocity
  static constexpr bool implicit_friction = true;  ///< on a SeparableFrictionPlant
  template <MechanicalPlant P>
  [[nodiscard]] static typename P::State step(const P& p, typename P::Scalar t,
                                              const typename P::State& x,
                                              const typename P::Input& u,
                                              typename P::Scalar h) noexcept {
    constexpr int n = P::kDof;
    if constexpr (SeparableFrictionPlant<P>) {
      if (p.has_friction()) {
        using Joint = Vector<typename P::Scalar, n>;
        const Joint q = x.template head<n>(), v = x.template tail<n>();
        const Joint a = v + h * p.frictionless_derivative(t, x, u).template tail<n>();
        const Joint v_new = detail::implicit_friction_velocity(p, p.mass_matrix(q), a, h, v);
        typename P::State out;
        out.template tail<n>() = v_new;
        out.template head<n>() = q + h * v_new;
        return out;
      }
    }
    const typename P::State dx = p.derivative(t, x, u);
    typename P::State out;
    out.template tail<n>() = x.template tail<n>() + h * dx.template tail<n>();
    out.template head<n>() = x.template head<n>() + h * out.template tail<n>();
    return out;
  }
};

template <class M, class P>
concept FixedStepMethod = Plant<P> &&
    requires(const P& p, typename P::Scalar t, const typename P::State& x,
             const typename P::Input& u) {
  { M::step(p, t, x, u, t) } -> std::same_as<typename P::State>;
};

/// Advances x over one sample of length h in `substeps` equal plant steps, holding u.
template <class Method, Plant P>
requires FixedStepMethod<Method, P>
void advance(const P& p, typename P::Scalar t, typename P::State& x, const typename P::Input& u,
             typename P::Scalar h, int substeps = 1) noexcept {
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
  void advance(const P& p, typename P::Scalar t, typename P::State& x, const typename P::Input& u,
               typename P::Scalar h) noexcept {
    rtmanip::advance<Method>(p, t, x, u, h, substeps);
  }
};

}  // namespace rtmanip
