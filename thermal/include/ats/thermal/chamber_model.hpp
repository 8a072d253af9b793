// chamber_model.hpp — lumped thermal physics of a test chamber with its own
// air-temperature PID, behind ats::thermal::SimulatedController.
//
// Masses: chamber air (with inner lining), one fixture, N devices on the
// fixture. Heat flows (W), with G in W/K and C in J/K (ChamberParams):
//
//   C_a dT_a/dt = P + G_amb (T_amb − T_a) + G_af (T_f − T_a)
//   C_f dT_f/dt = G_af (T_a − T_f) + Σ_i G_i (T_i − T_f)
//   C_d dT_i/dt = G_i (T_f − T_i)              G_i = G_fd (1 + spread·u_i)
//
// Controller (PID on the measured air temperature y = T_a + noise, working
// setpoint w that follows the target setpoint at the controller's own ramp
// rate when one is set):
//
//   e = w − y
//   P = clamp(Kp·(e + I_e/Ti − Td·dy/dt), −cooler_max_w, heater_max_w)
//   dI_e/dt = e unless P is saturated in the direction of e (conditional
//   integration). Stopped (running false): P = 0, I_e = 0, w = T_a.
//
// Integration: explicit Euler with the fixed step params.step_s; advance_s()
// carries any remainder below one step to the next call, so the same calls
// always give the same trajectory. Sensor noise (air and product probe) is
// drawn once per step from a seeded normal generator, so readings do not
// depend on how often they are read. Not thread-safe.
#pragma once

#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/simulated_controller.hpp"

#include <cstdint>
#include <random>
#include <vector>

namespace ats::thermal {

class ChamberModel final : public SimulatedController {
 public:
  /// Throws std::invalid_argument when validate_chamber_params() fails
  /// (load_chamber_params validates first). device_count < 0 keeps
  /// params.device_count; otherwise overrides it.
  explicit ChamberModel(const ChamberParams& params, int device_count = -1);

  void advance_s(double dt_s) override;
  double sim_time_s() const override { return static_cast<double>(steps_) * p_.step_s; }

  double air_temp_c() const override { return air_meas_c_; }
  double product_temp_c() const override { return fixture_meas_c_; }
  double device_temp_c(int index) const override;  ///< throws std::out_of_range on a bad index
  int device_count() const override { return static_cast<int>(dev_c_.size()); }

  double setpoint_c() const override { return setpoint_c_; }
  double working_setpoint_c() const override { return working_sp_c_; }
  void set_setpoint_c(double setpoint_c) override;  ///< non-finite values are ignored
  double ramp_rate_c_per_min() const override { return ramp_rate_c_per_min_; }
  void set_ramp_rate_c_per_min(double rate_c_per_min) override;  ///< < 0 or NaN → 0 (off)
  bool running() const override { return running_; }
  void set_running(bool running) override;
  std::uint32_t alarm_bits() const override { return alarm_bits_; }
  void set_alarm_bits(std::uint32_t bits) override { alarm_bits_ = bits; }

  // Noise-free states, for tests and the rig's instrument models.
  double true_air_temp_c() const { return air_c_; }
  double true_fixture_temp_c() const { return fixture_c_; }
  double mean_device_temp_c() const;
  double heater_power_w() const { return power_w_; }  ///< last step's P (< 0 = cooling)
  double device_conductance_w_per_k(int index) const { return g_dev_.at(static_cast<std::size_t>(index)); }
  const ChamberParams& params() const { return p_; }

 private:
  void step_once();

  ChamberParams p_;
  std::mt19937_64 noise_rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::vector<double> g_dev_;
  std::vector<double> dev_c_;
  double air_c_, fixture_c_;
  double air_meas_c_, fixture_meas_c_;
  double prev_meas_c_;
  double setpoint_c_, working_sp_c_;
  double ramp_rate_c_per_min_;
  double integral_c_s_ = 0.0;
  double power_w_ = 0.0;
  double pending_s_ = 0.0;
  std::uint64_t steps_ = 0;
  bool running_ = false;
  std::uint32_t alarm_bits_ = 0;
};

}  // namespace ats::thermal
