// chamber.hpp — what the station asks of a climatic chamber's controller.
//
// One implementation speaks Modbus (RTU or TCP, through libmodbus, using a
// register-map file); the chamber simulator serves the same Modbus, so the
// station cannot tell simulation from hardware except by the endpoint.
//
// A Chamber owns a connection to hardware: it is not copyable, and it is not
// shared between threads (libmodbus contexts are not thread-safe). Drivers
// never change their own lifecycle; the caller (engine / controller) decides.
#pragma once

#include "ats/thermal/error.hpp"

#include <cstdint>
#include <string>

namespace ats::thermal {

/// One reading of the controller's state.
struct ChamberReading {
  double air_temp_c = 0.0;        ///< process value: chamber air temperature, °C
  double setpoint_c = 0.0;        ///< setpoint the controller is working to, °C
  bool running = false;           ///< controller's run/stop state (true: loop active)
  std::uint32_t alarm_bits = 0;   ///< controller alarm word; 0 = no alarm
  /// Product / fixture temperature from the controller's second input, °C,
  /// when the register map has one (has_product_temp true).
  double product_temp_c = 0.0;
  bool has_product_temp = false;
};

class Chamber {
 public:
  Chamber() = default;
  Chamber(const Chamber&) = delete;             // owns a hardware link
  Chamber& operator=(const Chamber&) = delete;  // owns a hardware link
  virtual ~Chamber() = default;

  /// Read PV, SP, run state and alarms in as few transactions as the map allows.
  /// Fails retryable on timeout / CRC / dropped reply, fatal on illegal address.
  [[nodiscard]] virtual Result<ChamberReading> read() = 0;

  /// Write the air setpoint, °C. The caller is responsible for limits (see
  /// SetpointGuard); the driver refuses values the register encoding cannot
  /// represent (fatal). Fails retryable on link errors.
  [[nodiscard]] virtual Status write_setpoint_c(double setpoint_c) = 0;

  /// True when the register map has a controller-side setpoint ramp rate.
  virtual bool has_ramp_rate() const = 0;

  /// Set the controller's own setpoint ramp rate, °C/min (0 = off).
  /// Fails fatal when has_ramp_rate() is false.
  [[nodiscard]] virtual Status write_ramp_rate_c_per_min(double rate_c_per_min) = 0;

  /// Start / stop the controller's loop (run mode). Stop = heater and cooler off.
  [[nodiscard]] virtual Status start() = 0;
  [[nodiscard]] virtual Status stop() = 0;

  /// Human-readable endpoint, e.g. "tcp://127.0.0.1:1502 unit 1" or "rtu:/dev/pts/5@19200 8N1 unit 1".
  virtual std::string endpoint() const = 0;
};

}  // namespace ats::thermal
