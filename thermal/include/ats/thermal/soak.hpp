// soak.hpp — "soak until stable" criterion on the device temperature.
//
// Stable means: the device-temperature rate, estimated as the least-squares
// slope over the last rate_window_s (see soak_rate.hpp), stays below
// stable_rate_c_per_min in magnitude continuously for stable_for_s:
//
//     stable at t  ⇔  |Ṫ(τ)| < X  for all control instants τ ∈ [t − Y, t]
//
// with X = SegmentSpec::stable_rate_c_per_min, Y = SegmentSpec::stable_for_s.
// The rate is undefined until the window is ~full, and an undefined rate
// counts as "not stable". Pure class, no I/O.
#pragma once

#include "ats/thermal/soak_rate.hpp"

#include <optional>

namespace ats::thermal {

class SoakDetector {
 public:
  /// stable_rate_c_per_min > 0, stable_for_s >= 0, rate_window_s > 0
  /// (std::invalid_argument otherwise: the timeline validates plans first).
  SoakDetector(double stable_rate_c_per_min, double stable_for_s, double rate_window_s);

  /// Feed one device reading; returns is_stable() afterwards. Non-finite
  /// readings restart the criterion (a NaN is never "stable").
  bool update(double t_s, double device_temp_c);
  bool is_stable() const { return stable_; }
  /// Latest rate estimate, °C/min, when defined.
  std::optional<double> rate_c_per_min() const { return rate_c_per_min_; }
  /// Seconds the rate has been continuously below the threshold (0 if not).
  double below_for_s(double t_s) const;
  /// Forget history (e.g. after a safe-state interruption).
  void reset();

 private:
  double stable_rate_c_per_min_;
  double stable_for_s_;
  SlidingRate rate_;
  std::optional<double> rate_c_per_min_;
  std::optional<double> below_since_s_;
  bool stable_ = false;
};

}  // namespace ats::thermal
