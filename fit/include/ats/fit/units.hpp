// units.hpp — the display scale factors of the fit's quantities, in one place.
//
// The fit works in SI-like base units (g, g/g, °C, s); people read bias in µg and
// scale-factor errors in ppm:  value_ug = value_g · kUgPerG,  value_ppm = ratio · kPpmPerRatio.
#pragma once

#include <string_view>

namespace ats::fit {

inline constexpr double kUgPerG = 1e6;       ///< micro-g per g
inline constexpr double kPpmPerRatio = 1e6;  ///< parts per million per unit ratio

/// How a person reads a unit key of the stored documents ("ug" → "µg", "ug_per_c" →
/// "µg/°C", "ppm_per_c" → "ppm/°C"); any other key is shown as it is.
constexpr std::string_view unit_text(std::string_view unit_key) {
  if (unit_key == "ug") return "µg";
  if (unit_key == "ug_per_c") return "µg/°C";
  if (unit_key == "ppm_per_c") return "ppm/°C";
  return unit_key;
}

}  // namespace ats::fit
