// chamber.hpp — what the station asks of a climatic chamber's controller.
//
// One implementation speaks Modbus (RTU or TCP, through libmodbus, using a
// register-map file); the chamber simulator serves the same Modbus, so the
// station cannot tell simulation from hardware except by the endpoint. The
// interface is protocol-neutral: modes, alarms and read-back are Chamber
// methods, whatever the wire.
//
// A Chamber owns a connection to hardware: it is not copyable, and it is not
// shared between threads (libmodbus contexts are not thread-safe). Drivers
// never change their own lifecycle; the caller (engine / controller) decides.
//
// Trust nothing the controller says (DESIGN.md): every setpoint is written
// through apply_setpoint_c(), which reads it back and refuses a controller
// that does not hold what was written; a new link is checked with
// check_chamber_at_connect() (chamber_check.hpp) before anything moves.
#pragma once

#include "ats/thermal/error.hpp"

#include <cstdint>
#include <string>

namespace ats::thermal {

/// One reading of the controller's state.
struct ChamberReading {
  double air_temp_c = 0.0;        ///< process value: chamber air temperature, °C
  double setpoint_c = 0.0;        ///< setpoint the controller holds (decoded from its register), °C
  bool running = false;           ///< controller's loop is running (its run/mode register reads the run value)
  std::string mode;               ///< the run/mode register as read, for messages, e.g. "62 (stop value)"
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
  /// represent (fatal). Fails retryable on link errors. Use apply_setpoint_c()
  /// unless you verify the controller yourself.
  [[nodiscard]] virtual Status write_setpoint_c(double setpoint_c) = 0;

  /// The setpoint the controller holds, °C, read from its setpoint register
  /// (default: read().setpoint_c). Fails like read().
  [[nodiscard]] virtual Result<double> read_setpoint_c();

  /// Largest difference, °C, between a setpoint near `setpoint_c` and what the
  /// controller's encoding can hold (one raw step of an integer encoding, e.g.
  /// 0.1 °C for int16 tenths; one float32 ulp at that magnitude). Default 1e-6.
  virtual double setpoint_resolution_c(double setpoint_c) const;

  /// write_setpoint_c(), then read_setpoint_c(), then compare: Ok(held °C)
  /// when |held − setpoint_c| <= setpoint_resolution_c(setpoint_c). A
  /// controller holding something else is a configuration error (fatal,
  /// message with both values and the likely causes: word order, scaling,
  /// setpoint register, unit id); link errors stay retryable.
  [[nodiscard]] Result<double> apply_setpoint_c(double setpoint_c);

  /// True when the register map has a controller-side setpoint ramp rate.
  virtual bool has_ramp_rate() const = 0;

  /// Set the controller's own setpoint ramp rate, °C/min (0 = off).
  /// Fails fatal when has_ramp_rate() is false.
  [[nodiscard]] virtual Status write_ramp_rate_c_per_min(double rate_c_per_min) = 0;

  /// Start / stop the controller's loop (run mode). Stop = heater and cooler off.
  [[nodiscard]] virtual Status start() = 0;
  [[nodiscard]] virtual Status stop() = 0;

  /// True when the station may start() the loop again by itself, once, after
  /// finding it not running during a run (the controller's map allows a
  /// remote mode restore). Default true.
  virtual bool may_restore_mode() const { return true; }

  /// After a reading that did not make physical sense: the most likely cause
  /// this driver can name from the raw data it last read (e.g. "the words
  /// decode to +20.00 °C with the other word order"), or "" when it cannot
  /// tell. Default "".
  virtual std::string explain_implausible_reading() const { return {}; }

  /// Human-readable endpoint, e.g. "tcp://127.0.0.1:1502 unit 1" or "rtu:/dev/pts/5@19200 8N1 unit 1".
  virtual std::string endpoint() const = 0;

  /// The controller's identity as it reports it (model, firmware), read when
  /// the link was opened; "" when the protocol has no identity query (a
  /// Modbus register map without one). For the run's instrument record.
  virtual std::string identity() const { return {}; }
};

}  // namespace ats::thermal
