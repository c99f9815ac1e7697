#include "rtmanip/io/version.hpp"

namespace rtmanip::io {
const char* version() noexcept { return "0.1.0"; }
}  // namespace rtmanip::io
