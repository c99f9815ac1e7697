#pragma once
// Composition adapters, header-only, noexcept and allocation-free:
//   ProjectedPlant<P, Projection>  the plant P with its output replaced by a projection of
//                                  its state (a SISO controller on one joint of a
//                                  state-output plant, a state-feedback law on a plant
//                                  that measures less). Projections: FullState,
//                                  JointState (the plant's actuated [q, q_dot]),
//                                  MotorState (the motors' [theta, theta_dot] of a
//                                  plant with elastic joints),
//                                  SelectState<M> (any M state entries).
//   PerJoint<C, N>                 N copies of a SISO controller C (one per joint, each with
//                                  its own gains) acting as one N-joint controller on the
//                                  joint state [q, q_dot] (C reads q_j, or q_j and q_dot_j).
//   CommandLimits<C>               clips C's command to [lower, upper] per axis and raises
//                                  Fault::saturated. Clipping outside a controller does not
//                                  inform its anti-windup: use the controller's own limits
//                                  where it has them.
// Each wrapper reports the faults of what it wraps through faults(), merged with its own.
#include <array>
#include <cstddef>
#include <utility>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

// ---------------------------------------------------------------------------------------
// Projections of a plant's state.

/// y = x.
struct FullState {
  template <Plant P>
  static constexpr int outputs = P::kStates;
  template <Plant P>
  [[nodiscard]] typename P::State operator()(const P&, typename P::Scalar,
                                             const typename P::State& x) const noexcept {
    return x;
  }
};

/// y = [q, q_dot] of the actuated joints (the plant's joint_state()).
struct JointState {
  template <Plant P>
  static constexpr int outputs = 2 * P::kInputs;
  template <JointStatePlant P>
  [[nodiscard]] Vector<typename P::Scalar, 2 * P::kInputs> operator()(
      const P& p, typename P::Scalar, const typename P::State& x) const noexcept {
    return p.joint_state(x);
  }
};

/// y = [theta, theta_dot] of the motors of elastic joints (the plant's motor_state()).
struct MotorState {
  template <Plant P>
  static constexpr int outputs = 2 * P::kInputs;
  template <ElasticJointPlant P>
  [[nodiscard]] Vector<typename P::Scalar, 2 * P::kInputs> operator()(
      const P& p, typename P::Scalar, const typename P::State& x) const noexcept {
    return p.motor_state(x);
  }
};

/// y_i = x(index[i]).
template <int M>
struct SelectState {
  std::array<int, M> index{};
  template <Plant P>
  static constexpr int outputs = M;
  template <Plant P>
  [[nodiscard]] Vector<typename P::Scalar, M> operator()(
      const P&, typename P::Scalar, const typename P::State& x) const noexcept {
    Vector<typename P::Scalar, M> y;
    for (int i = 0; i < M; ++i) y(i) = x(index[static_cast<std::size_t>(i)]);
    return y;
  }
};

namespace detail {
template <class P, bool Mechanical = MechanicalPlant<P>>
struct DofOf {};
template <class P>
struct DofOf<P, true> {
  static constexpr int kDof = P::kDof;
};
}  // namespace detail

/// The plant P seen through a projection of its state. Dynamics are P's; a mechanical P
/// stays mechanical (kDof is forwarded). Holds P by value (models are small descriptions).
template <Plant P, class Projection>
class ProjectedPlant : public detail::DofOf<P> {
 public:
  using Scalar = typename P::Scalar;
  static constexpr int kStates = P::kStates;
  static constexpr int kInputs = P::kInputs;
  static constexpr int kOutputs = Projection::template outputs<P>;
  using State = typename P::State;
  using Input = typename P::Input;
  using Output = Vector<Scalar, kOutputs>;

  explicit ProjectedPlant(const P& plant, Projection projection = {}) noexcept
      : plant_(plant), projection_(projection) {}

  [[nodiscard]] State derivative(Scalar t, const State& x, const Input& u) const noexcept {
    return plant_.derivative(t, x, u);
  }
  [[nodiscard]] Output output(Scalar t, const State& x) const noexcept {
    return projection_(plant_, t, x);
  }
  [[nodiscard]] const P& base() const noexcept { return plant_; }

 private:
  P plant_;
  Projection projection_;
};

// ---------------------------------------------------------------------------------------
// Controllers.

/// N SISO controllers, one per joint. C has a 1-entry reference and command and reads
/// either q_j (Measurement of size 1) or [q_j, q_dot_j] (size 2) from the joint state.
template <class C, int N>
class PerJoint {
 public:
  using Scalar = typename C::Scalar;
  static constexpr int kSisoMeasurement = C::Measurement::RowsAtCompileTime;
  static_assert(kSisoMeasurement == 1 || kSisoMeasurement == 2,
                "PerJoint wraps SISO controllers that read q or [q, q_dot]");
  static_assert(C::Reference::RowsAtCompileTime == 1 && C::Command::RowsAtCompileTime == 1,
                "PerJoint wraps SISO controllers");
  using Measurement = Vector<Scalar, 2 * N>;  ///< [q (N), q_dot (N)]
  using Reference = Vector<Scalar, N>;
  using Command = Vector<Scalar, N>;

