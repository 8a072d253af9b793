// target_trace.hpp — the plan's target for the device temperature, sample by sample,
// as the live chart draws it next to air, setpoint and device temperature.
//
// The run stores where it was (cycle and segment of every sample, state changes as
// events) but not the controller's reference itself, so it is rebuilt with the law of
// thermal::ProfileRunner (profile_runner.hpp): the reference r moves towards the
// target of the current segment at that segment's rate and stops there,
//
//     r_k = r_{k−1} + clamp(target_k − r_{k−1}, −rate_k·Δt/60, +rate_k·Δt/60),   Δt = t_k − t_{k−1}
//
//   preconditioning  target = profile start_temp_c, rate = limits.max_rate_c_per_min
//   ramp             target = segment target_c,    rate = rate_c_per_min
//   soak             target = segment target_c,    rate = limits.max_rate_c_per_min
//   hold             r stays where it is
//   paused / suspended / any other state: r stays (the profile clock is frozen).
// r starts at the device temperature of the first sample (where preconditioning
// starts the reference). After a suspension the runner restarts a ramp from the
// device temperature; the trace does not (it shows where the plan wanted to be).
#pragma once

#include "ats/thermal/timeline.hpp"

#include <optional>
#include <string_view>

namespace ats::station::serve {

class TargetTrace {
 public:
  TargetTrace(thermal::Timeline timeline, double max_rate_c_per_min);

  /// The target at sample time `time_s` (s since run start, non-decreasing), in run
  /// state `state` ("preconditioning", "running", …), at 0-based `cycle` and
  /// `segment` as stored with the samples, with the device temperature `device_c`
  /// (used only to start the trace). nullopt until a device temperature was seen.
  std::optional<double> next(double time_s, std::string_view state, int cycle, int segment,
                             std::optional<double> device_c);

 private:
  thermal::Timeline timeline_;
  double max_rate_c_per_min_;
  std::optional<double> r_c_;
  double last_time_s_ = 0.0;
};

}  // namespace ats::station::serve
