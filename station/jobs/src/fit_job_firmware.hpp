// fit_job_firmware.hpp — internal to the fit job: what firmware will deliver with a fit
// (its firmware residual, both blob formats) and what [acceptance] judges of it
// (see ats/station/jobs/fit_job.hpp and docs/fit-json.md "firmware_residual").
#pragma once

#include "ats/db/fit_samples.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/station/run/verdict.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace ats::station::detail {

/// The firmware residual of a fit and the numbers acceptance takes from it.
struct FirmwareFigures {
  nlohmann::json json;         ///< the stored "firmware_residual" object
  AcceptanceInputs acceptance; ///< b0, b1, s1, firmware residual rms and noise
};

/// `doc` is the fit document as it will be stored (fit::to_json plus "firmware_rate"): the
/// coefficient set is built from it exactly as `ats export` builds it (format 2 when the fit
/// found τ, h or c, else 1), and its firmware residual computed over every run's samples
/// (one power-on per run) with the C99 reference, for format 1 and — when the set has τ, h
/// or c — format 2. A fit no set can be made of (bias-only, undetermined term) gives
/// {"available": false, "reason"}.
FirmwareFigures firmware_figures(const fit::FitResult& fit, const nlohmann::json& doc,
                                 const std::vector<const db::DeviceRunSamples*>& runs, double bin_width_c);

}  // namespace ats::station::detail
