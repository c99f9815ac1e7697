#pragma once
// The analog loop of the feedback_linearization entry: the law applied continuously inside
// the plant's right-hand side (AnalogFeedbackLoop, AnalogIntegralFeedbackLoop), recorded by
// the runner's RunRecorder at every sample_time_s. The one controller entry that runs a
// loop of its own instead of the runner's sampled one.
#include <algorithm>
#include <string>
#include <vector>

#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/feedback_linearization_integral.hpp"
#include "runner/run.hpp"

namespace rtmanip::cli {

/// The continuous loop of a controller: AnalogFeedbackLoop (state: the plant's), or for
/// the law with integral action AnalogIntegralFeedbackLoop (the plant's state, then e0).
template <class P, class C, class Ref>
struct AnalogLoopOf {
  using type = AnalogFeedbackLoop<P, C, Ref>;
};
template <class P, class M, class Ref>
struct AnalogLoopOf<P, IntegralFeedbackLinearizationController<M>, Ref> {
  using type = AnalogIntegralFeedbackLoop<P, IntegralFeedbackLinearizationController<M>, Ref>;
};

/// The law applied continuously (AnalogFeedbackLoop, the h -> 0 limit of a sampled
/// controller): the plant integrates u = law(y(t), r(t)) inside its right-hand side, and
/// the sample time is only the recording interval. For a controller with a pure
/// evaluate(y, r).u; with integral action the integral e0 is part of the integrated state
/// and carries over from piece to piece. The run is split where the reference's
/// derivatives jump (ReferenceSignal::breakpoints), so that a variable-step integrator
/// restarts there; each piece runs on its own clock (TimeShiftedReference).
template <class P, class C, class ToReference>
Result run_analog(const RunSpec& spec, const P& plant, const C& controller,
                  ToReference to_reference, io::OutputSet& out,
                  const std::string& controller_name) {
  constexpr int NJ = P::kInputs;
  using State = typename P::State;
  const LoopSettings& ls = spec.loop;
  RunRecorder<P> rec(spec, plant, out, {});
  auto ref_fn = [&rec, &to_reference](double t) { return to_reference(rec.reference(t)); };
  using RefFn = decltype(ref_fn);
  using Shifted = TimeShiftedReference<RefFn>;
  using Loop = typename AnalogLoopOf<P, C, Shifted>::type;
  using LoopState = typename Loop::State;
  constexpr int NX = P::kStates;
  const ReferenceSignal<double, NJ> signal = spec.reference.template as_signal<NJ>();

  // Piece boundaries (sample indices) at the reference's breakpoints inside the run.
  std::vector<long> cuts{0};
  double bp[2];
  const int nb = signal.breakpoints(bp);
  for (int i = 0; i < nb; ++i) {
    const double b = std::min(ls.duration, bp[i]);
    if (!(b > 0.0)) continue;
    const long kb = std::clamp(sample_count(b, ls.sample_time), 0L, ls.samples);
    if (kb > cuts.back()) cuts.push_back(kb);
  }
  if (cuts.back() < ls.samples) cuts.push_back(ls.samples);

  LoopState x = LoopState::Zero();
  x.template head<NX>() = rec.initial_state();  // an integral starts at 0
  std::vector<solvers::CvodeEvent> events;
  solvers::CvodeStats stats;
  long k_global = 0;
  for (std::size_t piece = 0; piece + 1 < cuts.size(); ++piece) {
    const long n = cuts[piece + 1] - cuts[piece];
    const double t0 = static_cast<double>(cuts[piece]) * ls.sample_time;
    const Shifted ref{ref_fn, t0};
    const Loop analog(plant, controller, ref);
    ZeroCommand<double, NJ, typename C::Reference> none;
    AnyAdvancer<Loop> advancer(ls);
    ClosedLoop loop(analog, none, ref, advancer, ls.sample_time, x);
    auto sink = [&](const Sample<Loop, typename C::Reference>& s) {
      if (piece > 0 && s.k == 0) return;  // the boundary sample, recorded by the last piece
      const double t = t0 + s.t;
      const State xp = s.x.template head<NX>();
      const auto law = [&] {
        if constexpr (LoopState::RowsAtCompileTime > NX)
          return controller.evaluate(plant.output(s.t, xp), s.r,
                                     s.x.template tail<LoopState::RowsAtCompileTime - NX>());
        else
          return controller.evaluate(plant.output(s.t, xp), s.r);
      }();
      Fault fault = law.fault;
      if (law.saturated) fault |= Fault::saturated;
      const long k = k_global++;
      rec.record(k, t, xp, law.u, fault);
      rec.progress(k, t);
    };
    State last = x.template head<NX>();  // the last finite state
    for (long k = 0; k < n; ++k) {
      loop.step(sink);
      const State xp = loop.state().template head<NX>();
      if (!loop.state().allFinite()) rec.diverged(t0 + loop.time(), last, xp);
      last = xp;
    }
    loop.sample(sink);
    x = loop.state();
    for (const auto& e : loop.advancer().events()) events.push_back(e);
    const auto st = loop.advancer().stats();
    stats.steps += st.steps;
    stats.rhs_evals += st.rhs_evals;
    stats.root_events += st.root_events;
  }
  Result res = rec.finish(State(x.template head<NX>()), events, stats, controller_name);
  res.text = std::string(controller_name) + " (analog law, recorded every " +
             std::to_string(ls.sample_time) + " s)\n" + res.text;
  return res;
}

}  // namespace rtmanip::cli
