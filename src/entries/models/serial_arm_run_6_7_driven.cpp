// The runner's per-plant parts (RTMANIP_INSTANTIATE_RUN) for the serial arms of 6 and 7
// joints and the voltage-driven arms: 3 joints (the seed 001 class), 6 and 7 (UR5- and
// Panda-class). A driven arm of another joint count is refused at `drives:`. Every plant
// listed here costs every controller entry one more instantiation (docs/serial_arm.md).
#include "entries/models/serial_arm.hpp"
#include "runner/run.hpp"

RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<6>)
RTMANIP_INSTANTIATE_RUN(rtmanip::SerialArmPlant<7>)
RTMANIP_INSTANTIATE_RUN(rtmanip::DrivenSerialArm<3>)
RTMANIP_INSTANTIATE_RUN(rtmanip::DrivenSerialArm<6>)
RTMANIP_INSTANTIATE_RUN(rtmanip::DrivenSerialArm<7>)
