// fit_job_stability.cpp — per-run parameters and stability figures of the fit job.
#include "fit_job_stability.hpp"

#include "ats/fit/allan.hpp"
#include "ats/fit/lag.hpp"
#include "ats/fit/stability.hpp"
#include "ats/fit/temperature_rate.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "ats/station/jobs/fit_job.hpp"
#include "ats/fit/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace ats::station::detail {

namespace {
using fit::kUgPerG;
constexpr double kSecondsPerDay = 86400.0;
// Sample times closer than this are one time (the readings of all positions of one sample).
constexpr double kSameTimeS = 1e-6;

bool is_estimated(const fit::Coefficient& c) { return c.status == fit::TermStatus::estimated && c.value.has_value(); }
}  // namespace

SoakInstability soak_bias_instability(const fit::FitResult& fit, const std::vector<fit::FitSample>& run_samples,
                                      const fit::FitOptions& opt, int min_points) {
  SoakInstability out;
  std::vector<fit::FitSample> s = run_samples;
  std::stable_sort(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
  // Group readings by sample time.
  std::vector<double> t, case_c, dut_c;
  std::vector<std::pair<std::size_t, std::size_t>> group;
  bool all_dut = !s.empty();
  for (std::size_t i = 0; i < s.size(); ++i) {
    all_dut = all_dut && s[i].device_temp_c.has_value();
    if (t.empty() || s[i].time_s - t.back() > kSameTimeS) {
      t.push_back(s[i].time_s);
      case_c.push_back(s[i].case_temp_c);
      dut_c.push_back(s[i].device_temp_c.value_or(NAN));
      group.push_back({i, i});
    }
    group.back().second = i + 1;
  }
  if (static_cast<int>(t.size()) < min_points) {
    out.reason = "run has " + std::to_string(t.size()) + " sample times, a soak needs " + std::to_string(min_points);
    return out;
  }
  // Model temperature: device sensor, else the case through the fitted lag.
  std::vector<double> temp = dut_c;
  if (!all_dut) {
    const double tau = fit.tau_s.value.value_or(0.0);
    temp = fit::lag_temperature(t, case_c, tau).temp_c;
  }
  // Rate by central difference over ±rate_window_s; soak = |rate| ≤ deadband.
  const std::size_t n = t.size();
  const std::vector<double> rate = fit::central_rate_c_per_min(t, temp, opt.rate_window_s);
  std::vector<bool> soak(n, false);
  for (std::size_t i = 0; i < n; ++i) soak[i] = fit::thermal_branch(rate[i], opt.rate_deadband_c_per_min) == 0;
  std::size_t best_b = 0, best_e = 0;
  for (std::size_t i = 0; i < n;) {
    if (!soak[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && soak[j]) ++j;
    if (j - i > best_e - best_b) best_b = i, best_e = j;
    i = j;
  }
  const int points = static_cast<int>(best_e - best_b);
  if (points < min_points) {
    out.reason = "longest soak has " + std::to_string(points) + " sample times, need " + std::to_string(min_points);
    return out;
  }
  // e(t) = mean over readings of output/K1(T) − K0(T) − a_i, g.
  std::vector<double> e;
  for (std::size_t k = best_b; k < best_e; ++k) {
    double sum = 0.0;
    for (std::size_t i = group[k].first; i < group[k].second; ++i)
      sum += fit::compensate(fit, s[i].output, temp[k]).accel_g - s[i].input_g;
    e.push_back(sum / static_cast<double>(group[k].second - group[k].first));
  }
  const double interval_s = (t[best_e - 1] - t[best_b]) / static_cast<double>(points - 1);
  const auto bi = fit::bias_instability(fit::allan_deviation(e, interval_s));
  if (!bi.valid || !std::isfinite(bi.value)) {
    out.reason = "Allan deviation could not be computed";
    return out;
  }
  out.valid = true;
  out.value_ug = bi.value * kUgPerG;
  out.tau_at_min_s = bi.tau_at_min_s;
  out.points = points;
  out.soak_begin_s = t[best_b];
  out.soak_end_s = t[best_e - 1];
  // Relative σ of an ADEV estimate with K clusters of size m: ≈ 1/√(2(K − 1)).
  const double m = std::max(1.0, std::round(bi.tau_at_min_s / interval_s));
  const double clusters = std::floor(points / m);
  if (clusters > 1.0) out.sigma_ug = out.value_ug / std::sqrt(2.0 * (clusters - 1.0));
  return out;
}

std::vector<db::RunParameter> run_parameters_from(const fit::FitResult& f, db::RowId run_id, db::RowId device_id,
                                                  const SoakInstability& soak) {
  std::vector<db::RunParameter> out;
  auto add = [&](const std::string& name, const fit::Coefficient& c) {
    if (!is_estimated(c)) return;  // undetermined / not modelled terms are never stored as numbers
    out.push_back({run_id, device_id, name, *c.value, c.sigma, c.unit, std::nullopt});
  };
  if (!f.bias.empty()) add("bias_tref_g", f.bias[0]);
  for (std::size_t k = 1; k < f.bias.size(); ++k) add(bias_parameter_name(static_cast<int>(k)), f.bias[k]);
  if (f.scale_factor_determined) {
    add("sf_tref", f.k1_ref);
    for (std::size_t k = 0; k < f.sf.size(); ++k) add(sf_parameter_name(static_cast<int>(k + 1)), f.sf[k]);
  }
  add("tau_s", f.tau_s);
  add("hysteresis_g", f.hysteresis_g);
  out.push_back({run_id, device_id, "residual_rms_ug", f.residual_rms_ug, std::nullopt, "ug", std::nullopt});
  if (soak.valid)
    out.push_back({run_id, device_id, "bias_instability_ug", soak.value_ug, soak.sigma_ug, "ug", std::nullopt});
  return out;
}

nlohmann::json across_runs_json(const std::vector<RunPoint>& points, int last_n, double settle_limit,
                                const std::string& unit) {
  std::vector<double> v, sig, x_run, x_day;
  nlohmann::json values = nlohmann::json::array();
  for (const auto& p : points) {
    v.push_back(p.value);
    sig.push_back(p.sigma);
    x_run.push_back(p.run_index);
    x_day.push_back(p.days);
    values.push_back({{"run_index", p.run_index}, {"value", p.value}, {"sigma", p.sigma}});
  }
  const auto rr = fit::run_to_run(v, sig);
  auto drift_json = [](const fit::Drift& d) {
    if (!d.valid) return nlohmann::json{{"valid", false}, {"reason", "needs at least 3 runs at distinct x"}};
    return nlohmann::json{{"valid", true}, {"slope", d.slope}, {"slope_sigma", d.slope_sigma}};
  };
  const auto ts = fit::training_settled(v, last_n, settle_limit);
  return {{"unit", unit},
          {"values", values},
          {"run_to_run", {{"n", rr.n}, {"mean", rr.mean}, {"std_dev", rr.std_dev}, {"mean_sigma", rr.mean_sigma}}},
          {"drift_per_run", drift_json(fit::drift(x_run, v))},
          {"drift_per_day", drift_json(fit::drift(x_day, v))},
          {"training", {{"settled", ts.settled}, {"last_n", last_n}, {"n_used", ts.n_used},
                        {"spread", ts.spread}, {"limit", ts.limit}}}};
}

double days_between(const std::string& a_utc, const std::string& b_utc) {
  auto parse = [](const std::string& s, double* out) {
    std::tm tm{};
    double sec = 0.0;
    if (std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%lf", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                    &tm.tm_min, &sec) != 6)
      return false;
    tm.tm_year -= 1900;
    tm.tm_mon -= 1;
    tm.tm_sec = 0;
    *out = static_cast<double>(timegm(&tm)) + sec;
    return true;
  };
  double a = 0.0, b = 0.0;
  if (!parse(a_utc, &a) || !parse(b_utc, &b)) return 0.0;
  return (b - a) / kSecondsPerDay;
}

}  // namespace ats::station::detail
