// line_server.cpp — what the pty and TCP line servers share (line_server.hpp).
#include "ats/station/rig/line_server.hpp"

#include <cerrno>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ats::station::detail {

namespace {
constexpr std::size_t kNoiseBytes = 64 * 1024;  ///< this much without a '\n' is noise
constexpr int kReplyWaitMs = 1000;              ///< a client not reading for this long loses the reply
}  // namespace

long feed_lines(std::string& buffer, std::string_view chunk, const LineServer::Handler& handler) {
  buffer.append(chunk);
  long handled = 0;
  for (auto eol = buffer.find('\n'); eol != std::string::npos; eol = buffer.find('\n')) {
    std::string line = buffer.substr(0, eol);
    buffer.erase(0, eol + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    handler(line);
    ++handled;
  }
  if (buffer.size() > kNoiseBytes) buffer.clear();
  return handled;
}

void write_reply(int fd, std::string_view bytes, bool socket) {
  std::size_t sent = 0;
  while (sent < bytes.size() && fd >= 0) {
    const ssize_t n = socket ? ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL)
                             : ::write(fd, bytes.data() + sent, bytes.size() - sent);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, kReplyWaitMs) <= 0) return;  // client not reading: drop, as a real line would
    } else {
      return;
    }
  }
}

bool WakePipe::open() {
  close();
  return ::pipe2(fds_, O_CLOEXEC | O_NONBLOCK) == 0;
}

void WakePipe::close() {
  for (int& fd : fds_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
}

void WakePipe::wake() {
  const char byte = 'x';
  [[maybe_unused]] auto n = ::write(fds_[1], &byte, 1);
}

void LineThread::start(LineServer::Handler handler, std::function<void()> loop) {
  handler_ = std::move(handler);
  thread_ = std::thread(std::move(loop));
}

void LineThread::stop() {
  if (thread_.joinable()) {
    wake_.wake();
    thread_.join();
  }
  wake_.close();
}

void LineThread::feed(std::string& buffer, std::string_view chunk) {
  lines_handled_ += feed_lines(buffer, chunk, handler_);
}

}  // namespace ats::station::detail
