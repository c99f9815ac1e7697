// The near_min_time job (entries/controllers/near_min_time_job.hpp) for part 3 of the plants
// (RTMANIP_PLANTS_PART_3, generated from the model entries by cmake/RtmanipRunner.cmake):
// the design and the controller are the heaviest code of the entries, so the plants are
// dealt into parts that build in parallel.
#include "entries/controllers/near_min_time_job.hpp"

RTMANIP_PLANTS_PART_3(RTMANIP_NEAR_MIN_TIME_JOB)
