// clip_report.hpp — which clipped setpoints are worth telling the operator.
// Pure class, no I/O (the profile runner emits what it returns).
//
// A clip is significant when the guard changed the request by more than the
// encoding's resolution (|setpoint − request| > resolution) or the request was
// invalid: "+61.17 °C limited to +61.17 °C" is not a warning. Events:
//   limit_clip          the first significant clip after at least
//                       min_interval_s without one (warning);
//   limit_clip_summary  every further significant clip is counted, and the
//                       count is reported once the clipping stops and at
//                       least min_interval_s passed since the last report
//                       (or at flush(), at the end of a run): how many
//                       setpoints, over how long, the largest change and
//                       which limits (info).
#pragma once

#include "ats/thermal/setpoint_guard.hpp"
#include "ats/thermal/thermal_event.hpp"

#include <cstdint>
#include <optional>

namespace ats::thermal {

class ClipReport {
 public:
  explicit ClipReport(double min_interval_s) : min_interval_s_(min_interval_s) {}

  /// One guarded setpoint at t_s with the encoding's resolution there, °C.
  /// Returns the event to emit, if any.
  std::optional<ThermalEvent> on_setpoint(double t_s, const GuardDecision& g, double resolution_c);
  /// The pending summary (clips not yet reported), if any; resets it.
  std::optional<ThermalEvent> flush(double t_s);

  std::uint64_t significant_clips() const { return significant_; }

 private:
  double min_interval_s_;
  std::optional<double> last_report_s_;
  bool clipping_ = false;
  // pending (not yet reported) clips
  std::uint64_t pending_ = 0;
  double pending_since_s_ = 0.0;
  double pending_max_change_c_ = 0.0;
  std::uint64_t by_air_ = 0, by_rate_ = 0, by_diff_ = 0, by_invalid_ = 0;
  std::uint64_t significant_ = 0;
};

}  // namespace ats::thermal
