// pty_line_server.cpp — poll loop on a pty master with a self-pipe for stop().
#include "ats/station/rig/pty_line_server.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

namespace ats::station {

using thermal::Status;
using thermal::fatal;

Status PtyLineServer::start(const std::string& link_path, Handler handler) {
  if (running()) return fatal("pty server: already running on " + client_path());
  if (auto s = pty_.open(link_path); !s) return s;
  if (::pipe2(wake_fds_, O_CLOEXEC | O_NONBLOCK) != 0) {
    pty_.close();
    return fatal(std::string("pty server: pipe failed: ") + std::strerror(errno));
  }
  handler_ = std::move(handler);
  thread_ = std::thread([this] { run(); });
  return {};
}

void PtyLineServer::stop() {
  if (thread_.joinable()) {
    const char byte = 'x';
    [[maybe_unused]] auto n = ::write(wake_fds_[1], &byte, 1);
    thread_.join();
  }
  for (int& fd : wake_fds_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  pty_.close();
}

void PtyLineServer::reply(const std::string& line) {
  const std::string out = line + "\n";
  std::size_t sent = 0;
  while (sent < out.size()) {
    const ssize_t n = ::write(pty_.master_fd(), out.data() + sent, out.size() - sent);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{pty_.master_fd(), POLLOUT, 0};
      if (::poll(&p, 1, 1000) <= 0) return;  // client not reading: drop, as a real line would
    } else {
      return;
    }
  }
}

void PtyLineServer::run() {
  std::string buffer;
  for (;;) {
    pollfd fds[2] = {{pty_.master_fd(), POLLIN, 0}, {wake_fds_[0], POLLIN, 0}};
    const int ready = ::poll(fds, 2, -1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0 || (fds[1].revents & POLLIN)) return;
    if (!(fds[0].revents & POLLIN)) {
      // POLLHUP without data: no client has the slave open right now; wait a little.
      ::poll(&fds[1], 1, 10);
      if (fds[1].revents & POLLIN) return;
      continue;
    }
    char chunk[512];
    const ssize_t n = ::read(pty_.master_fd(), chunk, sizeof chunk);
    if (n <= 0) continue;
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (auto eol = buffer.find('\n'); eol != std::string::npos; eol = buffer.find('\n')) {
      std::string line = buffer.substr(0, eol);
      buffer.erase(0, eol + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      handler_(line);
      ++lines_handled_;
    }
    if (buffer.size() > 64 * 1024) buffer.clear();  // no '\n' in 64 KiB: noise, drop it
  }
}

}  // namespace ats::station
