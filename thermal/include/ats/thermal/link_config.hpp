// link_config.hpp — where a Modbus controller is (endpoint) and how hard to
// try talking to it (LinkConfig: timeouts, retries, back-off).
//
// Retry policy is explicit configuration, never a hidden loop: one call of
// the driver (e.g. Chamber::read) performs each Modbus transaction at most
// `retries + 1` times. What exactly a retry is is written on LinkConfig.
#pragma once

#include "ats/thermal/error.hpp"

#include <string>
#include <string_view>

namespace ats::thermal {

/// How to reach one Modbus controller.
struct ModbusEndpoint {
  enum class Transport { tcp, rtu };
  Transport transport = Transport::tcp;
  // Modbus TCP
  std::string host = "127.0.0.1";  ///< IPv4 address (dotted), tcp only
  int port = 502;                  ///< TCP port, tcp only (0 is allowed for a server: pick a free port)
  // Modbus RTU (serial line)
  std::string device;              ///< serial device path, e.g. /dev/ttyUSB0 or a pty link, rtu only
  int baud = 19200;                ///< bits per second, rtu only
  char parity = 'N';               ///< 'N', 'E' or 'O', rtu only
  int data_bits = 8;               ///< rtu only
  int stop_bits = 1;               ///< rtu only
  int unit_id = 1;                 ///< Modbus unit (slave) id, 1..247

  static ModbusEndpoint tcp(std::string host, int port, int unit_id = 1);
  static ModbusEndpoint rtu(std::string device, int baud = 19200, int unit_id = 1);

  /// Human-readable form, also accepted by parse_modbus_endpoint:
  /// "tcp://127.0.0.1:1502 unit 1" or "rtu:/dev/pts/5@19200 8N1 unit 1".
  std::string to_string() const;
};

/// Parse "tcp://HOST:PORT[ unit N]" or "rtu:DEVICE[@BAUD[ 8N1]][ unit N]"
/// (the form ModbusEndpoint::to_string prints; defaults: unit 1, 19200 8N1).
/// Fails fatal naming the part of the text that is wrong and what was expected.
[[nodiscard]] Result<ModbusEndpoint> parse_modbus_endpoint(std::string_view text);

/// Timeouts, retries and back-off of one Modbus link.
///
/// A *transaction* is one Modbus request and its reply (e.g. one "read
/// holding registers"). An *attempt* is one libmodbus call performing it.
/// A transaction fails *retryable* (timeout, CRC error, corrupt reply, reply
/// from another unit, connection reset/refused) or *fatal* (exception reply
/// such as illegal data address / illegal function, configuration error).
/// A retry is one more attempt of the same transaction after a retryable
/// failure; before it the driver sleeps backoff_ms (wall time), flushes the
/// receive buffer and, if the failure was a connection error, closes and
/// reopens the connection. Fatal failures are never retried.
/// Worst case for one transaction, in wall time:
///   (retries + 1) · response_timeout_ms + retries · backoff_ms
/// (plus byte_timeout_ms per byte gap once a reply has begun to arrive).
struct LinkConfig {
  int response_timeout_ms = 500;  ///< wait for the first byte of a reply, ms (> 0)
  int byte_timeout_ms = 100;      ///< wait between two bytes of one reply, ms (> 0)
  int retries = 2;                ///< extra attempts after a retryable failure (>= 0)
  int backoff_ms = 50;            ///< sleep before each retry, ms (>= 0)
};

/// Check a LinkConfig's ranges; fatal Error naming the field otherwise.
[[nodiscard]] Status validate(const LinkConfig& config);

}  // namespace ats::thermal
