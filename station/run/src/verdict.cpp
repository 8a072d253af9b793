#include "ats/station/run/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace ats::station {

namespace {

// ΔT is scaled by this before forming powers, so the normal equations of a
// degree-5 polynomial over −40..+70 °C stay well conditioned.
constexpr double kTempScale_c = 50.0;
// Relative pivot below which the normal matrix is treated as singular.
constexpr double kSingularPivot = 1e-12;
// Two a_i closer than this are the same position, g.
constexpr double kSameAxis_g = 1e-6;

/// Solve the symmetric positive system A x = b by Gaussian elimination with
/// partial pivoting; false when singular.
bool solve(std::vector<std::vector<double>> a, std::vector<double> b, std::vector<double>& x) {
  const std::size_t n = b.size();
  double scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, std::abs(a[i][i]));
  if (scale == 0.0) return false;
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    if (std::abs(a[p][c]) < kSingularPivot * scale) return false;
    std::swap(a[p], a[c]);
    std::swap(b[p], b[c]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  x.assign(n, 0.0);
  for (std::size_t i = n; i-- > 0;) {
    double s = b[i];
    for (std::size_t k = i + 1; k < n; ++k) s -= a[i][k] * x[k];
    x[i] = s / a[i][i];
  }
  return true;
}

VerdictCheck limit_check(std::string name, double value, double limit, std::string unit,
                         const char* what) {
  VerdictCheck c{std::move(name), value <= limit ? CheckStatus::pass : CheckStatus::fail, value, limit,
                 std::move(unit), ""};
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %.4g %s (limit %.4g)", what, value, c.unit.c_str(), limit);
  c.detail = buf;
  return c;
}

}  // namespace

std::string to_string(CheckStatus s) {
  switch (s) {
    case CheckStatus::pass: return "pass";
    case CheckStatus::fail: return "fail";
    case CheckStatus::not_evaluated: return "not_evaluated";
  }
  return "?";
}

std::string to_string(OverallVerdict v) {
  switch (v) {
    case OverallVerdict::pass: return "pass";
    case OverallVerdict::fail: return "fail";
    case OverallVerdict::inconclusive: return "inconclusive";
  }
  return "?";
}

VerdictOptions verdict_options_from_plan(const Plan& plan) {
  VerdictOptions o;
  o.min_dut_temp_c = plan.limits.min_dut_temp_c;
  o.max_dut_temp_c = plan.limits.max_dut_temp_c;
  o.t_ref_c = plan.fit.t_ref_c;
  o.bias_order = std::clamp(plan.fit.max_bias_order, 0, 3);
  o.sf_order = std::clamp(plan.fit.max_sf_order, 1, 2);
  o.acceptance = plan.acceptance;
  return o;
}

std::optional<LinearEstimate> estimate_linear_model(const std::vector<DeviceReading>& readings,
                                                    double t_ref_c, int bias_order, int sf_order) {
  std::vector<const DeviceReading*> valid;
  for (const auto& r : readings)
    if (r.valid && std::isfinite(r.output_ma) && std::isfinite(r.temp_c)) valid.push_back(&r);
  if (valid.empty()) return std::nullopt;
  const double a0 = valid.front()->a_i_g;
  const bool two_axes = std::any_of(valid.begin(), valid.end(),
                                    [&](const DeviceReading* r) { return std::abs(r->a_i_g - a0) > kSameAxis_g; });
  if (!two_axes) return std::nullopt;

  const int nc = bias_order + sf_order + 1;  // c_0..c_{n+m}
  const int nd = sf_order + 1;               // d_0..d_m
  const std::size_t np = static_cast<std::size_t>(nc + nd);
  if (valid.size() < 2 * np) return std::nullopt;

  auto row_of = [&](const DeviceReading& r) {
    std::vector<double> row(np);
    const double u = (r.temp_c - t_ref_c) / kTempScale_c;
    double p = 1.0;
    for (int k = 0; k < nc; ++k, p *= u) {
      row[k] = p;
      if (k < nd) row[nc + k] = r.a_i_g * p;
    }
    return row;
  };
  std::vector<std::vector<double>> ata(np, std::vector<double>(np, 0.0));
  std::vector<double> atb(np, 0.0);
  for (const DeviceReading* r : valid) {
    const auto row = row_of(*r);
    for (std::size_t i = 0; i < np; ++i) {
      atb[i] += row[i] * r->output_ma;
      for (std::size_t j = 0; j < np; ++j) ata[i][j] += row[i] * row[j];
    }
  }
  std::vector<double> x;
  if (!solve(ata, atb, x)) return std::nullopt;

  // Back to coefficients of ΔT^k (°C^-k).
  const double c0 = x[0], c1 = nc > 1 ? x[1] / kTempScale_c : 0.0;
  const double d0 = x[nc], d1 = nd > 1 ? x[nc + 1] / kTempScale_c : 0.0;
  if (!(std::abs(d0) > 0.0)) return std::nullopt;

  LinearEstimate e;
  e.k1_ref_ma_per_g = d0;
  e.sf_tc_per_c = d1 / d0;
  e.bias_g = c0 / d0;
  e.bias_tc_g_per_c = (c1 - e.bias_g * e.sf_tc_per_c * d0) / d0;

  // Residuals, rms and noise from successive differences at the same axis.
  double ss = 0.0;
  std::map<long long, std::pair<double, bool>> last_by_axis;  // axis key -> last residual
  double diff_ss = 0.0;
  std::size_t diff_n = 0;
  for (const DeviceReading* r : valid) {
    const auto row = row_of(*r);
    double pred = 0.0;
    for (std::size_t i = 0; i < np; ++i) pred += row[i] * x[i];
    const double res = r->output_ma - pred;
    ss += res * res;
    const auto key = static_cast<long long>(std::llround(r->a_i_g / kSameAxis_g));
    auto& [last, seen] = last_by_axis[key];
    if (seen) {
      diff_ss += (res - last) * (res - last);
      ++diff_n;
    }
    last = res;
    seen = true;
  }
  const double k1 = std::abs(d0);
  e.residual_ug = std::sqrt(ss / static_cast<double>(valid.size())) / k1 * 1e6;
  e.noise_ug = diff_n > 0 ? std::sqrt(diff_ss / (2.0 * static_cast<double>(diff_n))) / k1 * 1e6 : 0.0;
  return e;
}

