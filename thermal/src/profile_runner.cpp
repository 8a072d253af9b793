#include "ats/thermal/profile_runner.hpp"

#include "ats/thermal/chamber_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ats::thermal {

namespace {
std::string fmt(const char* f, double a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

// The cascade's feed-forward looks one control period ahead unless told otherwise.
CascadeParams control_params(const RunnerConfig& c) {
  CascadeParams p = c.control;
  if (!(p.ff_horizon_s > 0.0) && c.control_period_s > 0.0) p.ff_horizon_s = c.control_period_s;
  return p;
}
}  // namespace

const char* run_phase_name(RunPhase phase) {
  switch (phase) {
    case RunPhase::not_started: return "not_started";
    case RunPhase::preconditioning: return "preconditioning";
    case RunPhase::running: return "running";
    case RunPhase::safe_state: return "safe_state";
    case RunPhase::exit_hold: return "exit_hold";
    case RunPhase::completed: return "completed";
    case RunPhase::stopped: return "stopped";
  }
  return "?";
}


ProfileRunner::ProfileRunner(Chamber& chamber, Clock& clock, Timeline timeline, const ThermalLimits& limits,
                             const RunnerConfig& config, DeviceTempFn device_temp, EventFn on_event)
    : chamber_(chamber),
      clock_(clock),
      timeline_(std::move(timeline)),
      limits_(limits),
      config_(config),
      device_temp_(std::move(device_temp)),
      on_event_(std::move(on_event)),
      guard_(limits),
      controller_(control_params(config), guard_),
      clips_(config.clip_event_min_interval_s) {
  if (!(config_.control_period_s > 0.0)) throw std::invalid_argument("RunnerConfig: control_period_s must be > 0");
  if (config_.retries_per_call < 0) throw std::invalid_argument("RunnerConfig: retries_per_call must be >= 0");
  if (!(config_.max_outage_s >= 0.0) || !(config_.max_bad_reading_s >= 0.0) || !(config_.soak_rate_window_s > 0.0))
    throw std::invalid_argument("RunnerConfig: max_outage_s, max_bad_reading_s >= 0, soak_rate_window_s > 0");
  if (!(config_.safe.safe_temp_c >= limits.min_dut_temp_c && config_.safe.safe_temp_c <= limits.max_dut_temp_c))
    throw std::invalid_argument("SafeStateSpec: safe_temp_c must lie inside the DUT limits");
  if (timeline_.segments.empty()) throw std::invalid_argument("ProfileRunner: empty timeline");
  if (config_.precondition_rate_c_per_min <= 0.0) config_.precondition_rate_c_per_min = limits.max_rate_c_per_min;
  config_.precondition_rate_c_per_min = std::min(config_.precondition_rate_c_per_min, limits.max_rate_c_per_min);
  // After a gap (link down, writes failing) the setpoint moves on from where
  // the controller holds it instead of stepping by rate × gap.
  guard_.set_max_interval_s(2.0 * config_.control_period_s);
}

bool ProfileRunner::step() {
  if (done()) return false;
  const double t_s = clock_.now_s();
  if (!t0_s_) {
    t0_s_ = t_s;
    last_good_link_s_ = t_s;
  }
  control_period(t_s);
  ++k_;
  if (!done()) clock_.wait_until_s(*t0_s_ + static_cast<double>(k_) * config_.control_period_s);
  return !done();
}

RunPhase ProfileRunner::run_until_done(double max_time_s) {
  while (!done() && clock_.now_s() <= max_time_s) step();
  return state_.phase;
}

void ProfileRunner::emit(double t_s, const std::string& kind, const std::string& message) {
  if (on_event_) on_event_(ThermalEvent{t_s, kind, message});
}

void ProfileRunner::note_link_error(double t_s, const Error& e) {
  period_failed_ = true;
  last_link_error_ = e.message;
  if (!outage_active_) {
    outage_active_ = true;
    emit(t_s, "link_error", "chamber call failed: " + e.message + " (holding the last setpoint)");
  }
}

bool ProfileRunner::reanchor_after_link_loss(double t_s, Sample& s) {
  if (!link_lost_since_good_) return false;
  // The controller came back from an outage holding another setpoint than the last write
  // (restarted, power-cycled): check it as at connect (two plausible, consistent readings,
  // then a test write of what it holds that must read back), and only then write on from it.
  const double was_c = *guard_.last_written_c();
  if (auto st = check_chamber_at_connect(chamber_); !st) {
    if (kind_of(st) == OutcomeKind::fatal) s.fatal = st.error().message;
    else note_link_error(t_s, st.error());
    return false;
  }
  guard_.hold(t_s, s.reading.setpoint_c);
  link_lost_since_good_ = false;
  emit(t_s, "setpoint_reanchored",
       "the controller came back from the link loss holding " + format_temp_c(s.reading.setpoint_c) + ", not the " +
           format_temp_c(was_c) + " written before; checked as at connect, writes go on from its setpoint at the rate limit");
  return true;
}

ProfileRunner::Sample ProfileRunner::sample(double t_s) {
  Sample s;
  auto r = with_retries([&] { return chamber_.read(); });
  if (r.has_value()) {
    s.link_ok = true;
    s.reading = r.value();
  } else if (kind_of(r) == OutcomeKind::fatal) {
    s.fatal = r.error().message;
  } else {
    note_link_error(t_s, r.error());
    link_lost_since_good_ = true;
  }
  std::optional<double> dev;
  bool source_reached = true;
  if (device_temp_) {
    dev = device_temp_();
  } else if (s.link_ok && s.reading.has_product_temp) {
    dev = s.reading.product_temp_c;
  } else {
    source_reached = s.link_ok;  // no product input, or no link to read it from
  }
  if (dev && std::isfinite(*dev)) s.device_c = dev;
  else s.device_bad = source_reached;
  if (s.link_ok) {
    if (const std::string why = implausible_temp_reason(s.reading.air_temp_c); !why.empty())
      s.air_bad_why = "air temperature reading " + why;
    else if (const std::string sp_why = implausible_temp_reason(s.reading.setpoint_c); !sp_why.empty())
      s.air_bad_why = "setpoint reading " + sp_why;
    else if (last_good_air_ && std::abs(s.reading.air_temp_c - last_good_air_->second) >
                                   config_.max_air_jump_c + kAirSlewCPerMin * (t_s - last_good_air_->first) / 60.0)
      s.air_bad_why = "air temperature reading " + format_temp_c(s.reading.air_temp_c) + " jumped from " +
                      format_temp_c(last_good_air_->second) + " in " + fmt("%.1f s", t_s - last_good_air_->first) +
                      ": not a physical change";
    else if (guard_.last_written_c() &&
             !guard_.may_hold(s.reading.setpoint_c, 1.5 * chamber_.setpoint_resolution_c(s.reading.setpoint_c) + 1e-6) &&
             !reanchor_after_link_loss(t_s, s))
      s.air_bad_why = "setpoint reading " + format_temp_c(s.reading.setpoint_c) + " is not the " +
                      format_temp_c(*guard_.last_written_c()) +
                      " the controller held after ATS's last write (changed at the panel or by another master, "
                      "or the decoding changed)";
    if (!s.air_bad_why.empty()) {
      const std::string cause = chamber_.explain_implausible_reading();
      if (!cause.empty()) s.air_bad_why += "; likely cause: " + cause;
    }
    s.air_bad = !s.air_bad_why.empty();
    if (!s.air_bad) {
      last_good_air_ = {t_s, s.reading.air_temp_c};
      link_lost_since_good_ = false;
    }
  }

  if (s.device_c && (*s.device_c < limits_.min_dut_temp_c || *s.device_c > limits_.max_dut_temp_c))
    s.out_of_band = "device temperature " + format_temp_c(*s.device_c) + " outside DUT limits [" +
                    format_temp_c(limits_.min_dut_temp_c) + ", " + format_temp_c(limits_.max_dut_temp_c) + "]";
  else if (s.link_ok && !s.air_bad &&
           (s.reading.air_temp_c < limits_.min_air_temp_c - config_.air_reading_margin_c ||
            s.reading.air_temp_c > limits_.max_air_temp_c + config_.air_reading_margin_c))
    s.out_of_band = "air temperature " + format_temp_c(s.reading.air_temp_c) + " beyond air limits by more than " +
                    fmt("%.1f °C", config_.air_reading_margin_c);

  state_.device_temp_c = s.device_c.value_or(NAN);
  state_.air_temp_c = s.link_ok && !s.air_bad ? s.reading.air_temp_c : NAN;
  state_.reading_fresh = s.link_ok && !s.air_bad;
  state_.held_setpoint_c = state_.reading_fresh ? s.reading.setpoint_c : NAN;
  // Every write of the run is rate limited from what the controller held at the first good reading.
  if (state_.reading_fresh && !guard_.last_written_c()) guard_.hold(t_s, s.reading.setpoint_c);
  return s;
}

void ProfileRunner::watch(double t_s, Sample& s) {
  const bool expected = started_ && (state_.phase == RunPhase::preconditioning || state_.phase == RunPhase::running ||
                                     state_.phase == RunPhase::safe_state);
  WatchInput in;
  in.t_s = t_s;
  in.link_ok = s.link_ok && !s.air_bad;
  in.running = s.reading.running;
  in.mode = s.reading.mode.empty() ? (s.reading.running ? "run" : "not running") : s.reading.mode;
  in.alarm_bits = s.reading.alarm_bits;
  in.loop_expected = expected;
  in.may_restore = chamber_.may_restore_mode();
  WatchVerdict v = watch_.observe(in);
  for (const auto& e : v.events) emit(e.time_s, e.kind, e.message);
  if (v.restore) {
    auto st = with_retries([&] { return chamber_.start(); });
    if (!st) {
      watch_.restore_failed(st.error().message);
      if (kind_of(st) == OutcomeKind::retryable) note_link_error(t_s, st.error());
      emit(t_s, "mode_restore_failed", "restoring the controller loop failed: " + st.error().message);
    }
  }
  s.condition = v.condition;
  state_.loop_off_s = watch_.loop_off_s();
  state_.alarm_s = watch_.alarm_s();
}

void ProfileRunner::control_period(double t_s) {
  state_.time_s = t_s;
  ++state_.periods;
  period_failed_ = false;
  Sample s = sample(t_s);
  watch(t_s, s);

  if (state_.phase == RunPhase::exit_hold) {
    exit_period(t_s, s);
  } else if (state_.phase == RunPhase::safe_state) {
    safe_period(t_s, s);
  } else if (s.fatal) {
    enter_safe(t_s, "fatal chamber error: " + *s.fatal, true);
  } else if (s.device_bad || s.air_bad) {  // checked even with the link down: a NaN is never ignored
    const std::string why = s.device_bad ? "device temperature reading invalid (NaN, inf or missing)" : s.air_bad_why;
    if (!bad_since_s_) {
      bad_since_s_ = t_s;
      emit(t_s, "bad_reading", why);
    }
    if (t_s - *bad_since_s_ >= config_.max_bad_reading_s) {
      enter_safe(t_s, why, false);
      safe_period(t_s, s);
    }
  } else if (s.link_ok) {
    bad_since_s_.reset();
    if (!s.out_of_band.empty() || !s.condition.empty()) {
      enter_safe(t_s, !s.condition.empty() ? s.condition : s.out_of_band, false);
      safe_period(t_s, s);
    } else {
      normal_period(t_s, s);
    }
  }

  // The outage is measured to the end of this period's failing calls (they
  // take time of their own on a real clock), so max_outage_s is honoured
  // within one control period.
  const double now_s = std::max(t_s, clock_.now_s());
  if (!period_failed_) {
    if (outage_active_) emit(t_s, "link_restored", "chamber link restored after " + fmt("%.1f s", t_s - last_good_link_s_));
    outage_active_ = false;
    last_good_link_s_ = t_s;
  } else if (state_.phase != RunPhase::safe_state && state_.phase != RunPhase::exit_hold && !done() &&
             now_s - last_good_link_s_ >= config_.max_outage_s) {
    enter_safe(now_s, "chamber link lost for " + fmt("%.1f s", now_s - last_good_link_s_) + ": " + last_link_error_,
               false);
  }
  update_estimates(t_s);
}

void ProfileRunner::normal_period(double t_s, const Sample& s) {
  if (!started_) {
    if (chamber_.has_ramp_rate()) {  // the station ramps; the controller's own ramp would add lag
      auto st = with_retries([&] { return chamber_.write_ramp_rate_c_per_min(0.0); });
      if (!st.has_value()) {
        if (kind_of(st) == OutcomeKind::fatal) enter_safe(t_s, "fatal chamber error: " + st.error().message, true);
        else note_link_error(t_s, st.error());
        return;
      }
    }
    auto st = with_retries([&] { return chamber_.start(); });
    if (!st.has_value()) {
      if (kind_of(st) == OutcomeKind::fatal) enter_safe(t_s, "fatal chamber error: " + st.error().message, true);
      else note_link_error(t_s, st.error());
      return;
    }
    started_ = true;
  }
  run_control(t_s, s);
}

void ProfileRunner::run_control(double t_s, const Sample& s) {
  const double dev_c = *s.device_c;
  if (!controller_ready_) {
    controller_.reset(dev_c);
    controller_ready_ = true;
    state_.phase = RunPhase::preconditioning;
    segment_target_c_ = timeline_.start_temp_c;
    segment_rate_c_per_min_ = config_.precondition_rate_c_per_min;
    controller_.set_target(segment_target_c_, segment_rate_c_per_min_);
    last_run_t_s_ = t_s;
    emit(t_s, "run_start",
         std::string("profile started (") +
             (config_.control.mode == ControlMode::cascade ? "cascade" : "air following") + "), device at " +
             format_temp_c(dev_c) + ", bringing it to " + format_temp_c(timeline_.start_temp_c));
  }
  const double dt_s = last_run_t_s_ ? std::max(0.0, t_s - *last_run_t_s_) : 0.0;
  last_run_t_s_ = t_s;
  controller_.update(t_s, dev_c, s.reading.air_temp_c);
  // The guard is given the unclipped request: it yields the same value the
  // controller saw (same inputs), and flags / reports what it clipped.
  write_setpoint(t_s, controller_.terms().requested_c, dev_c);
  advance_segments(t_s, dev_c, dt_s);
}

void ProfileRunner::advance_segments(double t_s, double dev_c, double dt_s) {
  if (state_.phase == RunPhase::preconditioning) {
    precondition_elapsed_s_ += dt_s;
    const bool there = controller_.reference().at_target() &&
                       std::abs(dev_c - timeline_.start_temp_c) <= config_.start_tolerance_c;
    if (there || precondition_elapsed_s_ >= config_.precondition_max_s) {
      emit(t_s, there ? "precondition_done" : "precondition_timeout",
           "device at " + format_temp_c(dev_c) + " after " + format_duration_s(precondition_elapsed_s_) +
               (there ? "" : ", not within tolerance; starting the profile anyway"));
      state_.phase = RunPhase::running;
      enter_segment(t_s, 0);
    }
    return;
  }
  if (state_.phase != RunPhase::running) return;
  const PlannedSegment& seg = timeline_.segments[static_cast<std::size_t>(state_.segment_index)];
  state_.segment_elapsed_s += dt_s;
  bool finished = false;
  switch (seg.spec.kind) {
    case SegmentKind::hold:
      finished = state_.segment_elapsed_s >= seg.spec.duration_s;
      break;
    case SegmentKind::ramp:
      finished = controller_.reference().at_target();
      break;
    case SegmentKind::soak:
      soak_->update(t_s, dev_c);
      if (controller_.reference().at_target() && soak_->is_stable()) {
        emit(t_s, "soak_stable", "device stable at " + format_temp_c(dev_c) + " (rate " +
                                     fmt("%.3f °C/min", soak_->rate_c_per_min().value_or(NAN)) + ")");
        finished = true;
      } else if (state_.segment_elapsed_s >= seg.spec.max_duration_s) {
        emit(t_s, "soak_timeout", "not stable after " + format_duration_s(seg.spec.max_duration_s) +
                                      ", device at " + format_temp_c(dev_c) + "; continuing");
        finished = true;
      }
      break;
  }
  if (!finished) return;
  emit(t_s, "segment_end", "segment " + std::to_string(state_.segment_index + 1) + " done after " +
                               format_duration_s(state_.segment_elapsed_s) + ", device at " + format_temp_c(dev_c));
  if (state_.segment_index + 1 >= static_cast<int>(timeline_.segments.size())) {
    state_.phase = RunPhase::completed;
    flush_reports();
    emit(t_s, "completed", "profile completed; chamber left at " + format_temp_c(controller_.reference().target_c()));
  } else {
    enter_segment(t_s, state_.segment_index + 1);
  }
}

void ProfileRunner::enter_segment(double t_s, int index) {
  const PlannedSegment& seg = timeline_.segments[static_cast<std::size_t>(index)];
  state_.segment_index = index;
  state_.cycle = seg.cycle;
  state_.segment_elapsed_s = 0.0;
  if (seg.index_in_cycle == 0)
    emit(t_s, "cycle_start", "cycle " + std::to_string(seg.cycle) + " of " + std::to_string(timeline_.repeat_count));
  std::string what = std::string(segment_kind_name(seg.spec.kind));
  switch (seg.spec.kind) {
    case SegmentKind::hold:
      segment_target_c_ = controller_.reference().target_c();
      segment_rate_c_per_min_ = limits_.max_rate_c_per_min;
      what += " at " + format_temp_c(segment_target_c_) + " for " + format_duration_s(seg.spec.duration_s);
      break;
    case SegmentKind::ramp:
      segment_target_c_ = seg.spec.target_c;
      segment_rate_c_per_min_ = seg.spec.rate_c_per_min;
      controller_.set_target(segment_target_c_, segment_rate_c_per_min_);
      what += " to " + format_temp_c(segment_target_c_) + " at " + fmt("%.2f °C/min", segment_rate_c_per_min_);
      break;
    case SegmentKind::soak:
      segment_target_c_ = seg.spec.target_c;
      segment_rate_c_per_min_ = limits_.max_rate_c_per_min;
      controller_.set_target(segment_target_c_, segment_rate_c_per_min_);
      soak_ = std::make_unique<SoakDetector>(seg.spec.stable_rate_c_per_min, seg.spec.stable_for_s,
                                             config_.soak_rate_window_s);
      what += " at " + format_temp_c(segment_target_c_) + " until |rate| < " +
              fmt("%.3f °C/min", seg.spec.stable_rate_c_per_min) + " for " + format_duration_s(seg.spec.stable_for_s);
      break;
  }
  if (!seg.spec.label.empty()) what += " ('" + seg.spec.label + "')";
  emit(t_s, "segment_start",
       "segment " + std::to_string(index + 1) + "/" + std::to_string(timeline_.segments.size()) + ": " + what);
}

void ProfileRunner::update_estimates(double t_s) {
  state_.reference_c = controller_ready_ ? controller_.reference().value_c() : NAN;
  if (done() || state_.phase == RunPhase::exit_hold) {
    state_.remaining_s = 0.0;
    state_.eta_s = t_s;
    return;
  }
  double current_s = 0.0;
  const int i = state_.segment_index;
  if (i < 0) {
    const double from_c = controller_ready_ ? controller_.reference().value_c()
                                            : (std::isfinite(state_.device_temp_c) ? state_.device_temp_c
                                                                                   : timeline_.start_temp_c);
    current_s = std::abs(timeline_.start_temp_c - from_c) / config_.precondition_rate_c_per_min * 60.0;
  } else {
    const PlannedSegment& seg = timeline_.segments[static_cast<std::size_t>(i)];
    const double elapsed_s = state_.segment_elapsed_s;
    switch (seg.spec.kind) {
      case SegmentKind::hold: current_s = std::max(0.0, seg.spec.duration_s - elapsed_s); break;
      case SegmentKind::ramp:
        current_s = std::abs(seg.spec.target_c - controller_.reference().value_c()) / seg.spec.rate_c_per_min * 60.0;
        break;
      case SegmentKind::soak: {
        const double rest_stable_s = std::max(0.0, seg.spec.stable_for_s - (soak_ ? soak_->below_for_s(t_s) : 0.0));
        current_s = std::max(seg.nominal_duration_s - elapsed_s, rest_stable_s);
        current_s = std::min(current_s, std::max(0.0, seg.spec.max_duration_s - elapsed_s));
        break;
      }
    }
  }
  double later_s = 0.0;
  for (std::size_t j = static_cast<std::size_t>(i + 1); j < timeline_.segments.size(); ++j)
    later_s += timeline_.segments[j].nominal_duration_s;
  state_.remaining_s = current_s + later_s;
  state_.eta_s = t_s + state_.remaining_s;
}

}  // namespace ats::thermal
