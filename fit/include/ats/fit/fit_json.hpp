// fit_json.hpp — FitResult as JSON (structure documented in docs/fit-json.md).
#pragma once

#include <nlohmann/json.hpp>

#include "ats/fit/fit_types.hpp"

namespace ats::fit {

/// The document `ats fit --json` prints for one device (docs/fit-json.md).
/// Undetermined coefficients have "value": null, "sigma": null and a "reason".
nlohmann::json to_json(const FitResult& result);

}  // namespace ats::fit
