// ProfileRunner: entering, holding and leaving the safe state (see profile_runner.hpp).
#include "ats/thermal/profile_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ats::thermal {

void ProfileRunner::enter_safe(double t_s, const std::string& reason, bool fatal) {
  if (state_.phase == RunPhase::safe_state || state_.phase == RunPhase::exit_hold || done()) return;
  phase_before_safe_ = state_.phase;
  state_.phase = RunPhase::safe_state;
  state_.safe_reason = reason;
  ++state_.safe_entries;
  safe_since_s_ = t_s;
  safe_resumable_ = !fatal && config_.safe.resume_when_clear;
  clear_since_s_.reset();
  const std::string action = config_.safe.action == SafeAction::go_to_safe_temp
                                 ? "going to " + format_temp_c(config_.safe.safe_temp_c)
                                 : std::string("holding the last setpoint");
  emit(t_s, "safe_state", "safe state: " + reason + "; " + action + ", chamber stop after " +
                              format_duration_s(config_.safe.safe_hold_s) +
                              (safe_resumable_ ? "; will resume when clear" : "; no automatic resume"));
}

void ProfileRunner::safe_period(double t_s, const Sample& s) {
  if (s.clear()) {
    if (!clear_since_s_) clear_since_s_ = t_s;
  } else {
    clear_since_s_.reset();
  }
  if (safe_resumable_ && clear_since_s_ && t_s - *clear_since_s_ >= config_.resume_after_clear_s) {
    resume(t_s, s);
    return;
  }
  // The stop timer runs whether the link is up or not; once it has run out the
  // stop is tried every period and sent as soon as a call gets through.
  if (t_s - safe_since_s_ >= config_.safe.safe_hold_s) {
    try_stop(t_s);
    return;
  }
  // No setpoint write while the link is down (the link error is already noted)
  // or while the controller's readings do not decode to a temperature: a
  // write it cannot decode as meant would be worse than holding.
  if (!s.link_ok || s.air_bad) return;
  double target_c = config_.safe.safe_temp_c;
  if (config_.safe.action == SafeAction::hold) {
    // Hold, but never a setpoint that could take the devices past their
    // limits (a cascade setpoint clipped at an air limit): inside the DUT limits.
    target_c = guard_.last_written_c().value_or(std::isfinite(s.reading.air_temp_c) ? s.reading.air_temp_c
                                                                                   : config_.safe.safe_temp_c);
    target_c = std::clamp(target_c, limits_.min_dut_temp_c, limits_.max_dut_temp_c);
  }
  write_setpoint(t_s, target_c, s.device_c);
}

void ProfileRunner::try_stop(double t_s) {
  auto st = with_retries([&] { return chamber_.stop(); });
  if (st.has_value()) {
    state_.phase = RunPhase::stopped;
    flush_reports();
    emit(t_s, "stopped", "chamber stopped after " + format_duration_s(t_s - safe_since_s_) + " in safe state (" +
                             state_.safe_reason + ")");
  } else if (kind_of(st) == OutcomeKind::retryable) {
    note_link_error(t_s, st.error());
  } else if (!stop_refused_) {
    stop_refused_ = true;
    emit(t_s, "stop_failed", "the controller refused the stop: " + st.error().message + " (trying every period)");
  }
}

void ProfileRunner::resume(double t_s, const Sample& s) {
  emit(t_s, "resumed", "conditions clear after " + format_duration_s(t_s - safe_since_s_) +
                           " in safe state (" + state_.safe_reason + "); resuming " +
                           run_phase_name(phase_before_safe_) +
                           (state_.segment_index >= 0 ? " segment " + std::to_string(state_.segment_index + 1) : ""));
  ++state_.resumes;
  bad_since_s_.reset();
  state_.phase = phase_before_safe_;
  if (controller_ready_) {
    controller_.reset(*s.device_c);  // bumpless: the reference restarts at the device
    controller_.set_target(segment_target_c_, segment_rate_c_per_min_);
    last_run_t_s_ = t_s;
    if (soak_) soak_->reset();
  }
  normal_period(t_s, s);
}

}  // namespace ats::thermal
