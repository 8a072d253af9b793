// clip_report.cpp — significant setpoint clips and their summaries (clip_report.hpp).
#include "ats/thermal/clip_report.hpp"

#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace ats::thermal {

namespace {
std::string which(const GuardDecision& g) {
  std::string w = g.request_invalid ? "invalid request" : "";
  if (g.clipped_air) w += std::string(w.empty() ? "" : ", ") + "air limit";
  if (g.clipped_rate) w += std::string(w.empty() ? "" : ", ") + "rate limit";
  if (g.clipped_diff) w += std::string(w.empty() ? "" : ", ") + "air-device difference";
  return w;
}
}  // namespace

std::optional<ThermalEvent> ClipReport::on_setpoint(double t_s, const GuardDecision& g, double resolution_c) {
  const double change_c = g.request_invalid ? INFINITY : std::abs(g.setpoint_c - g.requested_c);
  const bool significant = g.clipped() && change_c > resolution_c;
  if (!significant) {
    const bool was = clipping_;
    clipping_ = false;
    if (was && pending_ > 0 && (!last_report_s_ || t_s - *last_report_s_ >= min_interval_s_)) return flush(t_s);
    return std::nullopt;
  }
  ++significant_;
  const bool episode_start = !clipping_;
  clipping_ = true;
  if (episode_start && (!last_report_s_ || t_s - *last_report_s_ >= min_interval_s_) && pending_ == 0) {
    last_report_s_ = t_s;
    return ThermalEvent{t_s, "limit_clip",
                        "setpoint " + (g.request_invalid ? std::string("(invalid)") : format_temp_c(g.requested_c)) +
                            " limited to " + format_temp_c(g.setpoint_c) + " (" + which(g) + ")"};
  }
  if (pending_ == 0) pending_since_s_ = t_s;
  ++pending_;
  if (std::isfinite(change_c)) pending_max_change_c_ = std::max(pending_max_change_c_, change_c);
  by_invalid_ += g.request_invalid ? 1 : 0;
  by_air_ += g.clipped_air ? 1 : 0;
  by_rate_ += g.clipped_rate ? 1 : 0;
  by_diff_ += g.clipped_diff ? 1 : 0;
  return std::nullopt;
}

std::optional<ThermalEvent> ClipReport::flush(double t_s) {
  if (pending_ == 0) return std::nullopt;
  std::string limits;
  const auto add = [&](std::uint64_t n, const char* name) {
    if (n > 0) limits += (limits.empty() ? "" : ", ") + std::string(name) + " " + std::to_string(n);
  };
  add(by_air_, "air limit");
  add(by_rate_, "rate limit");
  add(by_diff_, "air-device difference");
  add(by_invalid_, "invalid request");
  char b[96];
  std::snprintf(b, sizeof b, "largest change %.2f °C", pending_max_change_c_);
  ThermalEvent e{t_s, "limit_clip_summary",
                 std::to_string(pending_) + " more setpoint(s) limited over " +
                     format_duration_s(t_s - pending_since_s_) + " (" + b + "; " + limits + ")"};
  pending_ = 0;
  pending_max_change_c_ = 0.0;
  by_air_ = by_rate_ = by_diff_ = by_invalid_ = 0;
  last_report_s_ = t_s;
  return e;
}

}  // namespace ats::thermal
