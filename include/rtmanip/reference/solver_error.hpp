#pragma once
// Deprecated: the former name of <rtmanip/solvers/solver_error.hpp> (docs/design.md, "The compiled
// libraries"). rtmanip::reference::X still names rtmanip::solvers::X.
#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::reference {
using namespace rtmanip::solvers;
}  // namespace rtmanip::reference
