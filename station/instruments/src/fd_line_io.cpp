// fd_line_io.cpp — poll()-based line I/O on a non-blocking descriptor (fd_line_io.hpp).
#include "fd_line_io.hpp"

#include "ats/station/instruments/scpi.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ats::station::detail {

using thermal::Error;
using thermal::OutcomeKind;
using thermal::Result;
using thermal::Status;
using thermal::fatal;
using thermal::retryable;

namespace {

int remaining_ms(std::chrono::steady_clock::time_point deadline) {
  auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  return left.count() < 0 ? 0 : static_cast<int>(left.count());
}

std::unexpected<Error> sys_error(const std::string& who, const std::string& what, int err) {
  return std::unexpected(Error{OutcomeKind::fatal, who + ": " + what + ": " + std::strerror(err)});
}

}  // namespace

Status write_all(int fd, FdKind kind, std::string_view bytes, int timeout_ms, const std::string& who,
                 std::string_view shown) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = kind.socket ? ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL)
                                  : ::write(fd, bytes.data() + sent, bytes.size() - sent);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN) return sys_error(who, "write failed", errno);
    pollfd p{fd, POLLOUT, 0};
    const int left = remaining_ms(deadline);
    if (left == 0 || ::poll(&p, 1, left) == 0) {
      return retryable(who + ": write of \"" + scpi::printable(shown) + "\" timed out after " +
                       std::to_string(timeout_ms) + " ms");
    }
  }
  return {};
}

Result<std::string> read_line(int fd, FdKind kind, std::string& buffer, int timeout_ms, const std::string& who) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto eol = buffer.find('\n');
    if (eol != std::string::npos) {
      std::string line = buffer.substr(0, eol);
      buffer.erase(0, eol + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    if (buffer.size() > kMaxLineBytes) {
      buffer.clear();
      return retryable(who + ": line longer than " + std::to_string(kMaxLineBytes) + " bytes without '\\n'");
    }
    pollfd p{fd, POLLIN, 0};
    const int left = remaining_ms(deadline);
    const int ready = left == 0 ? 0 : ::poll(&p, 1, left);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return sys_error(who, "poll failed", errno);
    if (ready == 0) {
      std::string msg = who + ": no reply line within " + std::to_string(timeout_ms) + " ms";
      if (!buffer.empty()) msg += " (partial text \"" + scpi::printable(buffer) + "\")";
      return retryable(msg);
    }
    if (p.revents & POLLNVAL) return fatal(who + ": device error (poll revents " + std::to_string(p.revents) + ")");
    if ((p.revents & POLLERR) && !kind.socket)
      return fatal(who + ": device error (poll revents " + std::to_string(p.revents) + ")");
    // A socket's POLLERR (reset by the peer) is told by the read below, with its errno.
    char chunk[512];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n > 0) {
      buffer.append(chunk, static_cast<std::size_t>(n));
    } else if (n == 0 || (n < 0 && errno == EIO)) {
      return fatal(who + ": " + kind.hung_up);
    } else if (errno != EAGAIN && errno != EINTR) {
      return sys_error(who, "read failed", errno);
    }
  }
}

void drain_input(int fd, std::string& buffer) {
  buffer.clear();
  if (fd < 0) return;
  char chunk[512];
  while (::read(fd, chunk, sizeof chunk) > 0) {
  }
}

}  // namespace ats::station::detail
