// spc_block.cpp — the blocked (paired) comparison of stations measured on the same devices,
// the detectable offset of a comparison, and the t quantile it needs (see ats/fit/spc.hpp).
#include "ats/fit/spc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace ats::fit::spc {

// SS_T = b Σ_j (ȳ.j − ȳ..)², SS_E = Σ_ij (y_ij − ȳi. − ȳ.j + ȳ..)², F = MS_T / MS_E.
Result<BlockAnova> block_anova(const std::vector<std::vector<double>>& y) {
  const std::size_t b = y.size();
  if (b < 2) return std::unexpected(FitError{"block comparison needs at least 2 blocks (devices), got " + std::to_string(b)});
  const std::size_t t = y.front().size();
  if (t < 2)
    return std::unexpected(FitError{"block comparison needs at least 2 treatments (stations), got " + std::to_string(t)});
  for (const auto& row : y)
    if (row.size() != t) return std::unexpected(FitError{"block comparison: every block must have every treatment"});
  std::vector<double> block_mean(b, 0.0), treat_mean(t, 0.0);
  double grand = 0.0;
  for (std::size_t i = 0; i < b; ++i)
    for (std::size_t j = 0; j < t; ++j) {
      block_mean[i] += y[i][j] / static_cast<double>(t);
      treat_mean[j] += y[i][j] / static_cast<double>(b);
      grand += y[i][j] / static_cast<double>(b * t);
    }
  double ss_t = 0.0, ss_e = 0.0;
  for (std::size_t j = 0; j < t; ++j) ss_t += static_cast<double>(b) * (treat_mean[j] - grand) * (treat_mean[j] - grand);
  for (std::size_t i = 0; i < b; ++i)
    for (std::size_t j = 0; j < t; ++j) {
      const double e = y[i][j] - block_mean[i] - treat_mean[j] + grand;
      ss_e += e * e;
    }
  const double df1 = static_cast<double>(t - 1), df2 = static_cast<double>((b - 1) * (t - 1));
  if (!(ss_e > 0.0)) return std::unexpected(FitError{"block comparison: no variation left within blocks (SS_E = 0)"});
  BlockAnova out;
  out.blocks = b;
  out.treatment_means = treat_mean;
  out.mse = ss_e / df2;
  out.test.method = "block_anova";
  out.test.statistic = (ss_t / df1) / out.mse;
  out.test.df1 = df1;
  out.test.df2 = df2;
  // upper tail P(F > f) = I_{d2/(d2 + d1 f)}(d2/2, d1/2), no 1 − cdf cancellation
  out.test.p_value = incomplete_beta(0.5 * df2, 0.5 * df1, df2 / (df2 + df1 * out.test.statistic));
  return out;
}

double student_t_quantile(double p, double df) {
  if (!(p > 0.0 && p < 1.0) || !(df > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0.5) return 0.0;
  // Bracket: the t quantile is below the Cauchy one (ν = 1) in magnitude for ν ≥ 1; widen
  // for ν < 1 until the bracket holds.
  double hi = std::fabs(std::tan(3.14159265358979323846 * (p - 0.5))) + 1.0;
  while (student_t_cdf(hi, df) < std::max(p, 1.0 - p)) hi *= 2.0;
  double lo = 0.0;
  const double target = std::max(p, 1.0 - p);
  constexpr double kTolP = 1e-12;
  constexpr int kMaxIter = 200;
  for (int k = 0; k < kMaxIter; ++k) {
    const double mid = 0.5 * (lo + hi);
    const double c = student_t_cdf(mid, df);
    if (std::fabs(c - target) <= kTolP) {
      lo = hi = mid;
      break;
    }
    (c < target ? lo : hi) = mid;
  }
  const double q = 0.5 * (lo + hi);
  return p > 0.5 ? q : -q;
}

// δ = (t_{1−α/2, ν} + t_{power, ν}) · se
double detectable_offset(double standard_error, double df, double alpha, double power) {
  if (!(standard_error > 0.0) || !(df > 0.0) || !(alpha > 0.0 && alpha < 1.0) || !(power > 0.0 && power < 1.0))
    return std::numeric_limits<double>::quiet_NaN();
  return (student_t_quantile(1.0 - alpha / 2.0, df) + student_t_quantile(power, df)) * standard_error;
}

}  // namespace ats::fit::spc
