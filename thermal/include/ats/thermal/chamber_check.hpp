// chamber_check.hpp — does what a controller reports make physical sense, and
// does the register map match the controller it talks to (checked at connect,
// before anything moves).
//
// Plausible temperature (what a climatic chamber's air or setpoint can be):
//     finite  ∧  −100 °C ≤ T ≤ +200 °C  ∧  ¬(0 < |T| < FLT_MIN)
// The last clause refuses float32 subnormals: a word-order mismatch turns an
// exact value such as +20.0 °C (words 41A0 0000) into 2.35e-41 °C (words
// swapped), which the range alone would accept.
#pragma once

#include "ats/thermal/chamber.hpp"
#include "ats/thermal/error.hpp"

#include <string>

namespace ats::thermal {

inline constexpr double kPlausibleMinTempC = -100.0;
inline constexpr double kPlausibleMaxTempC = 200.0;

/// True when `temp_c` is a temperature a chamber's air or setpoint can have (rule above).
bool plausible_temp_c(double temp_c);

/// "" when plausible_temp_c(temp_c), else why not, e.g.
/// "+2.35e-41 °C is a float32 subnormal, not a temperature".
std::string implausible_temp_reason(double temp_c);

struct ConnectCheckOptions {
  /// Two readings of the air taken one after the other at connect must agree
  /// within this, °C (a real air temperature cannot jump; garbage decodes do).
  double pv_consistency_c = 5.0;
};

/// Check the controller against its map before anything moves:
///   1. read() twice: PV and SP plausible both times, the two PVs within
///      pv_consistency_c of each other; at connect a non-zero |value| below
///      1e-3 °C also counts as implausible when the driver can name a decoding
///      that makes sense (explain_implausible_reading());
///   2. only then a test write of the setpoint the controller holds
///      (apply_setpoint_c of the SP just read): it must read back identically
///      (within the encoding's resolution).
/// Nothing is written when step 1 fails. Fatal Error
///   "<endpoint>: the register map does not match the controller: <what>; likely cause: <cause>"
/// where <cause> is the driver's explanation or the list "word order (word_order),
/// scaling (decimals / scale), a wrong register address, a wrong unit id".
/// Link errors come back as they are (retryable).
[[nodiscard]] Status check_chamber_at_connect(Chamber& chamber, const ConnectCheckOptions& options = {});

/// The generic list of causes used above and by apply_setpoint_c().
std::string generic_map_mismatch_causes();

}  // namespace ats::thermal
