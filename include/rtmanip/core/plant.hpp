#pragma once
// The plant concept: a continuous-time model x' = f(t, x, u), y = h(t, x) on fixed-size
// Eigen types whose sizes are known at compile time.
#include <concepts>

#include "rtmanip/core/types.hpp"

namespace rtmanip {

template <class P>
concept Plant = requires(const P& p, typename P::Scalar t, const typename P::State& x,
                         const typename P::Input& u) {
  typename P::Scalar;
  requires std::floating_point<typename P::Scalar>;
  { P::kStates } -> std::convertible_to<int>;
  { P::kInputs } -> std::convertible_to<int>;
  { P::kOutputs } -> std::convertible_to<int>;
  requires std::same_as<typename P::State, Vector<typename P::Scalar, P::kStates>>;
  requires std::same_as<typename P::Input, Vector<typename P::Scalar, P::kInputs>>;
  requires std::same_as<typename P::Output, Vector<typename P::Scalar, P::kOutputs>>;
  { p.derivative(t, x, u) } -> std::same_as<typename P::State>;
  { p.output(t, x) } -> std::same_as<typename P::Output>;
};

/// A mechanical plant has state [q, q_dot] with kDof generalised coordinates, and its
/// derivative is [q_dot, q_ddot]. Semi-implicit (symplectic) Euler needs this structure.
template <class P>
concept MechanicalPlant = Plant<P> && requires {
  { P::kDof } -> std::convertible_to<int>;
  requires P::kStates == 2 * P::kDof;
};

/// A plant of state [q, q_dot, z] (kDof coordinates, their rates, then any further states z,
/// e.g. drive currents) whose joint friction tau_f(q_dot) is separable from the rest:
///     M(q) q_ddot = (everything else) - tau_f(q_dot),   z' independent of tau_f,
/// with tau_f acting joint by joint, so that its slope D = d tau_f / d q_dot is diagonal. It
/// offers
///     mass_matrix(q)                    M(q) (armature included), symmetric positive definite
///     friction(q_dot)                   tau_f
///     friction_slope(q_dot)             the diagonal of D (>= 0: the friction dissipates)
///     frictionless_derivative(t, x, u)  derivative() with tau_f left out
///     has_friction()                    false when tau_f = 0 at every q_dot
/// Rk4 and SemiImplicitEuler integrate tau_f implicitly on such a plant (core/integrators.hpp),
/// so that joint damping far stiffer than the step (a light wrist with a maker's URDF damping)
/// stays stable. SerialArmPlant and DrivenSerialArm offer it.
template <class P>
concept SeparableFrictionPlant = Plant<P> &&
    requires(const P& p, typename P::Scalar t, const typename P::State& x,
             const typename P::Input& u, const Vector<typename P::Scalar, P::kDof>& v) {
  { P::kDof } -> std::convertible_to<int>;
  requires P::kStates >= 2 * P::kDof;
  { p.mass_matrix(v) } -> std::convertible_to<SquareMatrix<typename P::Scalar, P::kDof>>;
  { p.friction(v) } -> std::convertible_to<Vector<typename P::Scalar, P::kDof>>;
  { p.friction_slope(v) } -> std::convertible_to<Vector<typename P::Scalar, P::kDof>>;
  { p.frictionless_derivative(t, x, u) } -> std::same_as<typename P::State>;
  { p.has_friction() } -> std::convertible_to<bool>;
};

/// Helper that declares the usual aliases for a plant with the given sizes.
template <class ScalarT, int NStates, int NInputs, int NOutputs>
struct PlantTypes {
  using Scalar = ScalarT;
  static constexpr int kStates = NStates;
  static constexpr int kInputs = NInputs;
  static constexpr int kOutputs = NOutputs;
  using State = Vector<Scalar, NStates>;
  using Input = Vector<Scalar, NInputs>;
  using Output = Vector<Scalar, NOutputs>;
};

}  // namespace rtmanip
