// The near_min_time job (controllers/near_min_time_job.hpp) for the serial arms of 1 to 4 joints.
#include "controllers/near_min_time_job.hpp"

RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<1>)
RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<2>)
RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<3>)
RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<4>)
