// The runner's per-plant parts (RTMANIP_INSTANTIATE_RUN) for the linearized flexible
// links, apart from flexible_link.cpp so that the two halves build in parallel. The model
// report (models/flexible_link.hpp) must be the one the entry uses.
#include "entries/models/flexible_link.hpp"
#include "runner/run.hpp"

RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLinkLinearized<1>)
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLinkLinearized<2>)
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLinkLinearized<3>)
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLinkLinearized<4>)
