// plan_json.hpp — a Plan and plan errors as JSON (for `ats plan validate --json`
// and for storing the normalised plan with a run).
#pragma once

#include "ats/station/plan/plan.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace ats::station {

/// The normalised plan: every key with its value after defaults, the
/// register map resolved, plus "scan_duration_s". Keys and units as in
/// docs/plan.md; source_text is not included.
nlohmann::json plan_to_json(const Plan& plan);

/// [{"file", "line", "column", "key", "message"}, ...]
nlohmann::json plan_errors_to_json(const std::vector<PlanError>& errors);

}  // namespace ats::station
