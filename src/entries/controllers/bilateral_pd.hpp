#pragma once
// The bilateral_pd controller: block, shared by the controller entry and the seed 002
// analysis experiment.
#include <optional>

#include "rtmanip/analysis/master_slave_modes.hpp"
#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

struct GainDesign {
  double zeta_d = 0.0;
  double omega_d_hz = 0.0;
  master_slave::GainRule rule = master_slave::GainRule::eq17;
};
GainDesign read_gain_design(const io::Params& p);
master_slave::GainRule read_gain_rule(const io::Params& p);
const char* gain_rule_name(master_slave::GainRule r);

struct BilateralSetup {
  BilateralPdParams<double> pd;
  std::optional<GainDesign> design;  ///< where kp, kd came from (eq. 18), if designed
};
/// kp and kd, or design: {zeta_d, omega_d_hz, rule} (eq. 18 on the model's parameters).
BilateralSetup read_bilateral_pd(const io::Params& controller,
                                 const MasterSlaveParams<double>& model);

}  // namespace rtmanip::cli
