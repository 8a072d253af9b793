#include "ats/thermal/timeline.hpp"

#include "ats/thermal/setpoint_guard.hpp"
#include "ats/input/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace ats::thermal {

namespace {

std::string num(double v) { return input::number_text("%g", v); }

std::string where(std::size_t i, const SegmentSpec& s) {
  std::string w = "segment " + std::to_string(i + 1) + " (" + segment_kind_name(s.kind);
  if (!s.label.empty()) w += " '" + s.label + "'";
  return w + ")";
}

Error bad(std::string msg) { return Error{OutcomeKind::fatal, std::move(msg)}; }

std::optional<Error> check_temp(const std::string& w, const char* field, double v, const ThermalLimits& l) {
  if (!std::isfinite(v)) return bad(w + ": " + field + " must be a finite temperature");
  if (v < l.min_dut_temp_c || v > l.max_dut_temp_c)
    return bad(w + ": " + field + " " + num(v) + " outside limits [" + num(l.min_dut_temp_c) + ", " +
               num(l.max_dut_temp_c) + "] °C (min_dut_temp_c, max_dut_temp_c)");
  return std::nullopt;
}

std::optional<Error> check_segment(std::size_t i, const SegmentSpec& s, const ThermalLimits& l) {
  const std::string w = where(i, s);
  switch (s.kind) {
    case SegmentKind::hold:
      if (!std::isfinite(s.duration_s) || s.duration_s < 0.0)
        return bad(w + ": duration_s " + num(s.duration_s) + " must be finite and >= 0");
      return std::nullopt;
    case SegmentKind::ramp:
      if (auto e = check_temp(w, "target_c", s.target_c, l)) return e;
      if (!std::isfinite(s.rate_c_per_min) || s.rate_c_per_min <= 0.0)
        return bad(w + ": rate_c_per_min " + num(s.rate_c_per_min) + " must be > 0");
      if (s.rate_c_per_min > l.max_rate_c_per_min)
        return bad(w + ": rate_c_per_min " + num(s.rate_c_per_min) + " above limits max_rate_c_per_min " +
                   num(l.max_rate_c_per_min));
      return std::nullopt;
    case SegmentKind::soak:
      if (auto e = check_temp(w, "target_c", s.target_c, l)) return e;
      if (!std::isfinite(s.stable_rate_c_per_min) || s.stable_rate_c_per_min <= 0.0)
        return bad(w + ": stable_rate_c_per_min " + num(s.stable_rate_c_per_min) + " must be > 0");
      if (!std::isfinite(s.stable_for_s) || s.stable_for_s < 0.0)
        return bad(w + ": stable_for_s " + num(s.stable_for_s) + " must be >= 0");
      if (!std::isfinite(s.max_duration_s) || s.max_duration_s <= 0.0 || s.max_duration_s < s.stable_for_s)
        return bad(w + ": max_duration_s " + num(s.max_duration_s) + " must be > 0 and >= stable_for_s " +
                   num(s.stable_for_s));
      return std::nullopt;
  }
  return bad(w + ": unknown segment kind");
}

}  // namespace

const char* segment_kind_name(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::hold: return "hold";
    case SegmentKind::ramp: return "ramp";
    case SegmentKind::soak: return "soak";
  }
  return "?";
}

