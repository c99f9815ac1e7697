// Cortex-M4 object, compiled for its size only (main() does not call it, so --gc-sections
// drops it from the image): the near-minimum-time design step (linearisation, ZOH by the
// matrix exponential, shifted deadbeat) instantiated in float for the DH arm.
#include "paper_data.hpp"

namespace rtmanip::mcu {
NearMinTimeDesign<float, 3> near_min_time_design_on_target() noexcept {
  const DhArm<3, float> arm(paper_three_link_params<float>());
  const Vector<float, 3> q_f(0.0f, 0.0f, float(embedded::kDegToRad * 90.0));
  return design_near_min_time(arm, q_f, float(embedded::kNmtSampleTime));
}
}  // namespace rtmanip::mcu
