// run_report_model.cpp — fit JSON back to a FitResult; model and residuals per reading.
#include "ats/reports/run_report_model.hpp"

#include "ats/fit/lag.hpp"
#include "ats/fit/temperature_rate.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "numbers.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace ats::reports {
namespace {

db::Error bad(const std::string& field, const std::string& expected) {
  return db::Error{db::ErrorCode::invalid_argument, "fit result_json: " + field + ": expected " + expected};
}

fit::TermStatus parse_status(const std::string& s) {
  if (s == "estimated") return fit::TermStatus::estimated;
  if (s == "undetermined") return fit::TermStatus::undetermined;
  return fit::TermStatus::not_modelled;
}

/// A coefficient object {name, unit, status, value, sigma, reason}; absent → not_modelled.
std::optional<db::Error> read_coefficient(const nlohmann::json& j, const std::string& field, fit::Coefficient& out) {
  if (j.is_null()) return std::nullopt;
  if (!j.is_object()) return bad(field, "a coefficient object");
  out.name = j.value("name", std::string{});
  out.unit = j.value("unit", std::string{});
  out.status = parse_status(j.value("status", std::string{"not_modelled"}));
  out.reason = j.value("reason", std::string{});
  if (j.contains("value") && !j["value"].is_null()) {
    if (!j["value"].is_number()) return bad(field + ".value", "a number or null");
    out.value = j["value"].get<double>();
  }
  if (j.contains("sigma") && j["sigma"].is_number()) out.sigma = j["sigma"].get<double>();
  return std::nullopt;
}

const nlohmann::json& member(const nlohmann::json& j, const char* key) {
  static const nlohmann::json null_json;
  return j.is_object() && j.contains(key) ? j[key] : null_json;
}

}  // namespace

double coefficient_or_zero(const fit::Coefficient& c) {
  return c.status == fit::TermStatus::estimated && c.value ? *c.value : 0.0;
}

db::Result<fit::FitResult> fit_result_from_json(const nlohmann::json& doc) {
  if (!doc.is_object()) return std::unexpected(bad("document", "a JSON object (docs/fit-json.md)"));
  fit::FitResult r;
  r.device_serial = doc.value("device_serial", std::string{});
  r.output_unit = doc.value("output_unit", std::string{"mA"});
  if (!member(doc, "t_ref_c").is_number()) return std::unexpected(bad("t_ref_c", "a number (°C)"));
  r.t_ref_c = doc["t_ref_c"].get<double>();
  const auto& range = member(doc, "temp_range_c");
  if (range.is_array() && range.size() == 2 && range[0].is_number() && range[1].is_number()) {
    r.temp_min_c = range[0].get<double>();
    r.temp_max_c = range[1].get<double>();
  } else {
    return std::unexpected(bad("temp_range_c", "[min, max] in °C"));
  }
  r.temperature_source = doc.value("temperature_source", std::string{"device_sensor"});
  r.n_samples = doc.value("n_samples", 0);
  r.n_runs = doc.value("n_runs", 0);
  r.n_free_params = doc.value("n_free_params", 0);

  const auto& bias = member(doc, "bias");
  if (!bias.is_array() || bias.empty()) return std::unexpected(bad("bias", "a non-empty array of coefficient objects b0..bn"));
  for (std::size_t k = 0; k < bias.size(); ++k) {
    fit::Coefficient c;
    if (auto e = read_coefficient(bias[k], "bias[" + std::to_string(k) + "]", c)) return std::unexpected(*e);
    r.bias.push_back(c);
  }
  const auto& sf = member(doc, "scale_factor");
  if (!sf.is_object()) return std::unexpected(bad("scale_factor", "an object with k1_ref and s"));
  r.scale_factor_determined = sf.value("determined", false);
  if (auto e = read_coefficient(member(sf, "k1_ref"), "scale_factor.k1_ref", r.k1_ref)) return std::unexpected(*e);
  if (member(sf, "nominal_k1_used").is_number()) r.nominal_k1_used = sf["nominal_k1_used"].get<double>();
  const auto& s = member(sf, "s");
  if (s.is_array()) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      fit::Coefficient c;
      if (auto e = read_coefficient(s[k], "scale_factor.s[" + std::to_string(k) + "]", c)) return std::unexpected(*e);
      r.sf.push_back(c);
    }
  }
  if (coefficient_or_zero(r.k1_ref) == 0.0 && !r.nominal_k1_used)
    return std::unexpected(bad("scale_factor.k1_ref", "an estimated value, or scale_factor.nominal_k1_used"));
  if (auto e = read_coefficient(member(doc, "k2"), "k2", r.k2)) return std::unexpected(*e);
  if (auto e = read_coefficient(member(doc, "delta_o"), "delta_o", r.delta_o)) return std::unexpected(*e);
  if (auto e = read_coefficient(member(doc, "delta_p"), "delta_p", r.delta_p)) return std::unexpected(*e);
  if (auto e = read_coefficient(member(doc, "tau_s"), "tau_s", r.tau_s)) return std::unexpected(*e);
  if (auto e = read_coefficient(member(member(doc, "hysteresis"), "h"), "hysteresis.h", r.hysteresis_g)) return std::unexpected(*e);
  if (auto e = read_coefficient(member(member(doc, "hysteresis"), "c"), "hysteresis.c", r.rate_coeff_g_per_c_per_min))
    return std::unexpected(*e);
  const auto& order = member(doc, "order");
  r.order_method = order.is_object() ? order.value("method", std::string{}) : "";
  r.bias_order = order.is_object() ? order.value("bias_order", 0) : 0;
  r.sf_order = order.is_object() ? order.value("sf_order", 0) : 0;
  const auto& res = member(doc, "residual");
  if (res.is_object()) {
    r.residual_rms_ug = res.value("rms_ug", 0.0);
    r.residual_max_ug = res.value("max_abs_ug", 0.0);
    r.residual_sigma_ug = res.value("sigma_ug", 0.0);
  }
  const auto& solver = member(doc, "solver");
  if (solver.is_object()) {
    r.converged = solver.value("converged", false);
    r.solver_iterations = solver.value("iterations", 0);
    r.solver_message = solver.value("message", std::string{});
  }
  return r;
}

