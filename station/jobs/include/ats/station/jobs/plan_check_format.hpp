// plan_check_format.hpp — the text and JSON forms of `ats plan check` (docs/plan-check.md).
#pragma once

#include "ats/station/jobs/plan_check.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace ats::station {

/// The report as JSON (structure in docs/plan-check.md, "JSON output").
nlohmann::json plan_check_to_json(const PlanCheckReport& report);

/// Multi-line text: header (plan, duration, fit model, noise), per device group a table
/// (coefficient, unit, nominal, predicted σ, 1σ effect at T_min and T_max in µg or ppm),
/// undetermined terms with reasons, correlated pairs, the predicted residual; last line
/// the verdict.
std::string format_plan_check(const PlanCheckReport& report);

/// Two plans side by side: duration, predicted σ of every coefficient (worst group of
/// each plan: the one with the largest predicted residual), predicted residual, verdict.
std::string format_plan_comparison(const PlanCheckReport& a, const PlanCheckReport& b);

/// The group of a report with the largest predicted residual max (the first when tied).
const DeviceGroupCheck& worst_group(const PlanCheckReport& report);

}  // namespace ats::station
