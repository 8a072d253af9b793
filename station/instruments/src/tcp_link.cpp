// tcp_link.cpp — the TCP LineLink: "tcp://host:port", non-blocking connect, line I/O of fd_line_io.
#include "ats/station/instruments/line_link.hpp"

#include "fd_line_io.hpp"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ats::station {

using thermal::Result;
using thermal::Status;
using thermal::fatal;

namespace {

constexpr detail::FdKind kSocket{.socket = true, .hung_up = "the instrument closed the connection"};

/// Connect `fd` (non-blocking) to `addr` within `timeout_ms`: 0 or the errno that failed it (ETIMEDOUT).
int connect_within(int fd, const sockaddr* addr, socklen_t len, int timeout_ms) {
  if (::connect(fd, addr, len) == 0) return 0;
  if (errno != EINPROGRESS && errno != EINTR) return errno;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return ETIMEDOUT;
    pollfd p{fd, POLLOUT, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return errno;
    if (ready == 0) return ETIMEDOUT;
    int err = 0;
    socklen_t err_len = sizeof err;
    if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &err_len) != 0) return errno;
    return err;
  }
}

class TcpLineLink final : public LineLink {
 public:
  TcpLineLink(TcpAddress address, LineEnding ending, TcpLinkOptions options)
      : address_(std::move(address)), ending_(ending), options_(options), who_(tcp_endpoint_text(address_)) {}
  ~TcpLineLink() override { close(); }

  Status open() override {
    close();
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    const std::string port = std::to_string(address_.port);
    if (const int rc = ::getaddrinfo(address_.host.c_str(), port.c_str(), &hints, &found); rc != 0)
      return fatal(who_ + ": cannot resolve host \"" + address_.host + "\": " + ::gai_strerror(rc));
    int last_err = 0;
    for (const addrinfo* a = found; a && fd_ < 0; a = a->ai_next) {
      const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
      if (fd < 0) {
        last_err = errno;
        continue;
      }
      last_err = connect_within(fd, a->ai_addr, a->ai_addrlen, options_.connect_timeout_ms);
      if (last_err == 0) fd_ = fd;
      else ::close(fd);
    }
    ::freeaddrinfo(found);
    if (fd_ < 0) {
      if (last_err == ETIMEDOUT)
        return fatal(who_ + ": cannot connect: no answer within " + std::to_string(options_.connect_timeout_ms) + " ms");
      return fatal(who_ + ": cannot connect: " + std::strerror(last_err));
    }
    // Each command line leaves at once (no Nagle delay on a query), and a peer
    // that vanished without closing (power, cable) is found by keep-alive probes.
    const int on = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
    ::setsockopt(fd_, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on);
    ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPIDLE, &options_.keepalive_idle_s, sizeof(int));
    ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPINTVL, &options_.keepalive_interval_s, sizeof(int));
    ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPCNT, &options_.keepalive_probes, sizeof(int));
    return {};
  }

  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    buffer_.clear();
  }

  bool is_open() const override { return fd_ >= 0; }

  Status write_line(std::string_view line, int timeout_ms) override {
    if (line.find('\n') != std::string_view::npos) throw std::invalid_argument("LineLink::write_line: line contains '\\n'");
    if (fd_ < 0) return fatal(who_ + ": write on a closed link");
    std::string out(line);
    out += ending_ == LineEnding::crlf ? "\r\n" : "\n";
    return detail::write_all(fd_, kSocket, out, timeout_ms, who_, line);
  }

  Result<std::string> read_line(int timeout_ms) override {
    if (fd_ < 0) return fatal(who_ + ": read on a closed link");
    return detail::read_line(fd_, kSocket, buffer_, timeout_ms, who_);
  }

  void discard_input() override { detail::drain_input(fd_, buffer_); }

  std::string endpoint() const override { return who_; }

 private:
  TcpAddress address_;
  LineEnding ending_;
  TcpLinkOptions options_;
  std::string who_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace

Result<TcpAddress> parse_tcp_endpoint(std::string_view endpoint) {
  const std::string quoted = "endpoint \"" + std::string(endpoint) + "\": ";
  if (!is_tcp_endpoint(endpoint)) return fatal(quoted + "expected tcp://host:port");
  std::string_view rest = endpoint.substr(6);
  TcpAddress a;
  std::string_view port_text;
  if (rest.starts_with('[')) {  // [IPv6]:port
    const auto close = rest.find(']');
    if (close == std::string_view::npos || close + 1 >= rest.size() || rest[close + 1] != ':')
      return fatal(quoted + "expected tcp://[ipv6-address]:port");
    a.host = std::string(rest.substr(1, close - 1));
    port_text = rest.substr(close + 2);
  } else {
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos) return fatal(quoted + "expected tcp://host:port (the port is missing)");
    a.host = std::string(rest.substr(0, colon));
    port_text = rest.substr(colon + 1);
    if (a.host.find(':') != std::string::npos) return fatal(quoted + "an IPv6 address goes in brackets: tcp://[addr]:port");
  }
  if (a.host.empty()) return fatal(quoted + "expected tcp://host:port (the host is missing)");
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), a.port);
  if (ec != std::errc{} || end != port_text.data() + port_text.size() || a.port < 1 || a.port > 65535)
    return fatal(quoted + "expected a TCP port 1 to 65535, got \"" + std::string(port_text) + "\"");
  return a;
}

std::string tcp_endpoint_text(const TcpAddress& a) {
  const bool v6 = a.host.find(':') != std::string::npos;
  return "tcp://" + (v6 ? "[" + a.host + "]" : a.host) + ":" + std::to_string(a.port);
}

std::unique_ptr<LineLink> make_tcp_link(TcpAddress address, LineEnding ending, TcpLinkOptions options) {
  return std::make_unique<TcpLineLink>(std::move(address), ending, options);
}

}  // namespace ats::station
