#pragma once
// Deprecated: the former name of <rtmanip/io/format.hpp> (docs/design.md, "The compiled
// libraries"). rtmanip::reference::X still names rtmanip::io::X.
#include "rtmanip/io/format.hpp"

namespace rtmanip::reference {
using namespace rtmanip::io;
}  // namespace rtmanip::reference
