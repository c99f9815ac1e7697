// The near_min_time job (controllers/near_min_time_job.hpp) for the serial arms of 5 to 7 joints.
#include "controllers/near_min_time_job.hpp"

RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<5>)
RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<6>)
RTMANIP_NEAR_MIN_TIME_JOB(rtmanip::SerialArmPlant<7>)
