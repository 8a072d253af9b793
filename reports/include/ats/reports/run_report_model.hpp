// run_report_model.hpp — a stored fit (fits.result_json) brought back to life for reports.
//
// fits.result_json is ats::fit::to_json(FitResult) (docs/fit-json.md). The fit library
// has no reader for it, so fit_result_from_json() rebuilds the fields that
// ats::fit::evaluate_model() uses (and ats::fit::compensate() would) — t_ref_c, temp_range_c,
// temperature_source, bias b_k, scale_factor (k1_ref, s_k, nominal_k1_used), k2,
// delta_o, delta_p, tau_s, hysteresis.h, residual.rms_ug/max_abs_ug/sigma_ug, orders —
// and the report evaluates the model with the fit library itself.
//
// Model drawn on the report (DOMAIN.md notation, d = T − T_ref, hysteresis left out):
//
//     output_model = K1(T)·( K0(T) + a_i + K2·a_i² + δo·a_p − δp·a_o )
//     K0(T) = Σ b_k d^k,   K1(T) = K1_ref·(1 + Σ s_k d^k)          (fit::evaluate_model)
//
// The full-model residual per reading, input-referred in µg (d as above, T the model
// temperature); what firmware leaves is not computed here: it is stored with the fit
// (fit JSON "firmware_residual", through the C99 reference: firmware_residual.hpp):
//
//     full-model residual = ( output − output_full ) / K1(T) · 1e6
//     output_full = K1(T)·( K0(T) + a_i + K2·a_i² + δo·a_p − δp·a_o ) + K1_ref·(h·branch + c·rate)
//
// branch and rate are those of the fit (fit/temperature_rate.hpp over the fit's source
// temperature: the device sensor, else the case temperature; FitOptions defaults).
// The readings split into what the fit attributes to bias and to scale factor (partial
// residuals: the model part plus the full-model residual r, so the points scatter about
// the fitted curve exactly as the data do):
//
//     bias error  = ( K0(T) − b0 + h·branch + c·rate ) · 1e6 + r                 µg
//     bias curve  = ( K0(T) − b0 ) · 1e6          (the branches ± h are drawn apart)
//     SF error    = ( K1(T)/K1_ref − 1 ) · 1e6 + r / a_i                      ppm, |a_i| ≥ 0.5 g
//     SF curve    = ( K1(T)/K1_ref − 1 ) · 1e6
//
// (r/a_i: an input-referred error of r µg at a_i g is r/a_i ppm of scale factor.)
//
// T is the model temperature of the fit: the device sensor ("device_sensor"), the case
// temperature ("case"), or the case temperature through the fitted lag τ
// ("case_lagged", fit::lag_temperature over the device's samples of the run in time
// order, element in equilibrium with the case at the first sample — as the fit did).
#pragma once

#include "ats/db/error.hpp"
#include "ats/fit/fit_types.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string_view>
#include <vector>

namespace ats::reports {

/// Parse a fit document. Fails (invalid_argument, message naming the field and what was
/// expected) when a field the model needs is missing or of the wrong type: t_ref_c,
/// bias (array), scale_factor.k1_ref (or nominal_k1_used when not determined).
[[nodiscard]] db::Result<fit::FitResult> fit_result_from_json(const nlohmann::json& doc);
/// Same from text; a JSON syntax error names the byte position.
[[nodiscard]] db::Result<fit::FitResult> fit_result_from_json_text(std::string_view text);

/// Value of an estimated coefficient, 0 otherwise (how evaluate_model treats them).
double coefficient_or_zero(const fit::Coefficient& c);

/// One reading prepared for the model (units in the names).
struct ModelInput {
  double time_s = 0.0;
  double output = 0.0;                   ///< in the fit's output unit (e.g. mA)
  double input_g = 0.0;                  ///< a_i
  double pendulous_g = 0.0;              ///< a_p
  double output_axis_g = 0.0;            ///< a_o
  std::optional<double> device_temp_c;   ///< device sensor, °C
  std::optional<double> case_temp_c;     ///< fixture / case, °C
};

/// Smallest |a_i| at which a reading says something about the scale factor (SF error).
inline constexpr double kMinInputForScaleFactor_g = 0.5;

struct ModelPoint {
  double model_temp_c = 0.0;   ///< T the fit's model uses, °C (NaN when not available)
  double model_output = 0.0;   ///< output_model above (no hysteresis), output unit (NaN when T is NaN)
  double full_residual_ug = 0.0;  ///< full-model residual r, µg (NaN when T is NaN)
  double rate_c_per_min = 0.0; ///< dT/dt of the fit's source temperature, °C/min
  int branch = 0;              ///< +1 heating, −1 cooling, 0 soak
  double bias_error_ug = 0.0;  ///< partial residual of the bias, µg (NaN when T is NaN)
  double bias_curve_ug = 0.0;  ///< K0(T) − b0, µg
  double sf_error_ppm = 0.0;   ///< partial residual of the scale factor, ppm (NaN when |a_i| < 0.5 g)
  double sf_curve_ppm = 0.0;   ///< K1(T)/K1_ref − 1, ppm
  bool clipped = false;        ///< T outside the calibrated range (clipped for the model)
};

/// The model temperature of every input (time order as given), following
/// fit.temperature_source as described above; NaN where the needed temperature is missing.
std::vector<double> model_temperatures(const fit::FitResult& fit, const std::vector<ModelInput>& inputs);

/// Model, residuals and the bias / scale-factor split for every input (same order).
std::vector<ModelPoint> evaluate_fit(const fit::FitResult& fit, const std::vector<ModelInput>& inputs);

}  // namespace ats::reports
