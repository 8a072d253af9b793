// numbers.hpp — constants the report sources share (private to reports/src).
#pragma once

#include <limits>

namespace ats::reports {

/// "No value": drawn as a gap in charts, printed as "—" in tables.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace ats::reports
