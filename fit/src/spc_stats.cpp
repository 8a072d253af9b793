// spc_stats.cpp — capability, repeatability, group tests and the t/F distributions
// (see ats/fit/spc.hpp).
#include "ats/fit/spc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace ats::fit::spc {

Result<Capability> capability(double mean, double sigma_within, double sigma_overall,
                              const SpecLimits& spec) {
  if (!spec.lower && !spec.upper) return std::unexpected(FitError{"spec limits: neither lower nor upper given"});
  if (spec.lower && spec.upper && !(*spec.lower < *spec.upper)) {
    return std::unexpected(FitError{"spec limits: lower " + std::to_string(*spec.lower) +
                                    " must be below upper " + std::to_string(*spec.upper)});
  }
  if (!(sigma_within > 0.0) || !(sigma_overall > 0.0)) {
    return std::unexpected(FitError{"capability needs a standard deviation > 0 (constant values?)"});
  }
  auto indices = [&](double sigma, std::optional<double>& p, std::optional<double>& pk) {
    if (spec.lower && spec.upper) p = (*spec.upper - *spec.lower) / (6.0 * sigma);
    double k = std::numeric_limits<double>::infinity();
    if (spec.upper) k = std::min(k, (*spec.upper - mean) / (3.0 * sigma));
    if (spec.lower) k = std::min(k, (mean - *spec.lower) / (3.0 * sigma));
    pk = k;
  };
  Capability c;
  indices(sigma_within, c.cp, c.cpk);
  indices(sigma_overall, c.pp, c.ppk);
  return c;
}

namespace {

struct Moments {
  std::size_t n = 0;
  double mean = 0.0;
  double var = 0.0;  // sample variance (n−1), 0 for n < 2
};

// Two-pass: mean first, then Σ(x − x̄)² (no cancellation for 1.3 mA/g ± ppm).
Moments moments(std::span<const double> x) {
  Moments m;
  m.n = x.size();
  if (m.n == 0) return m;
  m.mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(m.n);
  if (m.n < 2) return m;
  double ss = 0.0;
  for (double v : x) ss += (v - m.mean) * (v - m.mean);
  m.var = ss / static_cast<double>(m.n - 1);
  return m;
}

}  // namespace

Repeatability repeatability(std::span<const double> x, std::size_t last_n) {
  Repeatability r;
  const Moments all = moments(x);
  r.n = all.n;
  r.mean = all.mean;
  r.stddev = std::sqrt(all.var);
  r.last_n = std::min(last_n, x.size());
  r.stddev_last = std::sqrt(moments(x.subspan(x.size() - r.last_n)).var);
  return r;
}

// ---------------------------------------------------------------- distributions

