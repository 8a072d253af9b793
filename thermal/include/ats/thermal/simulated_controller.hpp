// simulated_controller.hpp — the simulator side of a chamber controller.
//
// The chamber simulator's physics (air, fixture and device thermal masses,
// heater/cooler limits, the controller's own PID on air temperature) sits
// behind this interface; the Modbus server (TCP or RTU) maps register reads
// and writes onto it using the same register-map files as the driver.
// Nothing here knows about Modbus.
#pragma once

#include <cstdint>

namespace ats::thermal {

class SimulatedController {
 public:
  virtual ~SimulatedController() = default;

  /// Advance the simulated physics by dt_s seconds of simulated time.
  virtual void advance_s(double dt_s) = 0;
  /// Simulated time since start, s.
  virtual double sim_time_s() const = 0;

  virtual double air_temp_c() const = 0;      ///< PV as the controller's sensor reads it (with noise), °C
  virtual double product_temp_c() const = 0;  ///< fixture / product probe (second input), °C
  virtual double device_temp_c(int index) const = 0;  ///< true device temperature, °C (for the rig's instruments)
  virtual int device_count() const = 0;

  virtual double setpoint_c() const = 0;      ///< target setpoint last written, °C
  virtual double working_setpoint_c() const = 0;  ///< setpoint after the controller's own ramp, °C
  virtual void set_setpoint_c(double setpoint_c) = 0;
  virtual double ramp_rate_c_per_min() const = 0;  ///< controller-side SP ramp, 0 = off
  virtual void set_ramp_rate_c_per_min(double rate_c_per_min) = 0;
  virtual bool running() const = 0;
  virtual void set_running(bool running) = 0;
  virtual std::uint32_t alarm_bits() const = 0;
  virtual void set_alarm_bits(std::uint32_t bits) = 0;  ///< fault injection: raise/clear alarms
};

}  // namespace ats::thermal
