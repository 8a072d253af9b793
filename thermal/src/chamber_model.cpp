#include "ats/thermal/chamber_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace ats::thermal {

ChamberModel::ChamberModel(const ChamberParams& params, int device_count) : p_(params) {
  if (device_count >= 0) p_.device_count = device_count;
  if (auto st = validate_chamber_params(p_); !st) throw std::invalid_argument("ChamberModel: " + st.error().message);
  noise_rng_.seed(p_.seed);
  // Device coupling spread from its own stream, so it does not depend on noise draws.
  std::mt19937_64 spread_rng(p_.seed ^ 0x9E3779B97F4A7C15ULL);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < p_.device_count; ++i)
    g_dev_.push_back(p_.device_fixture_conductance_w_per_k * (1.0 + p_.device_coupling_spread * u(spread_rng)));
  dev_c_.assign(static_cast<std::size_t>(p_.device_count), p_.initial_temp_c);
  air_c_ = fixture_c_ = p_.initial_temp_c;
  air_meas_c_ = fixture_meas_c_ = prev_meas_c_ = p_.initial_temp_c;
  setpoint_c_ = working_sp_c_ = p_.initial_temp_c;
  ramp_rate_c_per_min_ = p_.ramp_rate_c_per_min;
}

double ChamberModel::device_temp_c(int index) const {
  if (index < 0 || index >= device_count()) throw std::out_of_range("ChamberModel: device index out of range");
  return dev_c_[static_cast<std::size_t>(index)];
}

double ChamberModel::mean_device_temp_c() const {
  return std::accumulate(dev_c_.begin(), dev_c_.end(), 0.0) / static_cast<double>(dev_c_.size());
}

void ChamberModel::set_setpoint_c(double setpoint_c) {
  if (std::isfinite(setpoint_c)) setpoint_c_ = setpoint_c;
}

void ChamberModel::set_ramp_rate_c_per_min(double rate_c_per_min) {
  ramp_rate_c_per_min_ = (std::isfinite(rate_c_per_min) && rate_c_per_min > 0.0) ? rate_c_per_min : 0.0;
}

void ChamberModel::set_running(bool running) {
  if (running && !running_) {
    working_sp_c_ = ramp_rate_c_per_min_ > 0.0 ? air_meas_c_ : setpoint_c_;
    integral_c_s_ = 0.0;
    prev_meas_c_ = air_meas_c_;
  }
  running_ = running;
}

void ChamberModel::advance_s(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  pending_s_ += dt_s;
  // Tolerance: a step is taken when at most 1e-9 of a step is missing, so
  // sums of decimal periods (e.g. 10 × 0.1 s) do not lose a step to rounding.
  while (pending_s_ >= p_.step_s * (1.0 - 1e-9)) {
    pending_s_ -= p_.step_s;
    step_once();
  }
  if (pending_s_ < 0.0) pending_s_ = 0.0;
}

void ChamberModel::step_once() {
  const double dt = p_.step_s;
  // Working setpoint: controller-side ramp.
  if (!running_) {
    working_sp_c_ = air_meas_c_;
  } else if (ramp_rate_c_per_min_ > 0.0) {
    const double max_step = ramp_rate_c_per_min_ * dt / 60.0;
    working_sp_c_ += std::clamp(setpoint_c_ - working_sp_c_, -max_step, max_step);
  } else {
    working_sp_c_ = setpoint_c_;
  }
  // PID on the measured air temperature.
  double power = 0.0;
  if (running_) {
    const double e = working_sp_c_ - air_meas_c_;
    const double dy = (air_meas_c_ - prev_meas_c_) / dt;
    const double ti_term = p_.pid_ti_s > 0.0 ? integral_c_s_ / p_.pid_ti_s : 0.0;
    const double raw = p_.pid_kp_w_per_k * (e + ti_term - p_.pid_td_s * dy);
    power = std::clamp(raw, -p_.cooler_max_w, p_.heater_max_w);
    const bool saturated = (raw > p_.heater_max_w && e > 0.0) || (raw < -p_.cooler_max_w && e < 0.0);
    if (p_.pid_ti_s > 0.0 && !saturated) integral_c_s_ += e * dt;
  } else {
    integral_c_s_ = 0.0;
  }
  power_w_ = power;
  prev_meas_c_ = air_meas_c_;

  // Heat flows (W) and explicit Euler step.
  const double q_amb = p_.air_ambient_conductance_w_per_k * (p_.ambient_temp_c - air_c_);
  const double q_fix_to_air = p_.fixture_air_conductance_w_per_k * (fixture_c_ - air_c_);
  double q_dev_to_fix = 0.0;
  for (std::size_t i = 0; i < dev_c_.size(); ++i) {
    const double q = g_dev_[i] * (dev_c_[i] - fixture_c_);
    q_dev_to_fix += q;
    dev_c_[i] -= dt * q / p_.device_capacity_j_per_k;
  }
  air_c_ += dt * (power + q_amb + q_fix_to_air) / p_.air_capacity_j_per_k;
  fixture_c_ += dt * (-q_fix_to_air + q_dev_to_fix) / p_.fixture_capacity_j_per_k;

  air_meas_c_ = air_c_ + p_.air_sensor_noise_c * unit_normal_(noise_rng_);
  fixture_meas_c_ = fixture_c_ + p_.fixture_sensor_noise_c * unit_normal_(noise_rng_);
  ++steps_;
}

}  // namespace ats::thermal
