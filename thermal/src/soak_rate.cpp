#include "ats/thermal/soak_rate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ats::thermal {

namespace {
template <class It>
std::optional<double> fit_slope(It begin, It end) {
  std::size_t n = 0;
  double sum_t = 0.0, sum_temp = 0.0;
  for (It it = begin; it != end; ++it) {
    if (!std::isfinite(it->t_s) || !std::isfinite(it->temp_c)) return std::nullopt;
    sum_t += it->t_s;
    sum_temp += it->temp_c;
    ++n;
  }
  if (n < 2) return std::nullopt;
  const double mean_t = sum_t / static_cast<double>(n);
  const double mean_temp = sum_temp / static_cast<double>(n);
  double stt = 0.0, sty = 0.0;
  for (It it = begin; it != end; ++it) {
    const double dt = it->t_s - mean_t;
    stt += dt * dt;
    sty += dt * (it->temp_c - mean_temp);
  }
  if (!(stt > 0.0)) return std::nullopt;
  return 60.0 * sty / stt;
}
}  // namespace

std::optional<double> slope_c_per_min(const std::vector<TimedTemp>& samples) {
  return fit_slope(samples.begin(), samples.end());
}

SlidingRate::SlidingRate(double window_s) : window_s_(window_s) {
  if (!(window_s > 0.0)) throw std::invalid_argument("SlidingRate: window_s must be > 0");
}

bool SlidingRate::add(double t_s, double temp_c) {
  if (!std::isfinite(t_s) || !std::isfinite(temp_c)) return false;
  if (!samples_.empty() && t_s < samples_.back().t_s) samples_.clear();
  samples_.push_back({t_s, temp_c});
  while (!samples_.empty() && samples_.front().t_s < t_s - window_s_) samples_.pop_front();
  return true;
}

std::optional<double> SlidingRate::rate_c_per_min(double min_fill) const {
  if (samples_.size() < 2) return std::nullopt;
  if (samples_.back().t_s - samples_.front().t_s < min_fill * window_s_) return std::nullopt;
  return fit_slope(samples_.begin(), samples_.end());
}

std::optional<RateUniformity> rate_uniformity(const std::vector<TimedTemp>& trace, double nominal_c_per_min,
                                              double from_s, double to_s, double window_s, double stride_s) {
  if (!(window_s > 0.0) || !(stride_s > 0.0) || nominal_c_per_min == 0.0) return std::nullopt;
  RateUniformity out;
  out.min_rate_c_per_min = INFINITY;
  out.max_rate_c_per_min = -INFINITY;
  for (double start_s = from_s; start_s + window_s <= to_s + 1e-9; start_s += stride_s) {
    const auto lo = std::lower_bound(trace.begin(), trace.end(), start_s,
                                     [](const TimedTemp& s, double t) { return s.t_s < t; });
    const auto hi = std::upper_bound(trace.begin(), trace.end(), start_s + window_s,
                                     [](double t, const TimedTemp& s) { return t < s.t_s; });
    const auto slope = fit_slope(lo, hi);
    if (!slope) continue;
    out.max_error_fraction = std::max(out.max_error_fraction, std::abs(*slope / nominal_c_per_min - 1.0));
    out.min_rate_c_per_min = std::min(out.min_rate_c_per_min, *slope);
    out.max_rate_c_per_min = std::max(out.max_rate_c_per_min, *slope);
    ++out.windows;
  }
  if (out.windows == 0) return std::nullopt;
  return out;
}

}  // namespace ats::thermal
