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
  if (!thread_.open_wake()) {
    pty_.close();
    return fatal(std::string("pty server: pipe failed: ") + std::strerror(errno));
  }
  thread_.start(std::move(handler), [this] { run(); });
  return {};
}

void PtyLineServer::stop() {
  thread_.stop();
  pty_.close();
}

void PtyLineServer::reply(const std::string& line) { detail::write_reply(pty_.master_fd(), line + "\n", false); }

void PtyLineServer::run() {
  std::string buffer;
  for (;;) {
    pollfd fds[2] = {{pty_.master_fd(), POLLIN, 0}, {thread_.wake_fd(), POLLIN, 0}};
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
    thread_.feed(buffer, {chunk, static_cast<std::size_t>(n)});
  }
}

}  // namespace ats::station
