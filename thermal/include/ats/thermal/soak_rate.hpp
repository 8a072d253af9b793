// soak_rate.hpp — temperature-rate estimation shared by soak detection and by
// ramp-uniformity checks.
//
// Rate = least-squares slope of temperature against time over a window:
//
//     slope = Σ (t_i − t̄)(T_i − T̄) / Σ (t_i − t̄)²      [°C/s], × 60 → °C/min
//
// A straight-line fit uses every sample, so white sensor noise σ gives a
// slope noise of about σ·√(12 / N) / window — far less than a two-point
// difference. Pure functions, no I/O.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

namespace ats::thermal {

struct TimedTemp {
  double t_s = 0.0;
  double temp_c = 0.0;
};

/// Least-squares slope in °C/min of samples (any order). nullopt when fewer
/// than 2 samples or all at the same time, or when a value is not finite.
std::optional<double> slope_c_per_min(const std::vector<TimedTemp>& samples);

/// Sliding-window rate estimator: keeps the samples of the last window_s
/// seconds and fits their slope.
class SlidingRate {
 public:
  /// window_s > 0 (programmer error otherwise: std::invalid_argument).
  explicit SlidingRate(double window_s);
  /// Add a sample; non-finite values are ignored (return false). Samples
  /// older than t_s − window_s are dropped. Time must not go backwards
  /// (an earlier t_s clears the window).
  bool add(double t_s, double temp_c);
  /// Slope over the window, °C/min; nullopt until the window spans at least
  /// `min_fill` (0..1) of window_s.
  std::optional<double> rate_c_per_min(double min_fill = 0.9) const;
  void clear() { samples_.clear(); }
  double window_s() const { return window_s_; }

 private:
  double window_s_;
  std::deque<TimedTemp> samples_;
};

/// Ramp-uniformity figure used by the tests and the bench:
/// for every window [t, t + window_s] lying inside [from_s, to_s] (window
/// starts every `stride_s`), the least-squares slope of `trace` over that
/// window is compared with the nominal rate; returns
///     max |slope / nominal − 1|      (a fraction; 0.03 = 3 %)
/// and the number of windows evaluated. nullopt when no window fits.
struct RateUniformity {
  double max_error_fraction = 0.0;
  double min_rate_c_per_min = 0.0;
  double max_rate_c_per_min = 0.0;
  std::size_t windows = 0;
};
std::optional<RateUniformity> rate_uniformity(const std::vector<TimedTemp>& trace, double nominal_c_per_min,
                                              double from_s, double to_s, double window_s, double stride_s);

}  // namespace ats::thermal
