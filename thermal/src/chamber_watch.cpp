// chamber_watch.cpp — loop mode and alarm watch (rules in chamber_watch.hpp).
#include "ats/thermal/chamber_watch.hpp"

#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <cstdio>

namespace ats::thermal {

namespace {
std::string hex_bits(std::uint32_t bits) {
  char b[48];
  std::snprintf(b, sizeof b, "0x%04X", bits);
  return b;
}
}  // namespace

WatchVerdict ChamberWatch::observe(const WatchInput& in) {
  WatchVerdict v;
  const double dt_s = last_t_s_ ? std::max(0.0, in.t_s - *last_t_s_) : 0.0;
  last_t_s_ = in.t_s;
  if (!in.link_ok) return v;  // nothing read: nothing concluded, nothing counted

  // Alarm word.
  if (in.alarm_bits != 0) {
    if (alarm_bits_ == 0) {
      alarm_since_s_ = in.t_s;
      v.events.push_back({in.t_s, "alarm", "chamber controller alarm word " + hex_bits(in.alarm_bits)});
    } else {
      alarm_s_ += dt_s;
    }
    v.condition = "chamber alarm word " + hex_bits(in.alarm_bits);
  } else if (alarm_bits_ != 0) {
    alarm_s_ += dt_s;
    v.events.push_back({in.t_s, "alarm_cleared", "chamber controller alarm word " + hex_bits(alarm_bits_) +
                                                     " cleared after " + format_duration_s(in.t_s - alarm_since_s_)});
  }
  alarm_bits_ = in.alarm_bits;

  // Loop mode.
  if (in.loop_expected && !in.running) {
    if (!loop_lost_) {
      loop_lost_ = true;
      lost_since_s_ = in.t_s;
      restore_tried_ = false;
      restore_error_.clear();
      std::string msg = "controller loop not running (mode " + in.mode + ") while the run expects it";
      if (in.may_restore) {
        msg += "; restoring it once";
        v.restore = true;
        restore_tried_ = true;
      } else {
        msg += "; the register map does not allow a remote restore (run.remote_restore = false)";
        if (v.condition.empty()) v.condition = "controller loop not running (mode " + in.mode + "), no remote restore";
      }
      v.events.push_back({in.t_s, "mode_lost", msg});
    } else {
      loop_off_s_ += dt_s;
      std::string why = "controller loop not running (mode " + in.mode + ")";
      why += restore_tried_ ? (restore_error_.empty() ? " after one restore attempt"
                                                      : " (restore attempt failed: " + restore_error_ + ")")
                            : ", no remote restore";
      if (v.condition.empty()) v.condition = why;
    }
  } else if (loop_lost_) {
    loop_off_s_ += dt_s;
    loop_lost_ = false;
    if (in.running)
      v.events.push_back({in.t_s, "mode_restored", "controller loop running again (mode " + in.mode + ") after " +
                                                       format_duration_s(in.t_s - lost_since_s_) + " not running"});
  }
  return v;
}

void ChamberWatch::restore_failed(const std::string& error) { restore_error_ = error.empty() ? "failed" : error; }

}  // namespace ats::thermal
