#include "ats/fit/stability.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ats::fit {

namespace {
double sample_std(const double* v, std::size_t n, double* mean_out) {
  if (n == 0) return 0.0;
  const double mean = std::accumulate(v, v + n, 0.0) / static_cast<double>(n);
  if (mean_out) *mean_out = mean;
  if (n < 2) return 0.0;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (v[i] - mean) * (v[i] - mean);
  return std::sqrt(ss / static_cast<double>(n - 1));
}
}  // namespace

RunToRun run_to_run(const std::vector<double>& values, const std::vector<double>& sigmas) {
  RunToRun out;
  out.n = static_cast<int>(values.size());
  out.std_dev = sample_std(values.data(), values.size(), &out.mean);
  if (!sigmas.empty() && sigmas.size() == values.size())
    out.mean_sigma = std::accumulate(sigmas.begin(), sigmas.end(), 0.0) /
                     static_cast<double>(sigmas.size());
  return out;
}

// value = intercept + slope·x; slope = Sxy/Sxx, σ_slope = s/√Sxx, s² = SSR/(n−2).
Drift drift(const std::vector<double>& x, const std::vector<double>& values) {
  Drift out;
  const std::size_t n = x.size();
  if (n != values.size() || n < 3) return out;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  const double my = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (values[i] - my);
  }
  if (!(sxx > 0.0)) return out;
  out.valid = true;
  out.slope = sxy / sxx;
  out.intercept = my - out.slope * mx;
  double ssr = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = values[i] - out.intercept - out.slope * x[i];
    ssr += r * r;
  }
  out.slope_sigma = std::sqrt(ssr / static_cast<double>(n - 2) / sxx);
  return out;
}

TrainingSettled training_settled(const std::vector<double>& values, int last_n, double limit) {
  TrainingSettled out;
  out.limit = limit;
  const std::size_t need = static_cast<std::size_t>(std::max(last_n, 2));
  if (values.size() < need) return out;
  out.n_used = static_cast<int>(need);
  out.spread = sample_std(values.data() + (values.size() - need), need, nullptr);
  out.settled = out.spread <= limit;
  return out;
}

}  // namespace ats::fit
