#pragma once
// Two sampled laws in series, as a diagram of two systems wires an output port to an input
// port: the outer law maps (y, r) to the inner law's reference, and the inner law maps
// (y, r_inner) to the command. Both read the same measurement y at the same sample, e.g.
// resolved-rate control (resolved_rate.hpp) commanding [q_c; q_c'] to a joint PD/PID
// (pid.hpp), the servo of a position-controlled robot:
//     Cascade<ResolvedRate<S, N, Model>, JointPid<S, N, GravityCompensation<Model>>>
// A cascade is itself a controller (DiscreteController, control/discrete_controller.hpp): its
// own step guard (bad dt, non-finite input, the sample checks set on it) holds the command
// before either law runs. Otherwise both laws step; the faults either raises are raised on
// the cascade's status too, and a step where either held counts as one hold. Where the outer
// law holds, the inner one goes on tracking the outer's last command (a servo keeps its
// position). reset() resets both. The two laws must share the sample time. noexcept,
// allocation-free where both laws are.
#include <concepts>
#include <cstdint>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/step_guard.hpp"

namespace rtmanip {

template <class Outer, class Inner>
requires std::same_as<typename Outer::Scalar, typename Inner::Scalar> &&
    std::same_as<typename Outer::Measurement, typename Inner::Measurement> &&
    std::same_as<typename Outer::Command, typename Inner::Reference>
class Cascade
    : public DiscreteController<
          Cascade<Outer, Inner>, typename Outer::Scalar, Outer::Measurement::RowsAtCompileTime,
          Outer::Reference::RowsAtCompileTime, Inner::Command::RowsAtCompileTime> {
  using Base =
      DiscreteController<Cascade, typename Outer::Scalar, Outer::Measurement::RowsAtCompileTime,
                         Outer::Reference::RowsAtCompileTime, Inner::Command::RowsAtCompileTime>;
  friend Base;

 public:
  using Scalar = typename Outer::Scalar;
  using Measurement = typename Base::Measurement;
  using Reference = typename Base::Reference;
  using Command = typename Base::Command;

  Cascade(const Outer& outer, const Inner& inner) noexcept
      : Base(outer.sample_time(),
             valid_sample_time(outer.sample_time()) && outer.sample_time() == inner.sample_time()),
        outer_(outer),
        inner_(inner) {
    this->reset();
  }

  [[nodiscard]] const Outer& outer() const noexcept { return outer_; }
  [[nodiscard]] const Inner& inner() const noexcept { return inner_; }
  /// The outer law's singular(), where it has one (e.g. resolved-rate control's).
  [[nodiscard]] bool singular() const noexcept requires requires(const Outer& o) { o.singular(); }
  { return outer_.singular(); }

 private:
  [[nodiscard]] Command do_reset() noexcept {
    outer_.reset();
    inner_.reset();
    return inner_.last_command();
  }

  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    FaultStatus& status = this->fault_status();
    const std::uint32_t outer_holds = outer_.faults().count;
    const typename Inner::Reference r_inner = outer_.step(y, r, dt);
    status.raise(outer_.faults().last);
    const std::uint32_t inner_holds = inner_.faults().count;
    const Command u = inner_.step(y, r_inner, dt);
    status.raise(inner_.faults().last);
    if (outer_.faults().count != outer_holds || inner_.faults().count != inner_holds)
      ++status.count;
    return u;
  }

  Outer outer_;
  Inner inner_;
};

}  // namespace rtmanip
