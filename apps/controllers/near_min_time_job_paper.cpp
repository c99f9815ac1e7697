// The near_min_time job (controllers/near_min_time_job.hpp) for the papers' plants.
#include "controllers/near_min_time_job.hpp"

RTMANIP_PAPER_PLANTS(RTMANIP_NEAR_MIN_TIME_JOB)
