#include "ats/thermal/cascade.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ats::thermal {

void RampReference::reset(double temp_c) {
  r_c_ = target_c_ = temp_c;
  rate_c_per_min_ = 0.0;
  last_t_s_.reset();
}

void RampReference::set_target(double target_c, double rate_c_per_min) {
  target_c_ = target_c;
  rate_c_per_min_ = rate_c_per_min;
  if (!(rate_c_per_min > 0.0)) r_c_ = target_c;
  nominal_s_ = rate_c_per_min > 0.0 ? std::abs(target_c - r_c_) / rate_c_per_min * 60.0 : 0.0;
}

double RampReference::advance(double t_s, bool frozen) {
  if (last_t_s_ && !frozen) {
    const double dt_s = std::max(0.0, t_s - *last_t_s_);
    const double step_c = rate_c_per_min_ * dt_s / 60.0;
    const double gap_c = target_c_ - r_c_;
    r_c_ = (std::abs(gap_c) <= step_c) ? target_c_ : r_c_ + std::copysign(step_c, gap_c);
  }
  last_t_s_ = t_s;
  return r_c_;
}

double RampReference::slope_c_per_s() const {
  if (at_target()) return 0.0;
  return std::copysign(rate_c_per_min_ / 60.0, target_c_ - r_c_);
}

double RampReference::mean_slope_c_per_s(double horizon_s) const {
  if (at_target() || !(horizon_s > 0.0)) return 0.0;
  const double gap_c = target_c_ - r_c_;
  const double travel_c = std::min(std::abs(gap_c), rate_c_per_min_ * horizon_s / 60.0);
  return std::copysign(travel_c / horizon_s, gap_c);
}

double RampReference::time_to_target_s() const {
  if (at_target()) return 0.0;
  if (!(rate_c_per_min_ > 0.0)) return INFINITY;
  return std::abs(target_c_ - r_c_) / rate_c_per_min_ * 60.0;
}

CascadeController::CascadeController(const CascadeParams& params, const SetpointGuard& guard)
    : params_(params), guard_(guard) {
  if (!(params.lag_tau_s >= 0.0) || !(params.ti_s > 0.0) || !(params.kp >= 0.0) ||
      !(params.integral_limit_c >= 0.0) || !(params.air_tracking_band_c > 0.0) ||
      !(params.governor_budget_fraction >= 0.0) || !(params.ff_horizon_s >= 0.0) || !(params.landing_lead_c >= 0.0))
    throw std::invalid_argument(
        "CascadeParams: need lag_tau_s >= 0, ti_s > 0, kp >= 0, limits >= 0, budget, horizon and landing lead >= 0");
}

void CascadeController::reset(double device_temp_c) {
  ref_.reset(device_temp_c);
  integral_c_ = 0.0;
  last_t_s_.reset();
  last_setpoint_c_.reset();
  last_clipped_along_ramp_ = false;
  governor_used_s_ = 0.0;
  terms_ = {};
  terms_.reference_c = device_temp_c;
}

void CascadeController::set_target(double target_c, double rate_c_per_min) {
  ref_.set_target(target_c, rate_c_per_min);
  governor_used_s_ = 0.0;
}

double CascadeController::update(double t_s, double device_temp_c, double air_temp_c) {
  const bool cascade = params_.mode == ControlMode::cascade;
  const bool device_ok = std::isfinite(device_temp_c);
  CascadeTerms t;

  if (cascade && !device_ok) {  // freeze: hold the last setpoint through the guard
    ref_.advance(t_s, /*frozen=*/true);
    const double hold_c = last_setpoint_c_ ? *last_setpoint_c_ : ref_.value_c();
    t = terms_;
    t.requested_c = hold_c;
    t.setpoint_c = guard_.limit(t_s, hold_c, std::nullopt).setpoint_c;
    terms_ = t;
    last_t_s_ = t_s;
    return t.setpoint_c;
  }

  const double dt_s = last_t_s_ ? std::max(0.0, t_s - *last_t_s_) : 0.0;
  // Reference governor: do not run away from a device that cannot follow —
  // within its budget of the ramp's nominal duration.
  const bool governor = cascade && params_.reference_governor && last_clipped_along_ramp_ &&
                        (ref_.value_c() - device_temp_c) * ref_.slope_c_per_s() > 0.0 &&
                        std::abs(ref_.value_c() - device_temp_c) > params_.governor_lag_c &&
                        governor_used_s_ < params_.governor_budget_fraction * ref_.nominal_duration_s();
  if (governor) governor_used_s_ += dt_s;
  t.governor_active = governor;
  t.reference_c = ref_.advance(t_s, governor);
  t.reference_slope_c_per_s = ref_.slope_c_per_s();
  const std::optional<double> dev = device_ok ? std::optional<double>(device_temp_c) : std::nullopt;

  if (!cascade) {
    t.requested_c = t.reference_c;
  } else {
    t.error_c = t.reference_c - device_temp_c;
    // F = sgn · min(τ̂ · mean slope over h, B · t_end + L): no kick, and a landing.
    const double h_s = params_.ff_horizon_s > 0.0 ? params_.ff_horizon_s : dt_s;
    const double slope_c_per_s = h_s > 0.0 ? ref_.mean_slope_c_per_s(h_s) : t.reference_slope_c_per_s;
    double lead_c = params_.lag_tau_s * std::abs(slope_c_per_s);
    const double landing_cap_c =
        guard_.limits().max_rate_c_per_min / 60.0 * ref_.time_to_target_s() + params_.landing_lead_c;
    lead_c = std::min(lead_c, landing_cap_c);
    t.feedforward_c = std::copysign(lead_c, slope_c_per_s);
    t.proportional_c = params_.kp * t.error_c;
    t.integral_c = integral_c_;
    t.requested_c = t.reference_c + t.feedforward_c + t.proportional_c + integral_c_;
  }
  const GuardDecision g = guard_.limit(t_s, t.requested_c, dev);
  t.setpoint_c = g.setpoint_c;
  t.saturated = g.clipped();

  if (cascade) {
    // Conditional integration: skip when the outer limit or the inner loop is
    // saturated in the direction the error would push.
    const double push = t.error_c;
    const bool outer_sat = t.saturated && (t.requested_c - t.setpoint_c) * push > 0.0;
    const bool inner_sat = last_setpoint_c_ && std::isfinite(air_temp_c) &&
                           (*last_setpoint_c_ - air_temp_c) * push > 0.0 &&
                           std::abs(*last_setpoint_c_ - air_temp_c) > params_.air_tracking_band_c;
    if (!outer_sat && !inner_sat) {
      integral_c_ += params_.kp / params_.ti_s * t.error_c * dt_s;
      integral_c_ = std::clamp(integral_c_, -params_.integral_limit_c, params_.integral_limit_c);
    }
    t.integral_c = integral_c_;
  }
  last_clipped_along_ramp_ = t.saturated && (t.requested_c - t.setpoint_c) * t.reference_slope_c_per_s > 0.0;
  last_t_s_ = t_s;
  last_setpoint_c_ = t.setpoint_c;
  terms_ = t;
  return t.setpoint_c;
}

}  // namespace ats::thermal