DeviceVerdict evaluate_device(const DeviceData& data, const VerdictOptions& o) {
  DeviceVerdict v;
  v.serial = data.serial;

  std::size_t valid = 0, out_of_band = 0;
  double worst_c = 0.0;
  for (const auto& r : data.readings) {
    if (!r.valid) continue;
    ++valid;
    if (r.temp_c < o.min_dut_temp_c || r.temp_c > o.max_dut_temp_c) {
      if (out_of_band == 0 || std::abs(r.temp_c) > std::abs(worst_c)) worst_c = r.temp_c;
      ++out_of_band;
    }
  }
  {
    const double fraction =
        data.expected_readings > 0 ? static_cast<double>(valid) / static_cast<double>(data.expected_readings) : 0.0;
    // Too few readings do not show the unit is bad (a loose cable, a lost
    // link): the device cannot be judged — inconclusive, not fail.
    VerdictCheck c{"completeness", fraction >= o.min_completeness ? CheckStatus::pass : CheckStatus::not_evaluated,
                   fraction, o.min_completeness, "fraction", ""};
    c.detail = std::to_string(valid) + " of " + std::to_string(data.expected_readings) + " readings valid";
    if (c.status != CheckStatus::pass) c.detail += ": too many missing to judge the device";
    v.checks.push_back(c);
  }
  {
    VerdictCheck c{"temp_band", out_of_band == 0 ? CheckStatus::pass : CheckStatus::fail,
                   static_cast<double>(out_of_band), 0.0, "readings", ""};
    char buf[160];
    if (out_of_band == 0)
      std::snprintf(buf, sizeof buf, "all readings inside [%.1f, %.1f] °C", o.min_dut_temp_c, o.max_dut_temp_c);
    else
      std::snprintf(buf, sizeof buf, "%zu readings outside [%.1f, %.1f] °C (e.g. %.2f °C)", out_of_band,
                    o.min_dut_temp_c, o.max_dut_temp_c, worst_c);
    c.detail = buf;
    v.checks.push_back(c);
  }
  if (o.acceptance) {
    const AcceptanceLimits& a = *o.acceptance;
    v.estimate = estimate_linear_model(data.readings, o.t_ref_c, o.bias_order, o.sf_order);
    if (v.estimate) {
      const LinearEstimate& e = *v.estimate;
      v.checks.push_back(limit_check("abs_bias", std::abs(e.bias_g) * 1e3, a.max_abs_bias_mg, "mg", "|bias|"));
      v.checks.push_back(limit_check("bias_tc", std::abs(e.bias_tc_g_per_c) * 1e6, a.max_bias_tc_ug_per_c,
                                     "ug_per_c", "|bias TC|"));
      v.checks.push_back(
          limit_check("sf_tc", std::abs(e.sf_tc_per_c) * 1e6, a.max_sf_tc_ppm_per_c, "ppm_per_c", "|SF TC|"));
      v.checks.push_back(limit_check("residual", e.residual_ug, a.max_residual_ug, "ug", "rms residual"));
      v.checks.push_back(limit_check("noise", e.noise_ug, a.max_noise_ug, "ug", "noise"));
    } else {
      for (const char* name : {"abs_bias", "bias_tc", "sf_tc", "residual", "noise"})
        v.checks.push_back({name, CheckStatus::not_evaluated, 0.0, 0.0, "",
                            "needs readings at two or more input-axis angles and enough temperatures"});
    }
  }
  v.overall = overall_of(v.checks);
  return v;
}

OverallVerdict overall_of(const std::vector<VerdictCheck>& checks) {
  const bool any_fail =
      std::any_of(checks.begin(), checks.end(), [](const VerdictCheck& c) { return c.status == CheckStatus::fail; });
  const bool any_unknown = std::any_of(checks.begin(), checks.end(),
                                       [](const VerdictCheck& c) { return c.status == CheckStatus::not_evaluated; });
  return any_fail ? OverallVerdict::fail : any_unknown ? OverallVerdict::inconclusive : OverallVerdict::pass;
}

std::string format_verdict_line(const DeviceVerdict& v) {
  std::string s = v.overall == OverallVerdict::pass   ? "PASS"
                  : v.overall == OverallVerdict::fail ? "FAIL"
                                                      : "INCONCLUSIVE";
  s += "  " + v.serial;
  for (const auto& c : v.checks) {
    s += "  " + c.name + " " + to_string(c.status);
    if (c.status == CheckStatus::fail || (c.name == "training" && !c.detail.empty())) s += " (" + c.detail + ")";
  }
  return s;
}

}  // namespace ats::station
