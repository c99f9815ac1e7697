#pragma once
// The one runner: any plant of PlantVariant with any controller that it satisfies, through
// ClosedLoop (core/simulate.hpp) and the scenario's integrator, with
//   - the reference: block evaluated at every sample and mapped to the controller's
//     reference (its value, rate, ... as the controller reads them);
//   - the measurement the controller reads: the plant's output, its joint state [q, q_dot]
//     or its full state (core/adapters.hpp's projections);
//   - every sample recorded by the plant's RunRecorder (recorder.hpp): the metrics of
//     run_metrics.hpp, the time series, the model's report and the stop at a state that
//     is not finite;
//   - the controller's own report (its columns and metrics).
// Offline (run_plant_loop, here), live (realtime.hpp) or handed out to Python
// (external_control.hpp).
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "advance.hpp"
#include "external_control.hpp"
#include "loop_control.hpp"
#include "realtime.hpp"
#include "recorder.hpp"
#include "registry.hpp"
#include "rtmanip/core/adapters.hpp"
#include "rtmanip/core/simulate.hpp"

namespace rtmanip::cli {

/// y = the plant's own output.
struct PlantOutput {
  template <Plant P>
  static constexpr int outputs = P::kOutputs;
  template <Plant P>
  [[nodiscard]] typename P::Output operator()(const P& p, typename P::Scalar t,
                                              const typename P::State& x) const noexcept {
    return p.output(t, x);
  }
};

/// A controller without columns or metrics of its own. A controller report has
///   columns(); sample(controller, t, x, q, cols) at every sample (q: the joint
///   positions); finish(controller, metrics, text).
struct NoControllerReport {
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  template <class C, class X, class Q>
  void sample(const C&, double, const X&, const Q&, double*) {}
  template <class C>
  void finish(const C&, nlohmann::json&, std::ostream&) {}
};

/// The sampled closed loop of one plant, its controller behind LoopControl: the reference
/// at every sample, the command held over each period (ZOH) by the scenario's integrator,
/// every sample recorded. Compiled once per plant (RTMANIP_INSTANTIATE_RUN).
template <class P>
Result run_plant_loop(const RunSpec& spec, const P& plant, LoopControl<P>& control,
                      io::OutputSet& out, const std::string& controller_name) {
  using Full = ProjectedPlant<P, FullState>;
  using Control = FullStateControl<P, CountingClock>;
  const LoopSettings& ls = spec.loop;
  RunRecorder<P> rec(spec, plant, out, control.columns());
  const Full full(plant, FullState{});
  auto ref_fn = [&rec](double t) { return rec.reference(t); };
  const AnyAdvancer<P> advancer(ls);
  Control ctl(control, CountingClock(ls.sample_time));
  ctl.reset();
  ClosedLoop loop(full, ctl, ref_fn, advancer, ls.sample_time, rec.initial_state());
  auto sink = [&](const Sample<Full, typename Control::Reference>& s) {
    control.sample(s.t, s.x, rec.joints(s.x), rec.controller_columns());
    rec.record(s.k, s.t, s.x, s.r.value, s.u, s.fault);  // s.r: the reference at s.t
  };
  const auto& probe = spec.options.loop_probe;
  typename P::State last = rec.initial_state();  // the last finite state
  for (long k = 0; k < ls.samples; ++k) {
    loop.step(sink);
    if (k == 0 && probe) probe(true);
    if (!loop.state().allFinite()) rec.diverged(loop.time(), last, loop.state());
    last = loop.state();
    rec.progress(k, loop.time());
  }
  if (probe) probe(false);
  loop.sample(sink);
  Result res =
      rec.finish(loop.state(), loop.advancer().events(), loop.advancer().stats(), controller_name);
  std::ostringstream text;
  control.finish(res.metrics, text);
  res.text += text.str();
  return res;
}

/// Runs one closed loop and returns its report. `to_reference` maps the reference value
/// (ReferenceValue<double, kInputs>) to the controller's Reference; `Measure` picks what
/// the controller reads (PlantOutput, JointState, FullState). Offline (rtmanip run), or
/// live under rtmanip rt (realtime.hpp).
template <class P, class C, class Measure, class ToReference, class CReport = NoControllerReport>
Result run_closed_loop(const RunSpec& spec, const P& plant, C& controller, Measure measure,
                       ToReference to_reference, io::OutputSet& out, CReport creport = {},
                       const std::string& controller_name = "") {
  if (spec.options.hand_out) {
    spec.options.hand_out(
        std::make_unique<OwnedExternalController<P, C, Measure, ToReference, CReport>>(
            plant, controller, measure, to_reference, creport));
    return Result{};
  }
  EntryControl<P, C, Measure, ToReference, CReport> control(plant, controller, measure,
                                                            to_reference, creport);
  if (spec.options.live.enabled) {
    if (spec.options.live.udp_port != 0)
      return run_plant_udp(spec, plant, control, out, controller_name);
    return run_plant_live(spec, plant, control, out, controller_name);
  }
  return run_plant_loop(spec, plant, control, out, controller_name);
}

}  // namespace rtmanip::cli

// Compiled once per plant, in the model entries (RTMANIP_INSTANTIATE_RUN).
#define RTMANIP_EXTERN_RUN(...)                                                                  \
  extern template class rtmanip::cli::RunRecorder<__VA_ARGS__>;                                  \
  extern template rtmanip::cli::Result rtmanip::cli::run_plant_loop<__VA_ARGS__>(                \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  extern template rtmanip::cli::Result rtmanip::cli::run_plant_live<__VA_ARGS__>(                \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  extern template rtmanip::cli::Result rtmanip::cli::run_plant_udp<__VA_ARGS__>(                 \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);
RTMANIP_PLANTS(RTMANIP_EXTERN_RUN)
#undef RTMANIP_EXTERN_RUN

/// In a model entry: compile the runner's per-plant parts (integrators, recorder and the
/// loops: offline, live, live over UDP).
#define RTMANIP_INSTANTIATE_RUN(...)                                                             \
  template class rtmanip::cli::AnyAdvancer<__VA_ARGS__>;                                         \
  template class rtmanip::cli::RunRecorder<__VA_ARGS__>;                                         \
  template rtmanip::cli::Result rtmanip::cli::run_plant_loop<__VA_ARGS__>(                       \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  template rtmanip::cli::Result rtmanip::cli::run_plant_live<__VA_ARGS__>(                       \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  template rtmanip::cli::Result rtmanip::cli::run_plant_udp<__VA_ARGS__>(                        \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);
