#pragma once
// Deprecated: the former name of <rtmanip/solvers/optimize.hpp> (docs/design.md, "The compiled
// libraries"). rtmanip::reference::X still names rtmanip::solvers::X.
#include "rtmanip/solvers/optimize.hpp"

namespace rtmanip::reference {
using namespace rtmanip::solvers;
}  // namespace rtmanip::reference
