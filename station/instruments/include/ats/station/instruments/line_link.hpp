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

/// Host and port of a "tcp://host:port" endpoint.
struct TcpAddress {
  std::string host;  ///< name, IPv4 dotted quad or IPv6 address (without the brackets)
  int port = 0;      ///< 1 … 65535
};

/// Parse "tcp://host:port" or "tcp://[ipv6]:port". Fails fatal quoting the
/// text and saying what was expected when the host is missing or the port is
/// not a number 1…65535.
[[nodiscard]] thermal::Result<TcpAddress> parse_tcp_endpoint(std::string_view endpoint);

/// "tcp://10.0.0.5:5025", "tcp://[::1]:5025".
std::string tcp_endpoint_text(const TcpAddress& address);

/// How a TCP link connects and notices a peer that went away.
struct TcpLinkOptions {
  int connect_timeout_ms = 3000;  ///< open() gives up (fatal) when not connected by then
  /// TCP keep-alive: a silent peer is probed after keepalive_idle_s, every
  /// keepalive_interval_s, and the connection fails after keepalive_probes
  /// unanswered probes (the next read or write then fails fatal). The station's
  /// scans are a heartbeat too: a reply that does not come times out.
  int keepalive_idle_s = 5;
  int keepalive_interval_s = 2;
  int keepalive_probes = 3;
};

/// A LineLink over a TCP socket (a LAN instrument's raw socket, e.g. SCPI on
/// port 5025): non-blocking connect within options.connect_timeout_ms,
/// TCP_NODELAY (each command line leaves at once), keep-alive. Lines are
/// framed as on a serial line (same limits and messages, prefixed with the
/// endpoint). A peer that closes the connection or resets it is fatal; open()
/// again to reconnect. No device lock: a TCP instrument's one owner is the
/// run's lease.
std::unique_ptr<LineLink> make_tcp_link(TcpAddress address, LineEnding ending = LineEnding::lf,
                                        TcpLinkOptions options = {});

/// True when `endpoint` is written "tcp://…".
bool is_tcp_endpoint(std::string_view endpoint);

/// A LineLink for `endpoint` (see the top of this file): "tcp://host:port"
/// gives a TCP link (`serial` ignored), anything else a serial device path.
/// Not opened yet. Fails fatal when a tcp:// endpoint has no host or its port
/// is not 1…65535 (the message quotes the endpoint and what was expected).
[[nodiscard]] thermal::Result<std::unique_ptr<LineLink>> make_line_link(const std::string& endpoint,
                                                                          const SerialSettings& serial,
                                                                          LineEnding ending = LineEnding::lf);

/// How a driver names its endpoint: "tcp://10.0.0.5:5025" as written, or
/// "/dev/ttyUSB0@9600 8N1" (the path and its settings) for a serial device.
std::string describe_endpoint(const std::string& endpoint, const SerialSettings& serial);

/// Open `link`, making it first from `endpoint` (make_line_link) when null:
/// what a driver's connect() does before its first command. A bad endpoint
/// fails as make_line_link does, its message prefixed with `who` ("scanner: …");
/// then fails as LineLink::open.
[[nodiscard]] thermal::Status open_line_link(std::unique_ptr<LineLink>& link, const std::string& endpoint,
                                             const SerialSettings& serial, const std::string& who);

}  // namespace ats::station
