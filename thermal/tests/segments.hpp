// segments.hpp — one-line profile segments for the thermal tests and benches
// (hold, ramp, soak as profile_spec.hpp defines them).
#pragma once

#include "ats/thermal/profile_spec.hpp"

#include <string>
#include <utility>

namespace ats::thermal::testing {

/// Keep the current target for `duration_s`.
inline SegmentSpec hold(double duration_s) {
  SegmentSpec s;
  s.kind = SegmentKind::hold;
  s.duration_s = duration_s;
  return s;
}

/// Move the devices to `target_c` at `rate_c_per_min`.
inline SegmentSpec ramp(double target_c, double rate_c_per_min, std::string label = {}) {
  SegmentSpec s;
  s.kind = SegmentKind::ramp;
  s.target_c = target_c;
  s.rate_c_per_min = rate_c_per_min;
  s.label = std::move(label);
  return s;
}

/// Keep `target_c` until |dT/dt| < 0.05 °C/min for `stable_for_s`, at most `max_duration_s`.
inline SegmentSpec soak(double target_c, double stable_for_s, double max_duration_s) {
  SegmentSpec s;
  s.kind = SegmentKind::soak;
  s.target_c = target_c;
  s.stable_rate_c_per_min = 0.05;
  s.stable_for_s = stable_for_s;
  s.max_duration_s = max_duration_s;
  return s;
}

}  // namespace ats::thermal::testing
