// line_link.hpp — a text-line link to an instrument, whatever carries it.
//
// ASCII instruments (SCPI scanners and positioners, ESPEC chamber controllers)
// exchange lines: a command line out, a reply line back. The line may travel
// over a serial line (RS-232/485, a USB adapter, a pseudo-terminal) or a TCP
// socket (a LAN instrument's raw socket, e.g. SCPI on port 5025). The drivers
// are written against LineLink and do not know which.
//
// Endpoints, as plans and the CLI write them:
//   "/dev/ttyUSB0", "/tmp/ats-rig/scanner"   a serial device (path), with SerialSettings
//   "tcp://host:port"                         a TCP socket (host name, IPv4 or [IPv6])
//
// Failures are values (thermal::Status / Result) whose messages name the
// endpoint: timeouts are retryable; a closed link, a peer that hung up, a
// device or host that cannot be opened are fatal. Not thread-safe: one thread
// talks to one link.
#pragma once

#include "ats/station/instruments/serial_port.hpp"
#include "ats/thermal/error.hpp"

#include <memory>
#include <string>
#include <string_view>

namespace ats::station {

class LineLink {
 public:
  LineLink() = default;
  LineLink(const LineLink&) = delete;             // owns a descriptor
  LineLink& operator=(const LineLink&) = delete;  // owns a descriptor
  virtual ~LineLink() = default;

  /// Open the endpoint (closing it first if open). Fails fatal when the
  /// device/host cannot be opened or reached; the message names the endpoint.
  [[nodiscard]] virtual thermal::Status open() = 0;

  /// Close (idempotent).
  virtual void close() = 0;

  virtual bool is_open() const = 0;

  /// Send `line` followed by the link's line ending. `line` must not contain
  /// '\n' (programmer error: std::invalid_argument). Fails fatal when closed
  /// or the peer is gone, retryable when not sent within `timeout_ms`.
  [[nodiscard]] virtual thermal::Status write_line(std::string_view line, int timeout_ms) = 0;

  /// One received line without its '\n' and without a trailing '\r'. Waits
  /// at most `timeout_ms` ms. Fails retryable on timeout (quoting any partial
  /// text) and on a line longer than SerialPort::kMaxLineBytes; fatal when
  /// closed or the peer hung up.
  [[nodiscard]] virtual thermal::Result<std::string> read_line(int timeout_ms) = 0;

  /// Drop everything received and not yet read (a late reply to an earlier command).
  virtual void discard_input() = 0;

  /// "serial:/dev/pts/7@9600 8N1" or "tcp://10.0.0.5:5025": for messages and records.
  virtual std::string endpoint() const = 0;
};

/// What follows every line sent: "\n" (SCPI) or "\r\n" (ESPEC and others).
enum class LineEnding { lf, crlf };

/// A LineLink over a serial device (SerialPort: termios, advisory lock).
std::unique_ptr<LineLink> make_serial_link(std::string device, SerialSettings settings,
                                           LineEnding ending = LineEnding::lf);

/// True when `endpoint` is written "tcp://…".
bool is_tcp_endpoint(std::string_view endpoint);

/// A LineLink for `endpoint` (see the top of this file): "tcp://host:port"
/// gives a TCP link (`serial` ignored), anything else a serial device path.
/// Not opened yet. Fails fatal when a tcp:// endpoint has no host or its port
/// is not 1…65535 (the message quotes the endpoint and what was expected).
[[nodiscard]] thermal::Result<std::unique_ptr<LineLink>> make_line_link(const std::string& endpoint,
                                                                          const SerialSettings& serial,
                                                                          LineEnding ending = LineEnding::lf);

}  // namespace ats::station
