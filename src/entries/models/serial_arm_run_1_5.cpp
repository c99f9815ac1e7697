// The runner's per-plant parts (RTMANIP_INSTANTIATE_RUN) for the serial arms of 1 to 5
// joints; two units, so that the build of the ten serial-arm plants runs in parallel.
#include "entries/models/serial_arm.hpp"
#include "runner/run.hpp"

RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<1>)
RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<2>)
RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<3>)
RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<4>)
RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<5>)
