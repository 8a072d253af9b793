// serial_port.hpp — one POSIX serial line (termios), line-framed I/O.
//
// Opens a tty (a real RS-232/USB adapter or a pseudo-terminal), puts it in raw
// mode with the requested baud rate, parity, data and stop bits, and exchanges
// text lines terminated by '\n' (a trailing '\r' on received lines is removed,
// so instruments that send "\r\n" work too). Reads wait with poll() against a
// timeout in milliseconds of wall time.
//
// Failures are values (ats::thermal::Status / Result): every message names the
// device path and, for system calls, the errno text. Timeouts are `retryable`;
// a missing device, an unsupported baud rate or a closed port are `fatal`.
//
// One owner per instrument: open() takes an exclusive advisory lock (flock) on
// the device and refuses it when another process holds it, naming that
// process; the lock goes with close().
//
// A SerialPort owns an open file descriptor: it is not copyable (two owners
// would close the same descriptor twice); it is movable. Not thread-safe: one
// thread talks to one port.
#pragma once

#include "ats/thermal/error.hpp"

#include <string>
#include <string_view>

namespace ats::station {

enum class Parity { none, even, odd };

/// Line settings. Defaults are the common instrument default 9600 8N1.
struct SerialSettings {
  int baud = 9600;          ///< one of 1200 … 230400 (standard POSIX rates); others are refused (fatal)
  Parity parity = Parity::none;
  int data_bits = 8;        ///< 5 … 8
  int stop_bits = 1;        ///< 1 or 2
};

/// "9600 8N1" style text for endpoints and messages.
std::string describe(const SerialSettings& settings);

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;             // owns a file descriptor
  SerialPort& operator=(const SerialPort&) = delete;  // owns a file descriptor
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;

  /// Open `device` (e.g. "/dev/ttyUSB0", "/dev/pts/7", or a symlink such as
  /// "/tmp/ats-rig/scanner"), take its advisory lock (flock, exclusive, held
  /// until close) and configure it. Closes a previously open device first.
  /// Fails fatal when the device cannot be opened, is not a tty, the settings
  /// are not supported, or another process holds the lock (the message names
  /// its pid and command line, from /proc/locks); messages carry the path and
  /// errno text.
  [[nodiscard]] thermal::Status open(const std::string& device, const SerialSettings& settings);

  /// Close the descriptor (idempotent).
  void close();

  bool is_open() const { return fd_ >= 0; }
  const std::string& device() const { return device_; }
  const SerialSettings& settings() const { return settings_; }

  /// Write `line` followed by '\n' and wait until it has been sent (tcdrain).
  /// `line` must not contain '\n' (programmer error: std::invalid_argument).
  /// Fails fatal when the port is closed or write() fails; retryable when the
  /// line could not be written within `timeout_ms`.
  [[nodiscard]] thermal::Status write_line(std::string_view line, int timeout_ms = 1000);

  /// Read one line (without its '\n', and without a trailing '\r').
  /// Waits at most `timeout_ms` ms for the terminating '\n'. Bytes after the
  /// '\n' stay buffered for the next call.
  /// Fails retryable on timeout (the message quotes any partial text received)
  /// and when a line exceeds kMaxLineBytes; fatal when the port is closed, or
  /// the device reports an error / hang-up.
  [[nodiscard]] thermal::Result<std::string> read_line(int timeout_ms);

  /// Drop everything received but not yet read (kernel buffer and our own),
  /// e.g. a late reply to an earlier command that timed out.
  void discard_input();

  /// Longest accepted line; longer input is an error, not unbounded memory.
  static constexpr std::size_t kMaxLineBytes = 64 * 1024;

 private:
  thermal::Error sys_error(thermal::OutcomeKind kind, const std::string& what, int err) const;

  int fd_ = -1;
  std::string device_;
  SerialSettings settings_;
  std::string buffer_;  ///< bytes received after the last returned line
};

}  // namespace ats::station
