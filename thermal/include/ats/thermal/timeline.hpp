// timeline.hpp — a ProfileSpec unrolled into planned segments with nominal times.
//
// build_timeline() checks the profile against the limits and lays out every
// segment of every cycle (cycles 1..repeat_count, segments in plan order) on a
// nominal time axis that starts at 0 when the devices are at start_temp_c
// (bringing the chamber to start_temp_c first is not part of the timeline: it
// depends on where the chamber starts).
//
// Nominal duration of each segment (how ETA is estimated):
//   hold:  duration_s
//   ramp:  |target − from| / rate · 60          (the reference reaches target)
//   soak:  |target − from| / max_rate · 60      (reference step, usually 0)
//          + soak_rate_window_s                 (the rate is a slope over this
//                                                window: no soak is stable before
//                                                it is full — the "hidden" window)
//          + stable_for_s
//          + soak_settle_allowance_s            only when the devices arrive moving
//                                                (the segment before moved the
//                                                temperature: a ramp, or a soak or
//                                                the start at another temperature)
//          capped at max_duration_s
// Total = Σ nominal durations. The settle allowance is how long the devices
// take to stop moving once a ramp's reference stops (TimelineOptions; default
// measured on fixtures/rig/chamber.toml with the default cascade, see
// docs/thermal-control.md). During a run ProfileRunner re-estimates the
// remaining time from progress.
#pragma once

#include "ats/thermal/error.hpp"
#include "ats/thermal/profile_spec.hpp"

#include <string>
#include <vector>

namespace ats::thermal {

struct PlannedSegment {
  int cycle = 1;             ///< 1-based cycle number
  int index_in_cycle = 0;    ///< 0-based index into ProfileSpec::segments
  SegmentSpec spec;          ///< the plan's segment, unchanged
  double from_temp_c = 0.0;  ///< nominal device temperature at the start, °C
  double to_temp_c = 0.0;    ///< nominal device temperature at the end, °C
  double start_s = 0.0;      ///< nominal start, s from timeline start
  double end_s = 0.0;        ///< nominal end, s
  double nominal_duration_s = 0.0;
  bool duration_is_estimate = false;  ///< true for soaks (ends on the stability criterion)
};

struct Timeline {
  double start_temp_c = 20.0;
  int repeat_count = 1;
  int segments_per_cycle = 0;
  std::vector<PlannedSegment> segments;  ///< all cycles, in execution order
  double total_s = 0.0;                  ///< Σ nominal durations, s
  double soak_settle_allowance_s = 0.0;  ///< as used for the soak estimates
  double soak_rate_window_s = 0.0;       ///< as used for the soak estimates
};

struct TimelineOptions {
  /// Added to a soak that follows a temperature change, s: how long the
  /// devices take to stop moving after a 1 °C/min ramp with the default
  /// cascade on fixtures/rig/chamber.toml (docs/thermal-control.md).
  double soak_settle_allowance_s = 300.0;
  /// The window the soak's rate is fitted over, s (RunnerConfig::soak_rate_window_s).
  double soak_rate_window_s = 120.0;
};

/// Check `spec` against `limits` and unroll it. Fails (fatal) with one line
/// naming the field, e.g. "segment 2 (ramp 'up'): rate_c_per_min 5 above
/// limits max_rate_c_per_min 3". Checks: limits consistent (validate_limits),
/// repeat_count >= 1, at least one segment, start and every target inside
/// [min_dut_temp_c, max_dut_temp_c], ramp rate in (0, max_rate_c_per_min],
/// hold duration >= 0, soak stable_rate > 0, stable_for >= 0,
/// max_duration >= stable_for and > 0; all values finite.
[[nodiscard]] Result<Timeline> build_timeline(const ProfileSpec& spec, const ThermalLimits& limits,
                                              const TimelineOptions& options = {});

/// Multi-line text for `ats profile show PLAN`: one row per segment (cycle,
/// kind, label, from → to °C, rate, nominal duration, nominal start/end) and
/// a footer with the total time and how the ETA was estimated. Durations as
/// "1 h 05 min 30 s" style text.
std::string format_timeline(const Timeline& timeline);

/// "2 h 05 min", "12 min 30 s", "45 s" — the duration style used above.
std::string format_duration_s(double seconds);

/// "+20.00 °C", "-40.05 °C" — the temperature style of every thermal message.
std::string format_temp_c(double temp_c);

/// "hold" / "ramp" / "soak".
const char* segment_kind_name(SegmentKind kind);

}  // namespace ats::thermal