  explicit PerJoint(const std::array<C, N>& joints) noexcept : joints_(joints) { reset(); }

  void reset() noexcept {
    for (auto& c : joints_) c.reset();
    faults_.clear();
    u_ = collect();
  }

  [[nodiscard]] Command step(const Measurement& y, const Reference& r) noexcept {
    faults_.begin_step();
    if (!y.allFinite() || !r.allFinite()) {  // one bad joint makes a bad sample: all hold
      faults_.hold(Fault::non_finite_input);
      return u_;
    }
    Command u;
    bool held = false;
    for (int j = 0; j < N; ++j) {
      C& c = joints_[static_cast<std::size_t>(j)];
      const auto before = c.faults().count;
      u(j) = c.step(measurement(y, j), Vector<Scalar, 1>::Constant(r(j)))(0);
      merge(c.faults(), before, held);
    }
    if (held) ++faults_.count;
    u_ = u;
    return u_;
  }

  /// A bad dt or a NaN/Inf anywhere in the sample holds every joint (the whole command)
  /// and leaves every joint's state untouched; each joint's own checks (dropout, jitter,
  /// limits) act on its part of the sample.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    faults_.begin_step();
    if (!valid_sample_time(dt)) {
      faults_.hold(Fault::bad_sample_time);
      return u_;
    }
    if (!y.allFinite() || !r.allFinite()) {
      faults_.hold(Fault::non_finite_input);
      return u_;
    }
    Command u;
    bool held = false;
    for (int j = 0; j < N; ++j) {
      C& c = joints_[static_cast<std::size_t>(j)];
      const auto before = c.faults().count;
      u(j) = c.step(measurement(y, j), Vector<Scalar, 1>::Constant(r(j)), dt)(0);
      merge(c.faults(), before, held);
    }
    if (held) ++faults_.count;
    u_ = u;
    return u_;
  }

  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] const Command& last_command() const noexcept { return u_; }
  [[nodiscard]] C& joint(int j) noexcept { return joints_[static_cast<std::size_t>(j)]; }
  [[nodiscard]] const C& joint(int j) const noexcept {
    return joints_[static_cast<std::size_t>(j)];
  }

 private:
  [[nodiscard]] static typename C::Measurement measurement(const Measurement& y, int j) noexcept {
    typename C::Measurement m;
    m(0) = y(j);
    if constexpr (kSisoMeasurement == 2) m(1) = y(N + j);
    return m;
  }
  void merge(const FaultStatus& f, std::uint32_t count_before, bool& held) noexcept {
    faults_.raise(f.last);
    held = held || f.count != count_before;
  }
  [[nodiscard]] Command collect() const noexcept {
    Command u;
    for (int j = 0; j < N; ++j) {
      const auto& c = joints_[static_cast<std::size_t>(j)];
      if constexpr (requires { c.last_command()(0); }) {
        u(j) = c.last_command()(0);
      } else {
        u(j) = c.last_command();
      }
    }
    return u;
  }

  std::array<C, N> joints_;
  FaultStatus faults_;
  Command u_ = Command::Zero();
};

/// Clips a controller's command to [lower, upper] per axis (an infinite bound is no bound).
template <class C>
class CommandLimits {
 public:
  using Scalar = typename C::Scalar;
  using Measurement = typename C::Measurement;
  using Reference = typename C::Reference;
  using Command = typename C::Command;

  CommandLimits(const C& inner, const Command& lower, const Command& upper) noexcept
      : inner_(inner), lower_(lower), upper_(upper) {
    reset();
  }

  void reset() noexcept {
    inner_.reset();
    faults_ = inner_.faults();
  }
  [[nodiscard]] Command step(const Measurement& y, const Reference& r) noexcept {
    return limit(inner_.step(y, r));
  }
  [[nodiscard]] Command step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    return limit(inner_.step(y, r, dt));
  }
  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] C& inner() noexcept { return inner_; }
  [[nodiscard]] const C& inner() const noexcept { return inner_; }

 private:
  [[nodiscard]] Command limit(const Command& u) noexcept {
    const Fault latched_before = faults_.latched;
    faults_ = inner_.faults();
    faults_.latched |= latched_before;
    Command out = u;
    for (int i = 0; i < out.size(); ++i) {
      if (out(i) > upper_(i)) out(i) = upper_(i);
      if (out(i) < lower_(i)) out(i) = lower_(i);
    }
    if (out != u) faults_.raise(Fault::saturated);
    return out;
  }

  C inner_;
  Command lower_;
  Command upper_;
  FaultStatus faults_;
};

}  // namespace rtmanip
