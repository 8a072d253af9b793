#include <algorithm>
#include <cmath>
#include <map>

#include "ats/fit/thermal_fit.hpp"

namespace ats::fit {

std::vector<const Coefficient*> FitResult::undetermined() const {
  std::vector<const Coefficient*> out;
  auto add = [&](const Coefficient& c) {
    if (c.status == TermStatus::undetermined) out.push_back(&c);
  };
  for (const auto& c : bias) add(c);
  add(k1_ref);
  for (const auto& c : sf) add(c);
  for (const Coefficient* c : {&k2, &delta_o, &delta_p, &tau_s, &hysteresis_g, &rate_coeff_g_per_c_per_min})
    add(*c);
  return out;
}

namespace {
double value_or_zero(const Coefficient& c) {
  return c.status == TermStatus::estimated && c.value ? *c.value : 0.0;
}
}  // namespace

// K0(T) = Σ b_k d^k,  K1(T) = K1_ref·(1 + Σ s_k d^k),  d = clip(T) − T_ref.
ModelAtTemperature evaluate_model(const FitResult& fit, double temp_c) {
  ModelAtTemperature m;
  m.clipped = temp_c < fit.temp_min_c || temp_c > fit.temp_max_c;
  m.temp_used_c = std::clamp(temp_c, fit.temp_min_c, fit.temp_max_c);
  const double d = m.temp_used_c - fit.t_ref_c;
  double k0 = 0.0;
  for (std::size_t k = fit.bias.size(); k-- > 0;) k0 = k0 * d + value_or_zero(fit.bias[k]);
  double s = 0.0;
  for (std::size_t k = fit.sf.size(); k-- > 0;) s = (s + value_or_zero(fit.sf[k])) * d;
  const double k1_ref = fit.scale_factor_determined ? value_or_zero(fit.k1_ref)
                                                    : fit.nominal_k1_used.value_or(0.0);
  m.k0_g = k0;
  m.k1_per_g = k1_ref * (1.0 + s);
  return m;
}

// a_i ≈ output / K1(T) − K0(T)
Compensated compensate(const FitResult& fit, double output, double temp_c) {
  const ModelAtTemperature m = evaluate_model(fit, temp_c);
  Compensated c;
  c.clipped = m.clipped;
  c.accel_g = m.k1_per_g != 0.0 ? output / m.k1_per_g - m.k0_g : NAN;
  return c;
}

std::vector<RunParameters> per_run_parameters(const FitDataset& data, const FitOptions& options,
                                              int bias_order, int sf_order) {
  std::map<int, FitDataset> runs;
  for (const auto& s : data.samples) {
    auto& d = runs[s.run_index];
    d.device_serial = data.device_serial;
    d.output_unit = data.output_unit;
    d.samples.push_back(s);
  }
  const FitOptions o = with_fixed_orders(options, bias_order, sf_order);
  std::vector<RunParameters> out;
  for (const auto& [run, d] : runs) {
    RunParameters rp;
    rp.run_index = run;
    rp.start_time_s = d.samples.front().time_s;
    for (const auto& s : d.samples) rp.start_time_s = std::min(rp.start_time_s, s.time_s);
    auto fit = fit_thermal_model(d, o);
    if (fit) {
      rp.bias_g = fit.value().bias.front();
      rp.k1_ref = fit.value().k1_ref;
    } else {
      rp.bias_g = {"b0", "g", TermStatus::undetermined, {}, {}, fit.error().message};
      rp.k1_ref = {"K1_ref", data.output_unit + "/g", TermStatus::undetermined, {}, {}, fit.error().message};
    }
    out.push_back(std::move(rp));
  }
  return out;
}

}  // namespace ats::fit