Result<Timeline> build_timeline(const ProfileSpec& spec, const ThermalLimits& limits, const TimelineOptions& options) {
  if (auto st = validate_limits(limits); !st) return std::unexpected(st.error());
  if (spec.repeat_count < 1) return std::unexpected(bad("repeat_count " + std::to_string(spec.repeat_count) + " must be >= 1"));
  if (spec.segments.empty()) return std::unexpected(bad("profile has no segments (expected at least one)"));
  if (!std::isfinite(options.soak_settle_allowance_s) || options.soak_settle_allowance_s < 0.0)
    return std::unexpected(bad("soak_settle_allowance_s must be finite and >= 0"));
  if (!std::isfinite(options.soak_rate_window_s) || options.soak_rate_window_s < 0.0)
    return std::unexpected(bad("soak_rate_window_s must be finite and >= 0"));
  if (auto e = check_temp("profile", "start_temp_c", spec.start_temp_c, limits)) return std::unexpected(*e);
  for (std::size_t i = 0; i < spec.segments.size(); ++i)
    if (auto e = check_segment(i, spec.segments[i], limits)) return std::unexpected(*e);

  Timeline tl;
  tl.start_temp_c = spec.start_temp_c;
  tl.repeat_count = spec.repeat_count;
  tl.segments_per_cycle = static_cast<int>(spec.segments.size());
  tl.soak_settle_allowance_s = options.soak_settle_allowance_s;
  tl.soak_rate_window_s = options.soak_rate_window_s;
  double t_s = 0.0;
  double temp_c = spec.start_temp_c;
  bool arriving_moving = false;  // the devices reach this segment still moving (a ramp just ended)
  for (int cycle = 1; cycle <= spec.repeat_count; ++cycle) {
    for (std::size_t i = 0; i < spec.segments.size(); ++i) {
      const SegmentSpec& s = spec.segments[i];
      PlannedSegment p;
      p.cycle = cycle;
      p.index_in_cycle = static_cast<int>(i);
      p.spec = s;
      p.from_temp_c = temp_c;
      switch (s.kind) {
        case SegmentKind::hold:
          p.to_temp_c = temp_c;
          p.nominal_duration_s = s.duration_s;
          arriving_moving = arriving_moving && s.duration_s < options.soak_settle_allowance_s;
          break;
        case SegmentKind::ramp:
          p.to_temp_c = s.target_c;
          p.nominal_duration_s = std::abs(s.target_c - temp_c) / s.rate_c_per_min * 60.0;
          arriving_moving = true;
          break;
        case SegmentKind::soak: {
          p.to_temp_c = s.target_c;
          p.duration_is_estimate = true;
          const bool moving = arriving_moving || s.target_c != temp_c;
          p.nominal_duration_s =
              std::min(s.max_duration_s, std::abs(s.target_c - temp_c) / limits.max_rate_c_per_min * 60.0 +
                                             options.soak_rate_window_s + s.stable_for_s +
                                             (moving ? options.soak_settle_allowance_s : 0.0));
          arriving_moving = false;
          break;
        }
      }
      p.start_s = t_s;
      t_s += p.nominal_duration_s;
      p.end_s = t_s;
      temp_c = p.to_temp_c;
      tl.segments.push_back(std::move(p));
    }
  }
  tl.total_s = t_s;
  return tl;
}

std::string format_temp_c(double temp_c) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f °C", temp_c);
  return b;
}

std::string format_duration_s(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const long total = std::lround(std::max(0.0, seconds));
  char buf[48];
  if (total >= 3600) {  // whole minutes for long durations
    const long mins = (total + 30) / 60;
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", mins / 60, mins % 60);
  } else if (total >= 60) {
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", total / 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ld s", total);
  }
  return buf;
}

std::string format_timeline(const Timeline& tl) {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "Profile: start at %+.1f °C, %d cycle(s) x %d segment(s)\n", tl.start_temp_c,
                tl.repeat_count, tl.segments_per_cycle);
  os << line;
  // Header typed out: "°C" is two bytes, so printf widths would misalign it.
  os << "   # cycle  kind  label" << std::string(9, ' ') << "from °C" << std::string(6, ' ') << "to °C"
     << "  rate °C/min  duration       start        end\n";
  int n = 0;
  for (const PlannedSegment& p : tl.segments) {
    char rate[24] = "-";
    if (p.spec.kind == SegmentKind::ramp) std::snprintf(rate, sizeof rate, "%.2f", p.spec.rate_c_per_min);
    const std::string dur = (p.duration_is_estimate ? "~" : "") + format_duration_s(p.nominal_duration_s);
    std::string label = p.spec.label.empty() ? "-" : p.spec.label;
    if (label.size() > 12) label = label.substr(0, 11) + "~";
    std::snprintf(line, sizeof line, "%4d %5d  %-4s  %-12s %+8.1f -> %+7.1f  %11s  %-14s %-12s %s\n", ++n, p.cycle,
                  segment_kind_name(p.spec.kind), label.c_str(), p.from_temp_c, p.to_temp_c, rate, dur.c_str(),
                  format_duration_s(p.start_s).c_str(), format_duration_s(p.end_s).c_str());
    os << line;
  }
  os << "Total (nominal): " << format_duration_s(tl.total_s) << " (" << std::lround(tl.total_s) << " s)\n";
  os << "ETA: start + " << format_duration_s(tl.total_s)
     << " after the chamber reaches the start temperature. Estimate: holds and ramps exact (|dT| / rate);"
        " soaks (~) = the "
     << format_duration_s(tl.soak_rate_window_s)
     << " rate window (the soak's rate is a slope over it: no soak is stable before it is full) + stable_for_s"
        " + settle allowance "
     << format_duration_s(tl.soak_settle_allowance_s)
     << " when the devices arrive moving (after a ramp), capped at max_duration_s.\n";
  return os.str();
}

}  // namespace ats::thermal
