// pty_line_server.cpp — poll loop on a pty master with a self-pipe for stop().
#include "ats/station/rig/pty_line_server.hpp"

#include <cerrno>
#include <cstring>

#include <poll.h>
#include <unistd.h>

namespace ats::station {

using thermal::Status;
using thermal::fatal;

Status PtyLineServer::start(const std::string& link_path, Handler handler) {
  if (running()) return fatal("pty server: already running on " + client_path());
  if (auto s = pty_.open(link_path); !s) return s;
  if (!wake_.open()) {
    pty_.close();
    return fatal(std::string("pty server: pipe failed: ") + std::strerror(errno));
  }
  handler_ = std::move(handler);
  thread_ = std::thread([this] { run(); });
  return {};
}

void PtyLineServer::stop() {
  if (thread_.joinable()) {
    wake_.wake();
    thread_.join();
  }
  wake_.close();
  pty_.close();
}

void PtyLineServer::reply(const std::string& line) { detail::write_reply(pty_.master_fd(), line + "\n", false); }

void PtyLineServer::run() {
  std::string buffer;
  for (;;) {
    pollfd fds[2] = {{pty_.master_fd(), POLLIN, 0}, {wake_.read_fd(), POLLIN, 0}};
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
    lines_handled_ += detail::feed_lines(buffer, {chunk, static_cast<std::size_t>(n)}, handler_);
  }
}

}  // namespace ats::station
