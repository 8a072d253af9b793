// ProfileRunner: every setpoint write (guard, read-back, clip reports) and the
// exit hold the station leaves the chamber in (see profile_runner.hpp).
#include "ats/thermal/profile_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ats::thermal {

// setpoint = SetpointGuard::limit(request); held = Chamber::apply_setpoint_c(setpoint)
// (write + read back); the guard commits what the controller holds.
bool ProfileRunner::write_setpoint(double t_s, double requested_c, std::optional<double> device_c) {
  if (!guard_.last_written_c()) return false;  // what the controller holds is not known: nothing to limit from
  const GuardDecision g = guard_.limit(t_s, requested_c, device_c);
  auto held = with_retries([&] { return chamber_.apply_setpoint_c(g.setpoint_c); });
  if (held && (held.value() > limits_.max_air_temp_c || held.value() < limits_.min_air_temp_c)) {
    // The encoding rounded the setpoint past an air limit: one step inward.
    const double step_c = chamber_.setpoint_resolution_c(g.setpoint_c);
    const double inward_c = held.value() > limits_.max_air_temp_c ? g.setpoint_c - step_c : g.setpoint_c + step_c;
    held = with_retries([&] { return chamber_.apply_setpoint_c(inward_c); });
  }
  if (held) {
    guard_.commit(t_s, held.value());
    state_.air_setpoint_c = held.value();
    state_.held_setpoint_c = held.value();
    if (g.clipped()) ++state_.clipped_writes;
    ++state_.writes;
    state_.last_clipped = g.clipped();
    if (auto e = clips_.on_setpoint(t_s, g, chamber_.setpoint_resolution_c(g.setpoint_c))) emit(e->time_s, e->kind, e->message);
    state_.significant_clips = clips_.significant_clips();
    return true;
  }
  guard_.attempted(t_s, g.setpoint_c);  // the controller may hold it or not
  if (kind_of(held) == OutcomeKind::fatal) {
    if (state_.phase == RunPhase::exit_hold) {
      exit_fatal_ = true;
      emit(t_s, "exit_hold_failed", "setpoint not accepted while leaving: " + held.error().message);
    } else if (state_.phase != RunPhase::safe_state) {
      enter_safe(t_s, "fatal chamber error: " + held.error().message, true);
    } else {
      safe_resumable_ = false;
    }
  } else {
    note_link_error(t_s, held.error());
  }
  return false;
}

void ProfileRunner::begin_exit_hold(double target_c, const std::string& reason) {
  const double t_s = clock_.now_s();
  if (state_.phase == RunPhase::not_started || state_.phase == RunPhase::stopped || !guard_.last_written_c()) {
    exit_target_c_.reset();
    emit(t_s, "exit_hold", reason + ": nothing to hold (" +
                               (state_.phase == RunPhase::stopped ? std::string("chamber stopped")
                                                                  : std::string("no setpoint was written")) + ")");
    return;
  }
  const double target = std::clamp(target_c, limits_.min_air_temp_c, limits_.max_air_temp_c);
  exit_target_c_ = target;
  exit_written_ = false;
  exit_fatal_ = false;
  state_.phase = RunPhase::exit_hold;
  const double from_c = *guard_.last_written_c();
  char rate[48];
  std::snprintf(rate, sizeof rate, "%.2f °C/min", limits_.max_rate_c_per_min);
  emit(t_s, "exit_hold", reason + ": setpoint " + format_temp_c(from_c) + " → " + format_temp_c(target) + " at most at " + rate +
                             " (about " + format_duration_s(std::abs(target - from_c) / limits_.max_rate_c_per_min * 60.0) +
                             "), then held there");
}

bool ProfileRunner::exit_hold_reached() const {
  if (state_.phase != RunPhase::exit_hold || !exit_target_c_) return true;
  return exit_written_ || exit_fatal_;
}

void ProfileRunner::exit_period(double t_s, const Sample& s) {
  if (!exit_target_c_ || exit_written_ || exit_fatal_) return;
  // Written every period, even when this period's read failed: the write may
  // get through; never while the readings do not decode (see safe_period).
  if (s.air_bad) return;
  if (!write_setpoint(t_s, *exit_target_c_, s.device_c)) return;
  const double held_c = *guard_.last_written_c();
  if (std::abs(held_c - *exit_target_c_) <= chamber_.setpoint_resolution_c(*exit_target_c_)) {
    exit_written_ = true;
    flush_reports();
    emit(t_s, "exit_hold_reached", "controller holds " + format_temp_c(held_c) + "; the chamber is left there");
  }
}

void ProfileRunner::flush_reports() {
  if (auto e = clips_.flush(clock_.now_s())) emit(e->time_s, e->kind, e->message);
}

}  // namespace ats::thermal
