#pragma once
// The controller of a run as the per-plant loops see it: one virtual call per sample.
//
// A controller entry (src/entries/controllers/<type>.cpp) wraps its controller, the measurement it
// reads (Measure: PlantOutput, JointState, FullState), its reference mapping and its report
// in an EntryControl. The loops that drive it (run_plant_loop in run.hpp, run_plant_live and
// run_plant_udp in realtime.hpp) take a LoopControl<P>, so they are compiled once per plant,
// in the model entries (RTMANIP_INSTANTIATE_RUN), and not once per (plant, controller) pair:
// a controller entry compiles its controller and this adapter only. The call is noexcept and
// allocates nothing, like the controller's own step().
#include <nlohmann/json.hpp>

#include <ostream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/reference.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip::cli {

template <class P>
class LoopControl {
 public:
  using State = typename P::State;
  using Input = typename P::Input;
  using Reference = ReferenceValue<double, P::kInputs>;
  using Joints = Vector<double, P::kInputs>;

  LoopControl() = default;
  LoopControl(const LoopControl&) = delete;
  LoopControl& operator=(const LoopControl&) = delete;
  virtual ~LoopControl() = default;

  /// The command at sample time t, from the plant's full state x (the entry applies its
  /// measurement to x) and the scenario's reference value r.
  [[nodiscard]] virtual Input step(double t, const State& x, const Reference& r) noexcept = 0;
  /// The command from a measurement received from outside (rtmanip rt --udp): y holds
  /// measurement_size() numbers in the layout of the entry's measurement; t is the sample
  /// time, NaN where the caller has none (ExternalController::step: the joint reference r
  /// it gives is then the whole reference).
  [[nodiscard]] virtual Input step_measured(double t, const double* y,
                                            const Reference& r) noexcept = 0;
  [[nodiscard]] virtual int measurement_size() const noexcept = 0;
  virtual void reset() noexcept = 0;
  /// The faults the controller raised at its last step.
  [[nodiscard]] virtual Fault last_fault() const noexcept = 0;

  /// The controller report's columns, its per-sample values and its metrics.
  [[nodiscard]] virtual std::vector<std::string> columns() const = 0;
  virtual void sample(double t, const State& x, const Joints& q, double* cols) = 0;
  virtual void finish(nlohmann::json& metrics, std::ostream& text) = 0;
};

/// A controller entry's controller C reading Measure, its reference mapped by ToReference
/// (from the joint reference value r, or from (t, r) where the entry's reference is a
/// function of time of its own: a Cartesian path), reported by CReport (run.hpp's
/// NoControllerReport, or the entry's own).
template <class P, class C, class Measure, class ToReference, class CReport>
class EntryControl final : public LoopControl<P> {
 public:
  using Base = LoopControl<P>;
  using typename Base::Input;
  using typename Base::Joints;
  using typename Base::Reference;
  using typename Base::State;
  using Measurement = std::decay_t<decltype(std::declval<const Measure&>()(
      std::declval<const P&>(), 0.0, std::declval<const State&>()))>;

  EntryControl(const P& plant, C& controller, Measure measure, ToReference to_reference,
               CReport& report)
      : plant_(plant),
        c_(controller),
        measure_(std::move(measure)),
        to_reference_(std::move(to_reference)),
        report_(report) {}

  [[nodiscard]] Input step(double t, const State& x, const Reference& r) noexcept override {
    return c_.step(measure_(plant_, t, x), reference(t, r));
  }
  [[nodiscard]] Input step_measured(double t, const double* y,
                                    const Reference& r) noexcept override {
    const Measurement m = Eigen::Map<const Measurement>(y);
    return c_.step(m, reference(t, r));
  }
  [[nodiscard]] int measurement_size() const noexcept override {
    return Measure::template outputs<P>;
  }
  void reset() noexcept override { c_.reset(); }
  [[nodiscard]] Fault last_fault() const noexcept override { return last_faults(c_); }

  [[nodiscard]] std::vector<std::string> columns() const override { return report_.columns(); }
  void sample(double t, const State& x, const Joints& q, double* cols) override {
    report_.sample(c_, t, x, q, cols);
  }
  void finish(nlohmann::json& metrics, std::ostream& text) override {
    report_.finish(c_, metrics, text);
  }

 private:
  [[nodiscard]] decltype(auto) reference(double t, const Reference& r) noexcept {
    if constexpr (std::is_invocable_v<ToReference&, double, const Reference&>) {
      return to_reference_(t, r);
    } else {
      return to_reference_(r);
    }
  }

  const P& plant_;
  C& c_;
  Measure measure_;
  ToReference to_reference_;
  CReport& report_;
};

/// A LoopControl as a discrete controller of the plant's full state (what ClosedLoop and
/// PeriodicLoop step), the sample time of each step given by `Clock` (k h).
template <class P, class Clock>
class FullStateControl {
 public:
  using Reference = ReferenceValue<double, P::kInputs>;
  struct Faults {
    Fault last = Fault::none;
  };

  FullStateControl(LoopControl<P>& control, Clock clock) noexcept
      : c_(control), clock_(std::move(clock)) {}
  [[nodiscard]] typename P::Input step(const typename P::State& x, const Reference& r) noexcept {
    return c_.step(clock_(), x, r);
  }
  void reset() noexcept {
    clock_.reset();
    c_.reset();
  }
  [[nodiscard]] Faults faults() const noexcept { return {c_.last_fault()}; }

 private:
  LoopControl<P>& c_;
  Clock clock_;
};

/// The time of the k-th step() since reset(): k h, as ClosedLoop computes its sample time.
class CountingClock {
 public:
  explicit CountingClock(double h) noexcept : h_(h) {}
  double operator()() noexcept { return 0.0 + static_cast<double>(k_++) * h_; }
  void reset() noexcept { k_ = 0; }

 private:
  double h_;
  long k_ = 0;
};

}  // namespace rtmanip::cli
