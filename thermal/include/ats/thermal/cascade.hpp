// cascade.hpp — air-setpoint laws: cascade on the device temperature, or
// plain air following. Pure classes, no I/O.
//
// Reference (both modes). The device-temperature reference r(t) moves from its
// current value towards the target at the commanded rate R (°C/min) and stops
// there:
//     ṙ = sgn(target − r) · R / 60      until r = target, then ṙ = 0   [°C/s]
//
// Air following (ControlMode::air_following):
//     u(t) = r(t)
// The air follows the profile; the devices lag it by the chamber's thermal
// chain, so their rate is uneven at every ramp start and end.
//
// Cascade (ControlMode::cascade), outer loop on the device temperature T_dev
// over the chamber's own air loop:
//     e(t) = r(t) − T_dev(t)
//     u(t) = r(t) + F(t) + Kp·e(t) + I(t)                        requested air setpoint
//     F(t) = sgn(ṙ) · min(τ̂·|r(t+h) − r(t)| / h,  B·t_end/60 + L)  feed-forward
// with h the feed-forward horizon (one control period), t_end = |target − r| / |ṙ|
// the time left until r reaches its target, B the guard's max_rate_c_per_min
// and L = landing_lead_c:
//   · the lead is the mean slope over the coming period, never more travel than
//     remains: a reference 0.001 °C from its target asks for 0.001·τ̂/h, not
//     for τ̂·R (no kick at a start, a resume or a soak at the temperature the
//     devices already have);
//   · before the end of a ramp the lead comes down at the rate the setpoint
//     can move (B) to L at the end, so the air stops leading in time and the
//     devices land on the target without overshoot while the rate stays
//     uniform until the last minutes.
//     u_sat = SetpointGuard::limit(u)                              air / rate / diff limits
//     dI/dt = (Kp / Ti) · e   only when not saturated in the direction of e
//             (conditional integration: no integration while u_sat ≠ u and e
//              would push further into the limit, nor while the air is more than
//              air_tracking_band_c away from the last setpoint in the direction
//              of e, i.e. the chamber's own loop is saturated), |I| ≤ integral_limit_c
// τ̂ (lag_tau_s) is the estimated lag from air setpoint to device in a steady
// ramp (≈ air-loop τ + fixture τ): in a ramp at rate R the air must lead the
// device by R·τ̂, the feed-forward supplies it, the PI removes the remainder.
//
// Reference governor (cascade, optional): while the guard clips u in the
// direction of the ramp and the device already lags r by more than
// governor_lag_c, r does not advance — the devices then ramp as fast as the
// limits allow instead of falling behind and catching up with a rate
// overshoot. It holds r at most governor_budget_fraction of the ramp's
// nominal duration, so a ramp takes at most that much longer than planned.
#pragma once

#include "ats/thermal/profile_spec.hpp"
#include "ats/thermal/setpoint_guard.hpp"

#include <optional>

namespace ats::thermal {

class RampReference {
 public:
  /// r := temp_c, target := temp_c (no motion).
  void reset(double temp_c);
  /// Move towards target_c at rate_c_per_min (> 0; <= 0 means "jump").
  void set_target(double target_c, double rate_c_per_min);
  /// Advance to t_s (first call after reset only records the time); returns r, °C.
  /// `frozen` keeps r where it is for this step (reference governor).
  double advance(double t_s, bool frozen = false);
  double value_c() const { return r_c_; }
  double target_c() const { return target_c_; }
  double rate_c_per_min() const { return rate_c_per_min_; }
  /// Commanded dr/dt at the current instant, °C/s (0 at target).
  double slope_c_per_s() const;
  /// Mean dr/dt over the next horizon_s (> 0): what remains of the travel, at
  /// most the rate, divided by the horizon, °C/s (0 at target).
  double mean_slope_c_per_s(double horizon_s) const;
  /// Time until r reaches the target at the commanded rate, s (0 at target, inf without a rate).
  double time_to_target_s() const;
  /// |target − r| / rate at the last set_target(), s: the planned duration of this move.
  double nominal_duration_s() const { return nominal_s_; }
  bool at_target() const { return r_c_ == target_c_; }

 private:
  double r_c_ = 0.0;
  double target_c_ = 0.0;
  double rate_c_per_min_ = 0.0;
  double nominal_s_ = 0.0;
  std::optional<double> last_t_s_;
};

struct CascadeParams {
  ControlMode mode = ControlMode::cascade;
  double lag_tau_s = 660.0;        ///< τ̂, air setpoint → device lag estimate, s (*illustrative*: fixture τ 10 min + air loop 1 min)
  double kp = 3.0;                 ///< proportional gain, °C air per °C device error (tuned on fixtures/rig/chamber.toml)
  double ti_s = 1200.0;            ///< integral time, s (Ki = Kp / Ti)
  double integral_limit_c = 10.0;  ///< |I| bound, °C
  double air_tracking_band_c = 5.0;  ///< air further than this from the setpoint = inner loop saturated, °C
  bool reference_governor = true;
  double governor_lag_c = 0.5;     ///< device lag behind r that arms the governor, °C
  double governor_budget_fraction = 0.05;  ///< the governor holds r at most this share of a ramp's nominal duration
  double ff_horizon_s = 0.0;       ///< h of the feed-forward, s; 0: the time since the previous update (the runner sets its control period)
  double landing_lead_c = 4.0;     ///< L: feed-forward lead left when r reaches its target, °C (tuned on fixtures/rig/chamber.toml)
};

/// What the last update() computed (for state display and tests).
struct CascadeTerms {
  double reference_c = 0.0;
  double reference_slope_c_per_s = 0.0;
  double error_c = 0.0;
  double feedforward_c = 0.0;      ///< F (see above)
  double proportional_c = 0.0;
  double integral_c = 0.0;
  double requested_c = 0.0;        ///< u before the guard
  double setpoint_c = 0.0;         ///< u_sat
  bool saturated = false;
  bool governor_active = false;
};

class CascadeController {
 public:
  /// `guard` must outlive the controller; its limit() gives the saturation.
  /// Throws std::invalid_argument on non-positive lag_tau_s < 0, ti_s <= 0, kp < 0.
  CascadeController(const CascadeParams& params, const SetpointGuard& guard);

  /// Bumpless start: r := device_temp_c (or air_temp_c in air following when
  /// the device is unknown), I := 0, target := r.
  void reset(double device_temp_c);
  /// Ramp the reference to target_c at rate_c_per_min (see RampReference).
  void set_target(double target_c, double rate_c_per_min);

  /// One control step at time t_s with the device reading and the chamber's
  /// air reading (°C). Returns the air setpoint, already limited by the
  /// guard (finite, inside the air limits). A non-finite device reading (in
  /// cascade mode) freezes r and I and returns the guard-limited last
  /// setpoint — the runner treats such readings as bad before calling.
  double update(double t_s, double device_temp_c, double air_temp_c);

  const CascadeTerms& terms() const { return terms_; }
  const RampReference& reference() const { return ref_; }
  const CascadeParams& params() const { return params_; }

 private:
  CascadeParams params_;
  const SetpointGuard& guard_;
  RampReference ref_;
  double integral_c_ = 0.0;
  std::optional<double> last_t_s_;
  std::optional<double> last_setpoint_c_;
  bool last_clipped_along_ramp_ = false;
  double governor_used_s_ = 0.0;
  CascadeTerms terms_;
};

}  // namespace ats::thermal