namespace {

// Continued fraction for I_x(a,b) (modified Lentz), valid for x < (a+1)/(a+b+2).
double beta_cf(double a, double b, double x) {
  constexpr int kMaxIter = 500;
  constexpr double kEps = 1e-15;
  constexpr double kTiny = 1e-300;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIter; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a - 1.0 + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1.0 + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

// I_x(a,b) = x^a (1−x)^b / (a·B(a,b)) · CF(a,b,x), with the symmetry
// I_x(a,b) = 1 − I_{1−x}(b,a) where the fraction converges slowly.
double incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double ln_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                          a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(ln_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_cf(a, b, x) / a;
  return 1.0 - front * beta_cf(b, a, 1.0 - x) / b;
}

// P(T ≤ t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½) for t ≥ 0, symmetric for t < 0.
double student_t_cdf(double t, double df) {
  if (!(df > 0.0) || std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  const double tail = 0.5 * incomplete_beta(0.5 * df, 0.5, df / (df + t * t));
  return t >= 0.0 ? 1.0 - tail : tail;
}

// P(F ≤ f) = I_{d1 f/(d1 f + d2)}(d1/2, d2/2).
double f_cdf(double f, double d1, double d2) {
  if (!(d1 > 0.0) || !(d2 > 0.0) || std::isnan(f)) return std::numeric_limits<double>::quiet_NaN();
  if (f <= 0.0) return 0.0;
  return incomplete_beta(0.5 * d1, 0.5 * d2, d1 * f / (d1 * f + d2));
}

namespace {
// Upper tail P(F > f) computed directly (no 1 − cdf cancellation for small p).
double f_upper(double f, double d1, double d2) {
  if (f <= 0.0) return 1.0;
  return incomplete_beta(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f));
}
}  // namespace

// ---------------------------------------------------------------- group tests

Result<GroupTest> welch_t_test(std::span<const double> a, std::span<const double> b) {
  if (a.size() < 2 || b.size() < 2) {
    return std::unexpected(FitError{"Welch t-test needs at least 2 values per group, got " +
                                    std::to_string(a.size()) + " and " + std::to_string(b.size())});
  }
  const Moments ma = moments(a), mb = moments(b);
  const double va = ma.var / static_cast<double>(ma.n), vb = mb.var / static_cast<double>(mb.n);
  if (!(va + vb > 0.0)) return std::unexpected(FitError{"Welch t-test: both groups have zero variance"});
  GroupTest g;
  g.method = "welch_t";
  g.statistic = (ma.mean - mb.mean) / std::sqrt(va + vb);
  g.df1 = (va + vb) * (va + vb) /
          (va * va / static_cast<double>(ma.n - 1) + vb * vb / static_cast<double>(mb.n - 1));
  g.df2 = 0.0;
  // two-sided p = I_{ν/(ν+t²)}(ν/2, ½)
  g.p_value = incomplete_beta(0.5 * g.df1, 0.5, g.df1 / (g.df1 + g.statistic * g.statistic));
  return g;
}

Result<GroupTest> one_way_anova(const std::vector<std::vector<double>>& groups) {
  const std::size_t k = groups.size();
  if (k < 2) return std::unexpected(FitError{"ANOVA needs at least 2 groups, got " + std::to_string(k)});
  std::size_t n_total = 0;
  double grand = 0.0;
  for (const auto& g : groups) {
    if (g.empty()) return std::unexpected(FitError{"ANOVA: a group has no values"});
    n_total += g.size();
    grand += std::accumulate(g.begin(), g.end(), 0.0);
  }
  if (n_total <= k) return std::unexpected(FitError{"ANOVA needs more values than groups"});
  grand /= static_cast<double>(n_total);
  double ss_between = 0.0, ss_within = 0.0;
  for (const auto& g : groups) {
    const Moments m = moments(g);
    ss_between += static_cast<double>(m.n) * (m.mean - grand) * (m.mean - grand);
    ss_within += m.var * static_cast<double>(m.n - 1);
  }
  const double df1 = static_cast<double>(k - 1), df2 = static_cast<double>(n_total - k);
  if (!(ss_within > 0.0)) return std::unexpected(FitError{"ANOVA: zero variance within every group"});
  GroupTest t;
  t.method = "anova";
  t.statistic = (ss_between / df1) / (ss_within / df2);
  t.df1 = df1;
  t.df2 = df2;
  t.p_value = f_upper(t.statistic, df1, df2);
  return t;
}

Result<GroupTest> welch_anova(const std::vector<std::vector<double>>& groups) {
  const std::size_t k = groups.size();
  if (k < 2) return std::unexpected(FitError{"Welch ANOVA needs at least 2 groups, got " + std::to_string(k)});
  std::vector<Moments> m;
  for (const auto& g : groups) {
    if (g.size() < 2) return std::unexpected(FitError{"Welch ANOVA needs at least 2 values per group"});
    m.push_back(moments(g));
    if (!(m.back().var > 0.0)) return std::unexpected(FitError{"Welch ANOVA: a group has zero variance"});
  }
  double w_sum = 0.0, wx = 0.0;
  std::vector<double> w(k);
  for (std::size_t i = 0; i < k; ++i) {
    w[i] = static_cast<double>(m[i].n) / m[i].var;
    w_sum += w[i];
    wx += w[i] * m[i].mean;
  }
  const double xw = wx / w_sum;
  double a = 0.0, lambda = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    a += w[i] * (m[i].mean - xw) * (m[i].mean - xw);
    const double r = 1.0 - w[i] / w_sum;
    lambda += r * r / static_cast<double>(m[i].n - 1);
  }
  const double kd = static_cast<double>(k);
  a /= kd - 1.0;
  const double b = 1.0 + 2.0 * (kd - 2.0) * lambda / (kd * kd - 1.0);
  GroupTest t;
  t.method = "welch_anova";
  t.statistic = a / b;
  t.df1 = kd - 1.0;
  t.df2 = (kd * kd - 1.0) / (3.0 * lambda);
  t.p_value = f_upper(t.statistic, t.df1, t.df2);
  return t;
}

}  // namespace ats::fit::spc
