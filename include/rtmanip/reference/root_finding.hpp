#pragma once
// Deprecated: the former name of <rtmanip/solvers/root_finding.hpp> (docs/design.md, "The compiled
// libraries"). rtmanip::reference::X still names rtmanip::solvers::X.
#include "rtmanip/solvers/root_finding.hpp"

namespace rtmanip::reference {
using namespace rtmanip::solvers;
}  // namespace rtmanip::reference
