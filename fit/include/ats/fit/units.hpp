// units.hpp — the display scale factors of the fit's quantities, in one place.
//
// The fit works in SI-like base units (g, g/g, °C, s); people read bias in µg and
// scale-factor errors in ppm:  value_ug = value_g · kUgPerG,  value_ppm = ratio · kPpmPerRatio.
#pragma once

namespace ats::fit {

inline constexpr double kUgPerG = 1e6;       ///< micro-g per g
inline constexpr double kPpmPerRatio = 1e6;  ///< parts per million per unit ratio

}  // namespace ats::fit