db::Result<fit::FitResult> fit_result_from_json_text(std::string_view text) {
  try {
    return fit_result_from_json(nlohmann::json::parse(text));
  } catch (const nlohmann::json::parse_error& e) {
    return std::unexpected(db::Error{db::ErrorCode::invalid_argument,
                                     "fit result_json: not JSON at byte " + std::to_string(e.byte) + ": " + e.what()});
  } catch (const nlohmann::json::exception& e) {  // type errors inside value()
    return std::unexpected(db::Error{db::ErrorCode::invalid_argument, std::string("fit result_json: ") + e.what()});
  }
}

std::vector<double> model_temperatures(const fit::FitResult& fit, const std::vector<ModelInput>& inputs) {
  std::vector<double> t(inputs.size(), kNaN);
  if (fit.temperature_source == "device_sensor") {
    for (std::size_t i = 0; i < inputs.size(); ++i) t[i] = inputs[i].device_temp_c.value_or(kNaN);
    return t;
  }
  // Case temperature, optionally lagged; the lag runs over the readings that have it.
  std::vector<double> time_s, case_c;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (!inputs[i].case_temp_c) continue;
    time_s.push_back(inputs[i].time_s);
    case_c.push_back(*inputs[i].case_temp_c);
    where.push_back(i);
  }
  const double tau_s = fit.temperature_source == "case_lagged" && fit.tau_s.value ? *fit.tau_s.value : 0.0;
  const std::vector<double> lagged =
      tau_s > 0.0 ? fit::lag_temperature(time_s, case_c, tau_s).temp_c : case_c;
  for (std::size_t k = 0; k < where.size(); ++k) t[where[k]] = lagged[k];
  return t;
}

namespace {

/// Rate and branch of every input from the fit's source temperature (device sensor, else
/// case), over the inputs that have it; 0 / soak elsewhere.
void rates_and_branches(const fit::FitResult& fit, const std::vector<ModelInput>& inputs, std::vector<ModelPoint>& out) {
  const fit::FitOptions defaults;  // the fit JSON does not store its rate window: the fit used the defaults
  std::vector<double> time_s, temp_c;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const auto& t = fit.temperature_source == "device_sensor" ? inputs[i].device_temp_c : inputs[i].case_temp_c;
    if (!t) continue;
    time_s.push_back(inputs[i].time_s);
    temp_c.push_back(*t);
    where.push_back(i);
  }
  const std::vector<double> rate = fit::central_rate_c_per_min(time_s, temp_c, defaults.rate_window_s);
  for (std::size_t k = 0; k < where.size(); ++k) {
    out[where[k]].rate_c_per_min = rate[k];
    out[where[k]].branch = fit::thermal_branch(rate[k], defaults.rate_deadband_c_per_min);
  }
}

}  // namespace

std::vector<ModelPoint> evaluate_fit(const fit::FitResult& fit, const std::vector<ModelInput>& inputs) {
  constexpr double kMicro = 1e6;
  const std::vector<double> temps = model_temperatures(fit, inputs);
  const double k2 = coefficient_or_zero(fit.k2);
  const double d_o = coefficient_or_zero(fit.delta_o);
  const double d_p = coefficient_or_zero(fit.delta_p);
  const double h = coefficient_or_zero(fit.hysteresis_g);
  const double c = coefficient_or_zero(fit.rate_coeff_g_per_c_per_min);
  const double b0 = fit.bias.empty() ? 0.0 : coefficient_or_zero(fit.bias[0]);
  // K1_ref as evaluate_model uses it: the fitted one, or the nominal K1 when SF was not determined.
  const double k1_ref = fit.scale_factor_determined ? coefficient_or_zero(fit.k1_ref) : fit.nominal_k1_used.value_or(0.0);
  std::vector<ModelPoint> out(inputs.size());
  rates_and_branches(fit, inputs, out);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const ModelInput& in = inputs[i];
    ModelPoint& p = out[i];
    p.model_temp_c = temps[i];
    if (!std::isfinite(temps[i])) {
      p.model_output = p.full_residual_ug = p.bias_error_ug = p.bias_curve_ug = kNaN;
      p.sf_error_ppm = p.sf_curve_ppm = kNaN;
      continue;
    }
    const fit::ModelAtTemperature m = fit::evaluate_model(fit, temps[i]);
    p.clipped = m.clipped;
    const double inner = m.k0_g + in.input_g + k2 * in.input_g * in.input_g + d_o * in.pendulous_g -
                         d_p * in.output_axis_g;
    const double hyst_g = h * p.branch + c * p.rate_c_per_min;
    p.model_output = m.k1_per_g * inner;
    const double output_full = p.model_output + k1_ref * hyst_g;
    const double r_ug = (in.output - output_full) / m.k1_per_g * kMicro;
    p.full_residual_ug = r_ug;
    p.bias_curve_ug = (m.k0_g - b0) * kMicro;
    p.bias_error_ug = p.bias_curve_ug + hyst_g * kMicro + r_ug;
    p.sf_curve_ppm = (m.k1_per_g / k1_ref - 1.0) * kMicro;
    p.sf_error_ppm = std::fabs(in.input_g) >= kMinInputForScaleFactor_g ? p.sf_curve_ppm + r_ug / in.input_g : kNaN;
  }
  return out;
}

}  // namespace ats::reports
