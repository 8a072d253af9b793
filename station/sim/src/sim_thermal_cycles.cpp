#include "ats/station/sim/sim_thermal_cycles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ats::station {

namespace {
constexpr double kMaxReach_c = 3.0;       // "reached the extreme" within 3 °C ...
constexpr double kReachFractionOfSpan = 0.15;  // ... or 15 % of the span if that is less
constexpr double kArmFractionOfReach = 1.0 / 3.0;  // "back at start" within reach/3
}  // namespace

ThermalCycleCounter::ThermalCycleCounter(double start_temp_c, double hot_c, double cold_c, double reach_c)
    : start_c_(start_temp_c), hot_c_(hot_c), cold_c_(cold_c), reach_c_(reach_c) {
  if (!(reach_c > 0.0) || !(cold_c + 2 * reach_c < start_temp_c) || !(start_temp_c < hot_c - 2 * reach_c)) {
    throw std::invalid_argument(
        "ThermalCycleCounter: need reach_c > 0 and cold_c + 2 reach_c < start_temp_c < hot_c - 2 reach_c");
  }
}

bool ThermalCycleCounter::update(double case_temp_c) {
  if (!std::isfinite(case_temp_c)) return false;
  if (case_temp_c >= hot_c_ - reach_c_) seen_hot_ = true;
  if (case_temp_c <= cold_c_ + reach_c_) seen_cold_ = true;
  const double from_start_c = std::abs(case_temp_c - start_c_);
  if (seen_hot_ && seen_cold_ && from_start_c <= kArmFractionOfReach * reach_c_) armed_ = true;
  if (armed_ && from_start_c > reach_c_) {
    // Back at the start temperature after both extremes, now leaving it: the
    // next cycle has begun.
    armed_ = false;
    seen_hot_ = case_temp_c >= hot_c_ - reach_c_;
    seen_cold_ = case_temp_c <= cold_c_ + reach_c_;
    ++cycles_;
    return true;
  }
  return false;
}

std::optional<ThermalCycleCounter> cycle_counter_for(const thermal::ProfileSpec& profile) {
  if (profile.repeat_count < 2) return std::nullopt;
  double hot_c = profile.start_temp_c, cold_c = profile.start_temp_c;
  for (const auto& s : profile.segments) {
    if (s.kind == thermal::SegmentKind::hold) continue;
    hot_c = std::max(hot_c, s.target_c);
    cold_c = std::min(cold_c, s.target_c);
  }
  const double reach_c = std::min(kMaxReach_c, kReachFractionOfSpan * (hot_c - cold_c));
  if (!(reach_c > 0.0) || !(hot_c - profile.start_temp_c > 2 * reach_c) ||
      !(profile.start_temp_c - cold_c > 2 * reach_c)) {
    return std::nullopt;
  }
  return ThermalCycleCounter(profile.start_temp_c, hot_c, cold_c, reach_c);
}

}  // namespace ats::station
