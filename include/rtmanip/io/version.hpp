#pragma once
// The version of the compiled libraries rtmanip::io (YAML scenarios, URDF, CSV/JSON
// output) and rtmanip::solvers (CVODE, NLopt).
namespace rtmanip::io {
/// The library version, "MAJOR.MINOR.PATCH".
const char* version() noexcept;
}  // namespace rtmanip::io
