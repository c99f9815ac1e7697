// near_min_time's job for the voltage-driven serial arms (the seed 001 arm of armature_arm,
// and serial_arm with drives:), apart from the other plants' so that it builds in parallel
// with them (near_min_time_job.hpp).
#include "controllers/near_min_time_job.hpp"

RTMANIP_DRIVEN_SERIAL_ARMS(RTMANIP_NEAR_MIN_TIME_JOB)
