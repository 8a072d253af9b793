// Runner configuration and the remaining timeline of a resumed run (engine.hpp).
#include "ats/station/run/engine.hpp"

#include <algorithm>

namespace ats::station {

thermal::RunnerConfig runner_config_for(const Plan& plan) {
  thermal::RunnerConfig c;
  c.control.mode = plan.control_mode;
  c.control_period_s = plan.interval_s;  // stepped once per sample
  // The chamber link already retries (chamber.retries in the plan); the runner
  // adds no second retry loop.
  c.retries_per_call = 0;
  c.max_outage_s = plan.chamber.outage_to_safe_s;
  c.safe = plan.safe_state;
  c.resume_after_clear_s = plan.recovery.clear_for_s;
  return c;
}

thermal::Result<thermal::Timeline> remaining_timeline(const Plan& plan, int segment_index, double segment_elapsed_s,
                                                      double start_temp_c, std::vector<int>& origin) {
  auto full = thermal::build_timeline(plan.profile, plan.limits);
  if (!full) return std::unexpected(full.error());
  const auto& segs = full.value().segments;
  if (segment_index < 0 || segment_index >= static_cast<int>(segs.size()))
    return thermal::fatal("segment " + std::to_string(segment_index) + " is not in the plan's timeline (" +
                              std::to_string(segs.size()) + " segments)");
  thermal::ProfileSpec spec;
  spec.start_temp_c = std::clamp(start_temp_c, plan.limits.min_dut_temp_c, plan.limits.max_dut_temp_c);
  spec.repeat_count = 1;
  // A hold keeps the temperature it started at: bring the devices back there.
  if (segs[static_cast<std::size_t>(segment_index)].spec.kind == thermal::SegmentKind::hold)
    spec.start_temp_c = segs[static_cast<std::size_t>(segment_index)].from_temp_c;
  origin.clear();
  for (std::size_t i = static_cast<std::size_t>(segment_index); i < segs.size(); ++i) {
    thermal::SegmentSpec s = segs[i].spec;
    if (static_cast<int>(i) == segment_index && segment_elapsed_s > 0.0) {
      if (s.kind == thermal::SegmentKind::hold) s.duration_s = std::max(0.0, s.duration_s - segment_elapsed_s);
      if (s.kind == thermal::SegmentKind::soak)
        s.max_duration_s = std::max(s.stable_for_s, s.max_duration_s - segment_elapsed_s);
    }
    spec.segments.push_back(s);
    origin.push_back(static_cast<int>(i));
  }
  return thermal::build_timeline(spec, plan.limits);
}

}  // namespace ats::station
