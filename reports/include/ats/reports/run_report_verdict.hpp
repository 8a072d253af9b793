// run_report_verdict.hpp — what the run report knows about verdicts and limits.
//
// The station stores its end-of-run verdict per device as an event (kind info when the
// device passed, warning otherwise) whose message is station::format_verdict_line():
//
//     verdict PASS  SN-0001  completeness pass  temp_band pass  abs_bias fail (|b0| 6.1 mg > 5 mg)
//
// (overall PASS / FAIL / INCONCLUSIVE, then "name status" per check, a failed check
// followed by its detail in parentheses; fields separated by two spaces). Since wave 2 the
// event's detail_json holds the measured values too (station to_json(DeviceVerdict)):
//
//     {"serial":"SN-0001","overall":"pass","checks":[{"name":"completeness",
//      "status":"pass","value":1.0,"limit":0.99,"unit":"fraction","detail":"…"}, …]}
//
// (station units: fraction, readings, mg, ug_per_c, ppm_per_c, ug, cycle, s). Older runs
// have only the line: their checks carry no value. A fit stores its acceptance checks in the
// same form (fit JSON "acceptance.checks", docs/fit-json.md); for a fit stored without them
// the report compares the fit with [acceptance] itself (acceptance_checks below).
#pragma once

#include "ats/fit/fit_types.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::reports {

struct StoredCheck {
  std::string name;    ///< completeness, temp_band, abs_bias, bias_tc, sf_tc, residual, noise, training
  std::string status;  ///< pass, fail, not_evaluated
  std::string detail;  ///< from the line: failed checks only; from detail_json: every check
  std::optional<double> value;  ///< measured, in `unit` (detail_json only)
  std::optional<double> limit;  ///< limit, in `unit` (detail_json only)
  std::string unit;             ///< station unit (detail_json only)
};

struct StoredVerdict {
  std::string overall;  ///< PASS, FAIL or INCONCLUSIVE
  std::string serial;
  std::vector<StoredCheck> checks;
};

/// Parse a verdict event (format above). nullopt when `message` is not one. When
/// `detail_json` is the verdict document, the checks take their values, limits, units and
/// details from it (a malformed document is ignored: the line alone is used).
std::optional<StoredVerdict> parse_verdict_event(std::string_view message, std::string_view detail_json = {});

/// Checks stored as [{"name", "status", "value", "limit", "unit", "detail"}] (a fit's
/// "acceptance.checks"); entries without a string name are left out.
std::vector<StoredCheck> stored_checks_from_json(const nlohmann::json& checks);

/// A station check value for people: `text` in display units ("99.6 %", "1.02 mg",
/// "12.3 µg/°C", "cycle 6"), and the comparison with the limit ("≥ 99 %", "≤ 5 mg").
struct CheckDisplay {
  std::string measured;
  std::string limit;
};
CheckDisplay display_check(const StoredCheck& c);

/// One numeric limit of the plan snapshot.
struct PlanLimit {
  std::string section;  ///< "limits" or "acceptance"
  std::string key;      ///< e.g. "max_abs_bias_mg"
  double value = 0.0;
  std::string unit;     ///< from the key's suffix: "°C", "°C/min", "mg", "µg", "µg/°C", "ppm/°C"
};

/// Numeric keys of [limits] and [acceptance] of a plan TOML text, in file order.
/// A plan that does not parse gives an error message naming line and column.
struct PlanLimits {
  std::vector<PlanLimit> limits;
  std::string error;  ///< "" when the TOML parsed
  std::optional<double> find(std::string_view section, std::string_view key) const;
};
PlanLimits plan_limits_from_toml(std::string_view plan_toml);

/// The fit's numbers against [acceptance] (only the limits present are checked):
///   abs_bias |K0(T_ref)| = |b0|, mg       vs max_abs_bias_mg
///   bias_tc  |b1|, µg/°C                  vs max_bias_tc_ug_per_c
///   sf_tc    |s1|, ppm/°C                 vs max_sf_tc_ppm_per_c
///   residual residual rms after compensation, µg  vs max_residual_ug
/// A term the fit did not estimate is checked as 0 (that is what compensation uses) and
/// its detail says so.
struct AcceptanceCheck {
  std::string name;
  double value = 0.0;
  double limit = 0.0;
  std::string unit;
  bool pass = false;
  std::string detail;
};
std::vector<AcceptanceCheck> acceptance_checks(const fit::FitResult& fit, const PlanLimits& limits);

}  // namespace ats::reports
