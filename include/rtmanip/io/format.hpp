#pragma once
// Numbers as text for messages, reports and scenario text: the one number formatter of the
// compiled part, the command line and the Python module. (CSV and JSON outputs write
// shortest round-trip numbers themselves: output.hpp.)
#include <string>

namespace rtmanip::io {

/// v with `significant` significant digits, as printf's %g and std::ostream at that
/// precision: "1.5", "2e-06", "nan", "inf", "-inf". With 17 digits the text reads back as
/// the same double. Messages use the default, 10.
[[nodiscard]] std::string format_number(double v, int significant = 10);

/// v with `decimals` digits after the point, as printf's %f, for tables and reports: "-"
/// for NaN (a missing value), "inf" and "-inf".
[[nodiscard]] std::string format_fixed(double v, int decimals = 4);

}  // namespace rtmanip::io
