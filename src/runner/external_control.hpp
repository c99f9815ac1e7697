#pragma once
// A scenario's controller handed out instead of run: the controller entry's controller, its
// measurement layout and its reference mapping, stepped from outside the runner (the Python
// package's Scenario.controller(), for a loop or a hardware script written by the user).
//
// Options::hand_out set, a controller entry's job builds its controller as for `rtmanip run`
// and run_closed_loop (run.hpp) gives it to hand_out, owning a copy of everything it needs,
// instead of simulating. step() is the LoopControl's step_measured(): noexcept and
// allocation-free, the controller's own dt, NaN and stale-sample checks in force.
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "loop_control.hpp"
#include "rtmanip/core/fault.hpp"

namespace rtmanip::cli {

class ExternalController {
 public:
  virtual ~ExternalController() = default;
  /// Numbers step() reads from y: the entry's measurement (plant output, joint state
  /// [q, q'] or full state).
  [[nodiscard]] virtual int measurement_size() const noexcept = 0;
  /// Joints of the reference and commands of u.
  [[nodiscard]] virtual int inputs() const noexcept = 0;
  /// u from the measurement y (measurement_size() numbers) and the reference r: inputs()
  /// values, then as many rates, accelerations and jerks (4 inputs() numbers in all; the
  /// entry reads what its controller needs).
  virtual void step(const double* y, const double* r, double* u) noexcept = 0;
  /// States of the plant the controller was built for.
  [[nodiscard]] virtual int state_size() const noexcept = 0;
  /// u at sample time t from that plant's full state x (state_size() numbers): the entry's
  /// measurement taken of x as the runner's closed loop takes it; r as for step().
  virtual void step_state(double t, const double* x, const double* r, double* u) noexcept = 0;
  virtual void reset() noexcept = 0;
  [[nodiscard]] virtual Fault last_fault() const noexcept = 0;
};

/// Where a controller entry's job hands its controller (Options::hand_out).
using ControllerHandOut = std::function<void(std::unique_ptr<ExternalController>)>;

/// ExternalController owning its plant (the measurement projection reads it), controller
/// and report, and the EntryControl over them.
template <class P, class C, class Measure, class ToReference, class CReport>
class OwnedExternalController final : public ExternalController {
 public:
  static constexpr int NJ = P::kInputs;
  OwnedExternalController(const P& plant, const C& controller, Measure measure,
                          ToReference to_reference, const CReport& report)
      : plant_(plant),
        controller_(controller),
        report_(report),
        control_(plant_, controller_, std::move(measure), std::move(to_reference), report_) {}
  OwnedExternalController(const OwnedExternalController&) = delete;
  OwnedExternalController& operator=(const OwnedExternalController&) = delete;

  [[nodiscard]] int measurement_size() const noexcept override {
    return control_.measurement_size();
  }
  [[nodiscard]] int inputs() const noexcept override { return NJ; }
  void step(const double* y, const double* r, double* u) noexcept override {
    Eigen::Map<Vector<double, NJ>> out(u);
    out = control_.step_measured(std::numeric_limits<double>::quiet_NaN(), y, reference_of(r));
  }
  [[nodiscard]] int state_size() const noexcept override { return P::kStates; }
  void step_state(double t, const double* x, const double* r, double* u) noexcept override {
    const typename P::State state = Eigen::Map<const typename P::State>(x);
    Eigen::Map<Vector<double, NJ>> out(u);
    out = control_.step(t, state, reference_of(r));
  }
  void reset() noexcept override { control_.reset(); }
  [[nodiscard]] Fault last_fault() const noexcept override { return control_.last_fault(); }

 private:
  /// r: the value, rate, acceleration and jerk per joint (4 NJ numbers).
  static ReferenceValue<double, NJ> reference_of(const double* r) noexcept {
    using V = Vector<double, NJ>;
    ReferenceValue<double, NJ> ref;
    ref.value = Eigen::Map<const V>(r);
    ref.rate = Eigen::Map<const V>(r + NJ);
    ref.acceleration = Eigen::Map<const V>(r + 2 * NJ);
    ref.jerk = Eigen::Map<const V>(r + 3 * NJ);
    return ref;
  }

  P plant_;
  C controller_;
  CReport report_;
  EntryControl<P, C, Measure, ToReference, CReport> control_;
};

}  // namespace rtmanip::cli
