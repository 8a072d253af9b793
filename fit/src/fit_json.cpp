#include "ats/fit/fit_json.hpp"

namespace ats::fit {

namespace {
const char* status_name(TermStatus s) {
  switch (s) {
    case TermStatus::estimated: return "estimated";
    case TermStatus::undetermined: return "undetermined";
    default: return "not_modelled";
  }
}

nlohmann::json coef_json(const Coefficient& c) {
  nlohmann::json j;
  j["name"] = c.name;
  j["unit"] = c.unit;
  j["status"] = status_name(c.status);
  j["value"] = c.value ? nlohmann::json(*c.value) : nlohmann::json(nullptr);
  j["sigma"] = c.sigma ? nlohmann::json(*c.sigma) : nlohmann::json(nullptr);
  if (!c.reason.empty()) j["reason"] = c.reason;
  return j;
}
}  // namespace

nlohmann::json to_json(const FitResult& r) {
  nlohmann::json j;
  j["device_serial"] = r.device_serial;
  j["output_unit"] = r.output_unit;
  j["t_ref_c"] = r.t_ref_c;
  j["temp_range_c"] = {r.temp_min_c, r.temp_max_c};
  j["temperature_source"] = r.temperature_source;
  j["n_samples"] = r.n_samples;
  j["n_runs"] = r.n_runs;
  j["n_free_params"] = r.n_free_params;
  auto arr = [](const std::vector<Coefficient>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& c : v) a.push_back(coef_json(c));
    return a;
  };
  j["bias"] = arr(r.bias);
  j["scale_factor"] = {{"determined", r.scale_factor_determined},
                       {"k1_ref", coef_json(r.k1_ref)},
                       {"s", arr(r.sf)},
                       {"nominal_k1_used", r.nominal_k1_used ? nlohmann::json(*r.nominal_k1_used)
                                                             : nlohmann::json(nullptr)}};
  j["k2"] = coef_json(r.k2);
  j["delta_o"] = coef_json(r.delta_o);
  j["delta_p"] = coef_json(r.delta_p);
  j["tau_s"] = coef_json(r.tau_s);
  j["hysteresis"] = {{"form", "K1_ref*(h*branch + c*rate_c_per_min)"},
                     {"h", coef_json(r.hysteresis_g)},
                     {"c", coef_json(r.rate_coeff_g_per_c_per_min)}};
  nlohmann::json cands = nlohmann::json::array();
  for (const auto& c : r.order_candidates) {
    nlohmann::json cj = {{"bias_order", c.bias_order}, {"sf_order", c.sf_order}, {"n_params", c.n_params},
                         {"bic", c.bic}};
    if (r.order_method == "cv") cj["cv_rms_ug"] = c.cv_rms_ug ? nlohmann::json(*c.cv_rms_ug) : nlohmann::json(nullptr);
    cands.push_back(std::move(cj));
  }
  const char* score_kind = r.order_method == "cv" ? "cv_rms_ug" : (r.order_method == "bic" ? "bic" : "none");
  j["order"] = {{"method", r.order_method},
                {"bias_order", r.bias_order},
                {"sf_order", r.sf_order},
                {"score", r.order_score ? nlohmann::json(*r.order_score) : nlohmann::json(nullptr)},
                {"score_kind", score_kind},
                {"candidates", cands}};
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : r.residual_bins)
    bins.push_back({{"temp_lo_c", b.temp_lo_c}, {"temp_hi_c", b.temp_hi_c}, {"n", b.n},
                    {"rms_ug", b.rms_ug}, {"max_abs_ug", b.max_abs_ug}});
  j["residual"] = {{"sigma_ug", r.residual_sigma_ug},
                   {"rms_ug", r.residual_rms_ug},
                   {"max_abs_ug", r.residual_max_ug},
                   {"bins", bins}};
  j["uncertainty"] = {{"method", r.uncertainty_method},
                      {"temp_noise_c", r.temp_noise_c},
                      {"output_noise_ug", r.output_noise_ug ? nlohmann::json(*r.output_noise_ug) : nlohmann::json(nullptr)}};
  nlohmann::json und = nlohmann::json::array();
  for (const Coefficient* c : r.undetermined()) und.push_back({{"name", c->name}, {"reason", c->reason}});
  j["undetermined"] = und;
  nlohmann::json outl = nlohmann::json::array();
  for (const auto& o : r.outliers)
    outl.push_back({{"sample_index", o.sample_index}, {"run_index", o.run_index}, {"time_s", o.time_s},
                    {"residual_ug", o.residual_ug}, {"weight", o.weight}});
  j["robust"] = {{"loss", r.robust_loss}, {"scale_ug", r.robust_scale_ug}, {"outliers", outl}};
  j["solver"] = {{"iterations", r.solver_iterations}, {"converged", r.converged},
                 {"message", r.solver_message}};
  return j;
}

}  // namespace ats::fit
