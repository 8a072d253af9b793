#include "ats/fit/allan.hpp"

#include <algorithm>
#include <cmath>

namespace ats::fit {

namespace {
// IEEE Std 952: for flicker noise the ADEV floor is 0.664 × the bias instability coefficient.
constexpr double kFlickerFloorFactor = 0.664;
}  // namespace

AllanDeviation allan_deviation(const std::vector<double>& values, double interval_s) {
  AllanDeviation out;
  const std::size_t n = values.size();
  if (n < 3 || !(interval_s > 0.0)) return out;
  // Phase (integrated value) x_j = τ0·Σ_{k<j} y_k, j = 0..n.
  std::vector<double> x(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) x[k + 1] = x[k] + values[k] * interval_s;
  for (std::size_t m = 1; 2 * m < n + 1; m *= 2) {
    const double tau = static_cast<double>(m) * interval_s;
    const std::size_t terms = n + 1 - 2 * m;  // j = 0..n−2m
    double sum = 0.0;
    for (std::size_t j = 0; j < terms; ++j) {
      const double d = x[j + 2 * m] - 2.0 * x[j + m] + x[j];
      sum += d * d;
    }
    out.tau_s.push_back(tau);
    out.adev.push_back(std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(terms))));
  }
  return out;
}

BiasInstability bias_instability(const AllanDeviation& adev) {
  BiasInstability out;
  if (adev.adev.empty()) return out;
  const auto it = std::min_element(adev.adev.begin(), adev.adev.end());
  const auto i = static_cast<std::size_t>(it - adev.adev.begin());
  out.valid = true;
  out.min_adev = *it;
  out.tau_at_min_s = adev.tau_s[i];
  out.value = *it / kFlickerFloorFactor;
  return out;
}

std::vector<IndexRange> soak_segments(const std::vector<double>& time_s,
                                      const std::vector<double>& temp_c,
                                      double max_rate_c_per_min, double min_duration_s) {
  std::vector<IndexRange> out;
  const std::size_t n = time_s.size();
  if (n != temp_c.size() || n < 2) return out;
  auto flat = [&](std::size_t i) {  // step i−1 → i within the rate limit
    const double h = time_s[i] - time_s[i - 1];
    if (!(h > 0.0)) return false;
    return std::abs(temp_c[i] - temp_c[i - 1]) / h * 60.0 <= max_rate_c_per_min;
  };
  std::size_t begin = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    if (i == n || !flat(i)) {
      const std::size_t end = i;  // samples [begin, end) are connected by flat steps
      if (end > begin + 1 && time_s[end - 1] - time_s[begin] >= min_duration_s)
        out.push_back({begin, end});
      begin = i;
    }
  }
  return out;
}

}  // namespace ats::fit
