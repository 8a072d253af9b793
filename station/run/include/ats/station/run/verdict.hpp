// verdict.hpp — the verdict per device against the plan's limits.
//
// Pure evaluation (no I/O). Each check is pass / fail / not_evaluated, with the value it
// measured, the limit and the unit, so that whatever stores a verdict stores its numbers.
//
// At the end of a run, over the readings the run collected (evaluate_device), in order:
//  1. completeness   valid readings / expected readings >= min_completeness
//                    (expected = samples taken × positions of the device; a
//                    reading is invalid when the scanner gave none / overload).
//                    Below it the check is not_evaluated (the device gets
//                    inconclusive, not fail): missing readings do not show the
//                    unit is bad, they leave it unjudged.
//  2. temp_band      every device-temperature reading inside the plan's hard
//                    limits [min_dut_temp_c, max_dut_temp_c].
//
// Then, when the plan has an [acceptance] section, on the device's stored fit of the run
// (`ats fit`; the run's own fit at its end: station/jobs run_acceptance.hpp), in order:
//        abs_bias    |b_0|                 <= max_abs_bias_mg
//        bias_tc     |b_1|                 <= max_bias_tc_ug_per_c
//        sf_tc       |s_1|                 <= max_sf_tc_ppm_per_c
//        residual    firmware residual rms <= max_residual_ug
//        noise       firmware residual noise <= max_noise_ug
//    The firmware residual is that of exactly what the exported coefficient set makes a
//    unit compensate, run through the C99 reference (reports/firmware_residual.hpp); its
//    noise is sqrt(Σ(r_k − r_{k−1})² / 2M) over successive readings at the same angle
//    (differences remove the slow part left in the residuals). A b_k or s_k the fit did
//    not estimate is judged as 0 (that is what firmware compensates) and its detail says so.
//
// Overall: fail if any check fails; inconclusive if none fails but one was
// not evaluated; pass otherwise.
#pragma once

#include "ats/station/plan/plan.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ats::station {

/// One reading of one device at one position.
struct DeviceReading {
  double temp_c = 0.0;     ///< device temperature (internal sensor, else fixture), °C
  double a_i_g = 0.0;      ///< input-axis acceleration, g (cos θ of the positioner angle)
  double output_ma = 0.0;  ///< output current, mA (volts / load_ohm · 1000)
  bool valid = true;       ///< false: the scanner gave no usable value
};

/// Everything the verdict needs about one device.
struct DeviceData {
  std::string serial;
  std::vector<DeviceReading> readings;  ///< in time order
  std::size_t expected_readings = 0;    ///< samples taken × the device's positions
};

struct VerdictOptions {
  /// Fraction of expected readings that must be valid. 0.99: one reading in a
  /// hundred may be lost to a crash (the last second before it) or a glitch.
  double min_completeness = 0.99;
  double min_dut_temp_c = -42.0;  ///< from the plan's limits
  double max_dut_temp_c = 72.0;
};

/// Options from a plan (its hard limits on the device temperature).
VerdictOptions verdict_options_from_plan(const Plan& plan);

enum class CheckStatus { pass, fail, not_evaluated };
enum class OverallVerdict { pass, fail, inconclusive };

std::string to_string(CheckStatus s);
std::string to_string(OverallVerdict v);

struct VerdictCheck {
  std::string name;    ///< completeness, temp_band, abs_bias, bias_tc, sf_tc, residual, noise, training
  CheckStatus status = CheckStatus::not_evaluated;
  double value = 0.0;  ///< measured, in `unit`
  double limit = 0.0;  ///< limit, in `unit`
  std::string unit;    ///< "fraction", "mg", "ug_per_c", "ppm_per_c", "ug", "readings"
  std::string detail;  ///< one line for the operator
};

struct DeviceVerdict {
  std::string serial;
  OverallVerdict overall = OverallVerdict::inconclusive;
  std::vector<VerdictCheck> checks;
};

/// What [acceptance] judges, taken from one stored fit (see the file comment).
struct AcceptanceInputs {
  std::optional<double> bias_g;                ///< b_0, g (nullopt: not estimated: judged as 0)
  std::optional<double> bias_tc_g_per_c;       ///< b_1, g/°C (nullopt: not estimated or order 0)
  std::optional<double> sf_tc_per_c;           ///< s_1, 1/°C (nullopt: not estimated or order 0)
  std::optional<double> firmware_residual_ug;  ///< rms of the firmware residual, µg
  std::optional<double> noise_ug;              ///< noise of the firmware residual, µg
  std::string firmware_what;  ///< what firmware compensates, e.g. "blob format 2: K0, K1, h"
  std::string unavailable;    ///< why there is no firmware residual (the export would be refused)
};

/// The five acceptance checks, in the order of the file comment; residual and noise are
/// not_evaluated (detail: `unavailable`) without a firmware residual.
std::vector<VerdictCheck> acceptance_checks(const AcceptanceInputs& inputs, const AcceptanceLimits& limits);

/// Checks as stored (fit JSON "acceptance", verdict events' detail_json):
/// [{"name", "status", "value", "limit", "unit", "detail"}], and back. A malformed entry
/// reads as not_evaluated with the problem in its detail.
nlohmann::json to_json(const std::vector<VerdictCheck>& checks);
std::vector<VerdictCheck> checks_from_json(const nlohmann::json& checks);
/// {"serial", "overall", "checks": to_json(checks)}: the detail_json of a verdict event.
nlohmann::json to_json(const DeviceVerdict& v);

/// Overall from checks: fail if any fails, inconclusive if none fails but one
/// was not evaluated, pass otherwise. Used again after the engine appends the
/// "training" check of a plan with [training] (training_session.hpp).
OverallVerdict overall_of(const std::vector<VerdictCheck>& checks);

/// Evaluate one device at the end of its run (completeness, temp_band). Never throws for
/// data (empty data → completeness not evaluated).
DeviceVerdict evaluate_device(const DeviceData& data, const VerdictOptions& options);

/// "PASS  SN123  completeness pass  temp_band pass  …" — one line per device;
/// a failed check, the training check and the residual check carry their detail in
/// parentheses (the residual's names what firmware compensates and the figure judged).
std::string format_verdict_line(const DeviceVerdict& v);

}  // namespace ats::station
