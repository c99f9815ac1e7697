// The runner's per-plant parts (RTMANIP_INSTANTIATE_RUN) for the serial arms of 6 and 7
// joints and the driven arms.
#include "models/serial_arm.hpp"
#include "runner/run.hpp"

RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<6>)
RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<7>)
RTMANIP_DRIVEN_SERIAL_ARMS(RTMANIP_INSTANTIATE_RUN)
