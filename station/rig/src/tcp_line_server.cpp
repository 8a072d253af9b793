// tcp_line_server.cpp — accept/poll loop on a listening socket with a self-pipe for stop().
#include "ats/station/rig/tcp_line_server.hpp"

#include <cerrno>
#include <cstring>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ats::station {

using thermal::Status;
using thermal::fatal;

Status TcpLineServer::start(int port, Handler handler) {
  if (running()) return fatal("tcp line server: already running on " + endpoint_);
  const std::string where = "tcp line server on 127.0.0.1:" + std::to_string(port);
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) return fatal(where + ": socket failed: " + std::strerror(errno));
  const int on = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  socklen_t len = sizeof a;
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), len) != 0 || ::listen(listen_fd_, 4) != 0 ||
      ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    const int err = errno;
    stop();
    return fatal(where + ": " + std::strerror(err));
  }
  if (!thread_.open_wake()) {
    const int err = errno;
    stop();
    return fatal(where + ": pipe failed: " + std::strerror(err));
  }
  port_ = ntohs(a.sin_port);
  endpoint_ = "tcp://127.0.0.1:" + std::to_string(port_);
  thread_.start(std::move(handler), [this] { run(); });
  return {};
}

void TcpLineServer::stop() {
  thread_.stop();
  drop_client();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
}

void TcpLineServer::drop_client() {
  if (client_fd_ >= 0) ::close(client_fd_);
  client_fd_ = -1;
}

void TcpLineServer::reply(const std::string& line) { detail::write_reply(client_fd_, line + "\n", true); }

void TcpLineServer::run() {
  std::string buffer;
  for (;;) {
    pollfd fds[3] = {{thread_.wake_fd(), POLLIN, 0}, {listen_fd_, POLLIN, 0}, {client_fd_, POLLIN, 0}};
    const int ready = ::poll(fds, client_fd_ >= 0 ? 3 : 2, -1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0 || (fds[0].revents & POLLIN)) return;
    if (fds[1].revents & POLLIN) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd >= 0) {
        drop_client();  // the newest connection is the station's
        buffer.clear();
        const int on = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
        client_fd_ = fd;
        ++connections_;
      }
      continue;
    }
    if (client_fd_ < 0 || !(fds[2].revents & (POLLIN | POLLHUP | POLLERR))) continue;
    char chunk[512];
    const ssize_t n = ::read(client_fd_, chunk, sizeof chunk);
    if (n > 0) {
      thread_.feed(buffer, {chunk, static_cast<std::size_t>(n)});
    } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      drop_client();  // the client closed (or reset): listen for the next
      buffer.clear();
    }
  }
}

}  // namespace ats::station
