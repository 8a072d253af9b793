// fd_line_io.hpp — line-framed I/O on one non-blocking descriptor (private to
// station/instruments): what SerialPort and the TCP LineLink share.
//
// Writes go out whole within a deadline; reads wait (poll) for a '\n', keep
// the bytes after it for the next read and drop a trailing '\r'. Messages start
// with `who` ("serial /dev/pts/7", "tcp://10.0.0.5:5025"): timeouts and
// over-long lines are retryable, a hang-up, a device error or a failed system
// call fatal.
#pragma once

#include "ats/thermal/error.hpp"

#include <cstddef>
#include <string>
#include <string_view>

namespace ats::station::detail {

/// How the descriptor is written and what its end of file is called.
struct FdKind {
  bool socket = false;     ///< send(MSG_NOSIGNAL): a vanished peer is an error, never SIGPIPE
  const char* hung_up = "device hung up";  ///< message for end of file / EIO on read
};

/// Longest accepted line (SerialPort::kMaxLineBytes); longer input is an error, not unbounded memory.
inline constexpr std::size_t kMaxLineBytes = 64 * 1024;

/// Write all of `bytes` to `fd` within `timeout_ms`. `shown` is the line as the
/// timeout message quotes it. Fails retryable on timeout, fatal when the write fails.
[[nodiscard]] thermal::Status write_all(int fd, FdKind kind, std::string_view bytes, int timeout_ms,
                                        const std::string& who, std::string_view shown);

/// One line from `fd` (without '\n' and a trailing '\r'), `buffer` holding what
/// was received after the last line returned. Waits at most `timeout_ms` ms.
/// Fails retryable on timeout (quoting any partial text) and on a line longer
/// than kMaxLineBytes; fatal on hang-up, device error or a failed read.
[[nodiscard]] thermal::Result<std::string> read_line(int fd, FdKind kind, std::string& buffer, int timeout_ms,
                                                     const std::string& who);

/// Drop `buffer` and whatever `fd` has received and nobody read yet.
void drain_input(int fd, std::string& buffer);

}  // namespace ats::station::detail
