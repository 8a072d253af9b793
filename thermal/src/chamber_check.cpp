// chamber_check.cpp — plausibility of controller readings and the connect-time check (chamber_check.hpp).
#include "ats/thermal/chamber_check.hpp"

#include "ats/input/number_text.hpp"

#include <cfloat>
#include <cmath>

namespace ats::thermal {

namespace {
// At connect only: a non-zero value this small is suspicious when the driver can decode it better.
constexpr double kTinyAtConnectC = 1e-3;

std::string temp_text(double c) { return input::number_text("%+.6g °C", c); }

std::unexpected<Error> mismatch(Chamber& c, const std::string& what) {
  std::string cause = c.explain_implausible_reading();
  if (cause.empty()) cause = generic_map_mismatch_causes();
  return fatal(c.endpoint() + ": the register map does not match the controller: " + what + "; likely cause: " + cause);
}

/// "" when the reading is plausible at connect, else what is wrong with it.
std::string check_reading(Chamber& c, const ChamberReading& r) {
  for (const auto& [name, v] : {std::pair<const char*, double>{"air temperature (PV)", r.air_temp_c},
                                std::pair<const char*, double>{"setpoint (SP)", r.setpoint_c}}) {
    if (const std::string why = implausible_temp_reason(v); !why.empty()) return std::string(name) + " " + why;
    if (v != 0.0 && std::abs(v) < kTinyAtConnectC && !c.explain_implausible_reading().empty())
      return std::string(name) + " " + temp_text(v) + " is implausibly small";
  }
  return {};
}
}  // namespace

bool plausible_temp_c(double t) {
  if (!std::isfinite(t) || t < kPlausibleMinTempC || t > kPlausibleMaxTempC) return false;
  return t == 0.0 || std::abs(t) >= static_cast<double>(FLT_MIN);
}

std::string implausible_temp_reason(double t) {
  if (plausible_temp_c(t)) return {};
  if (!std::isfinite(t)) return temp_text(t) + " is not a finite number";
  if (t < kPlausibleMinTempC || t > kPlausibleMaxTempC) return temp_text(t) + " is outside −100…+200 °C";
  return temp_text(t) + " is a float32 subnormal, not a temperature";
}

std::string generic_map_mismatch_causes() {
  return "word order (word_order), scaling (decimals / scale), a wrong register address, or a wrong unit id";
}

Status check_chamber_at_connect(Chamber& chamber, const ConnectCheckOptions& options) {
  auto first = chamber.read();
  if (!first) return std::unexpected(first.error());
  if (const std::string w = check_reading(chamber, first.value()); !w.empty()) return mismatch(chamber, w);
  auto second = chamber.read();
  if (!second) return std::unexpected(second.error());
  if (const std::string w = check_reading(chamber, second.value()); !w.empty()) return mismatch(chamber, w);
  if (std::abs(second.value().air_temp_c - first.value().air_temp_c) > options.pv_consistency_c)
    return mismatch(chamber, "two air readings in a row differ by more than " + temp_text(options.pv_consistency_c) +
                                 " (" + temp_text(first.value().air_temp_c) + ", " +
                                 temp_text(second.value().air_temp_c) + ")");
  // The test write: the setpoint the controller already holds, so nothing moves.
  auto held = chamber.apply_setpoint_c(second.value().setpoint_c);
  if (!held) {
    if (held.error().kind == OutcomeKind::retryable) return std::unexpected(held.error());
    return fatal("test write of the held setpoint at connect: " + held.error().message);
  }
  return {};
}

}  // namespace ats::thermal
