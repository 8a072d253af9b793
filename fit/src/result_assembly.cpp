#include "result_assembly.hpp"
#include "ats/fit/units.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace ats::fit::detail {

namespace {
}

void assemble_result(const AssemblyInput& in, FitResult& out) {
  const Prepared& p = in.p;
  const SolveOutcome& so = in.solve;
  const ParamVector& th = so.theta;
  out.device_serial = in.data.device_serial;
  out.output_unit = in.data.output_unit;
  out.t_ref_c = p.t_ref_c;
  out.n_samples = static_cast<int>(p.size());
  out.n_runs = static_cast<int>(p.runs.size());
  out.n_free_params = static_cast<int>(so.free_ids.size());
  out.temperature_source = p.device_sensor ? "device_sensor" : (in.tau_s > 0.0 ? "case_lagged" : "case");
  out.temp_min_c = *std::min_element(p.temp_c.begin(), p.temp_c.end());
  out.temp_max_c = *std::max_element(p.temp_c.begin(), p.temp_c.end());

  const double dof = std::max(1.0, static_cast<double>(p.size()) - static_cast<double>(so.free_ids.size()));
  const double s2 = so.weighted_ssr / dof;  // residual variance, scaled units²
  out.residual_sigma_ug = std::sqrt(s2) * kUgPerG;
  out.temp_noise_c = in.covariance.temp_noise_c;
  out.uncertainty_method = in.covariance.temp_noise_c > 0.0 ? "errors_in_variables" : "residual_variance";
  if (in.covariance.ok) out.output_noise_ug = in.covariance.output_sigma * kUgPerG;
  std::map<int, int> col;
  for (std::size_t j = 0; j < so.free_ids.size(); ++j) col[so.free_ids[j]] = static_cast<int>(j);

  // physical = scaled × factor
  auto factor = [&](int id) {
    if (id >= b_id(0) && id <= b_id(kMaxOrder)) return std::pow(p.t_scale_c, -(id - b_id(0)));
    if (id >= s_id(1) && id <= s_id(kMaxOrder)) return std::pow(p.t_scale_c, -(id - s_id(1) + 1));
    if (id == kK1) return p.k1_scale;
    return 1.0;
  };
  const std::string ou = in.data.output_unit;
  auto coef = [&](int id, const std::string& unit) {
    Coefficient c;
    c.name = param_name(id);
    c.unit = unit;
    c.status = in.status[id];
    c.reason = in.why[id];
    if (c.status == TermStatus::estimated) {
      c.value = th[id] * factor(id);
      const auto it = col.find(id);
      if (it != col.end() && in.covariance.ok) {
        c.sigma = std::sqrt(std::max(0.0, in.covariance.c(it->second, it->second))) * std::abs(factor(id));
      } else {
        c.reason = "covariance not available: " + so.message;
      }
    }
    return c;
  };
  auto power_unit = [](const std::string& base, int k) {
    if (k == 0) return base;
    return base + (base.empty() ? "1/degC" : "/degC") + (k > 1 ? "^" + std::to_string(k) : "");
  };
  out.bias.clear();
  for (int k = 0; k <= out.bias_order; ++k) out.bias.push_back(coef(b_id(k), power_unit("g", k)));
  out.k1_ref = coef(kK1, ou + "/g");
  out.sf.clear();
  if (in.checks.sf)
    for (int k = 1; k <= out.sf_order; ++k) out.sf.push_back(coef(s_id(k), power_unit("", k)));
  out.scale_factor_determined = out.k1_ref.status == TermStatus::estimated;
  if (!out.scale_factor_determined) out.nominal_k1_used = p.k1_scale;
  out.k2 = coef(kK2, "g/g^2");
  out.delta_o = coef(kDeltaO, "rad");
  out.delta_p = coef(kDeltaP, "rad");
  out.hysteresis_g = coef(kH, "g");
  out.rate_coeff_g_per_c_per_min = coef(kC, "g/(degC/min)");
  out.tau_s = coef(kTau, "s");
  if (in.status[kTau] == TermStatus::not_modelled && in.tau_s > 0.0) out.tau_s.value = in.tau_s;

  // Compensation residual, input-referred: (y − model)/(K1·S(u)), µg.
  const double w = in.opt.temp_bin_width_c > 0.0 ? in.opt.temp_bin_width_c : 10.0;
  const double lo0 = std::floor(out.temp_min_c / w) * w;
  const int nbins = std::max(1, static_cast<int>(std::floor((out.temp_max_c - lo0) / w)) + 1);
  std::vector<double> ss(nbins, 0.0), mx(nbins, 0.0);
  std::vector<int> cnt(nbins, 0);
  double ss_all = 0.0, max_all = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    double s = 1.0;
    const double m = model_scaled(p, i, th, p.temp_c[i], &s);
    const double r_ug = (p.y[i] - m) / (th[kK1] * s) * kUgPerG;
    ss_all += r_ug * r_ug;
    max_all = std::max(max_all, std::abs(r_ug));
    const int b = std::clamp(static_cast<int>(std::floor((p.temp_c[i] - lo0) / w)), 0, nbins - 1);
    ss[b] += r_ug * r_ug;
    mx[b] = std::max(mx[b], std::abs(r_ug));
    ++cnt[b];
    if (!so.weights.empty() && so.weights[i] < in.opt.outlier_weight_below)
      out.outliers.push_back({p.src_index[i], p.run[i], p.time_s[i], r_ug, so.weights[i]});
  }
  out.residual_rms_ug = std::sqrt(ss_all / static_cast<double>(p.size()));
  out.residual_max_ug = max_all;
  out.residual_bins.clear();
  for (int b = 0; b < nbins; ++b) {
    if (cnt[b] == 0) continue;
    out.residual_bins.push_back({lo0 + b * w, lo0 + (b + 1) * w, cnt[b], std::sqrt(ss[b] / cnt[b]), mx[b]});
  }
  out.robust_loss = in.opt.robust_loss == RobustLoss::huber    ? "huber"
                    : in.opt.robust_loss == RobustLoss::cauchy ? "cauchy"
                                                              : "none";
  out.robust_scale_ug = in.opt.robust_loss == RobustLoss::none ? 0.0 : in.opt.robust_scale_ug;
  out.solver_iterations = so.iterations;
  out.converged = so.converged;
  out.solver_message = so.message;
}

}  // namespace ats::fit::detail
