#include "ats/station/serve/target_trace.hpp"

#include <algorithm>

namespace ats::station::serve {

TargetTrace::TargetTrace(thermal::Timeline timeline, double max_rate_c_per_min)
    : timeline_(std::move(timeline)), max_rate_c_per_min_(max_rate_c_per_min) {}

std::optional<double> TargetTrace::next(double time_s, std::string_view state, int cycle, int segment,
                                        std::optional<double> device_c) {
  if (!r_c_) {
    if (!device_c) return std::nullopt;
    r_c_ = *device_c;
    last_time_s_ = time_s;
    return r_c_;
  }
  const double dt_s = std::max(0.0, time_s - last_time_s_);
  last_time_s_ = time_s;
  std::optional<double> target_c;
  double rate_c_per_min = max_rate_c_per_min_;
  if (state == "preconditioning") {
    target_c = timeline_.start_temp_c;
  } else if (state == "running") {
    const long index = static_cast<long>(cycle) * timeline_.segments_per_cycle + segment;
    if (index >= 0 && index < static_cast<long>(timeline_.segments.size())) {
      const thermal::SegmentSpec& spec = timeline_.segments[static_cast<std::size_t>(index)].spec;
      if (spec.kind == thermal::SegmentKind::ramp) {
        target_c = spec.target_c;
        rate_c_per_min = spec.rate_c_per_min;
      } else if (spec.kind == thermal::SegmentKind::soak) {
        target_c = spec.target_c;
      }
    }
  }
  if (target_c) {
    const double step_c = rate_c_per_min * dt_s / 60.0;
    *r_c_ += std::clamp(*target_c - *r_c_, -step_c, step_c);
  }
  return r_c_;
}

}  // namespace ats::station::serve
