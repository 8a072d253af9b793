// temperature_rate.cpp — central-difference rate and thermal branch (see temperature_rate.hpp).
#include "ats/fit/temperature_rate.hpp"

#include <stdexcept>

namespace ats::fit {

std::vector<double> central_rate_c_per_min(const std::vector<double>& time_s, const std::vector<double>& temp_c,
                                           double window_s) {
  if (time_s.size() != temp_c.size())
    throw std::invalid_argument("central_rate_c_per_min: time and temperature sizes differ");
  constexpr double kSecondsPerMinute = 60.0;
  const std::size_t n = time_s.size();
  std::vector<double> rate(n, 0.0);
  for (std::size_t i = 0, lo = 0, hi = 0; i < n; ++i) {
    while (time_s[lo] < time_s[i] - window_s) ++lo;
    if (hi < i) hi = i;
    while (hi + 1 < n && time_s[hi + 1] <= time_s[i] + window_s) ++hi;
    const double dt = time_s[hi] - time_s[lo];
    rate[i] = dt > 0.0 ? (temp_c[hi] - temp_c[lo]) / dt * kSecondsPerMinute : 0.0;
  }
  return rate;
}

int thermal_branch(double rate_c_per_min, double deadband_c_per_min) {
  return rate_c_per_min > deadband_c_per_min ? 1 : (rate_c_per_min < -deadband_c_per_min ? -1 : 0);
}

}  // namespace ats::fit
