// line_server.hpp — the server side of a simulated ASCII instrument's link:
// lines in, reply lines out, on a pseudo-terminal (PtyLineServer) or a TCP
// socket (TcpLineServer).
//
// A server owns one thread that waits (poll) for bytes from its client, splits
// them into '\n'-terminated lines (dropping a trailing '\r'; 64 KiB without a
// '\n' is noise and dropped) and calls the handler for each line, in order, on
// that thread. The handler answers with reply(). stop() wakes the thread at
// once (self-pipe) and joins.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

namespace ats::station {

class LineServer {
 public:
  using Handler = std::function<void(const std::string& line)>;

  LineServer() = default;
  LineServer(const LineServer&) = delete;             // owns a thread and descriptors
  LineServer& operator=(const LineServer&) = delete;  // owns a thread and descriptors
  virtual ~LineServer() = default;

  /// Stop the thread and close every descriptor (idempotent).
  virtual void stop() = 0;
  virtual bool running() const = 0;
  /// What a client opens: a path (pty) or "tcp://127.0.0.1:PORT".
  virtual const std::string& client_path() const = 0;
  /// Send `line` + '\n' to the client. Call from the handler. Bytes are written
  /// exactly as given, so a fault injector may send garbage. Dropped when no
  /// client reads (as a real line would).
  virtual void reply(const std::string& line) = 0;
  /// Lines received so far (all handlers have returned for them).
  virtual long lines_handled() const = 0;
};

namespace detail {

/// Append `chunk` to `buffer` and call `handler` for each whole line in it
/// (without '\n' and a trailing '\r'); what follows the last '\n' stays in
/// `buffer`, which is cleared past 64 KiB without a '\n'. Returns the lines handled.
long feed_lines(std::string& buffer, std::string_view chunk, const LineServer::Handler& handler);

/// Write all of `bytes` to `fd` (send(MSG_NOSIGNAL) when `socket`), waiting
/// at most 1 s at a time for room; gives up silently when the client does not read or is gone.
void write_reply(int fd, std::string_view bytes, bool socket);

/// A self-pipe: stop() writes a byte, the server thread polls read_fd().
class WakePipe {
 public:
  WakePipe() = default;
  ~WakePipe() { close(); }
  WakePipe(const WakePipe&) = delete;             // owns descriptors
  WakePipe& operator=(const WakePipe&) = delete;  // owns descriptors
  /// False (errno set) when pipe2 fails.
  bool open();
  void close();
  void wake();
  int read_fd() const { return fds_[0]; }

 private:
  int fds_[2] = {-1, -1};
};

/// The thread a LineServer serves on, its self-pipe and its handler (what the pty
/// and TCP servers share). The server opens the pipe (open_wake) and its own
/// descriptors, then start()s its poll loop, which polls wake_fd() beside them and
/// returns once that is readable; stop() makes it readable, joins, closes the pipe.
class LineThread {
 public:
  LineThread() = default;
  ~LineThread() { stop(); }
  LineThread(const LineThread&) = delete;             // owns a thread and descriptors
  LineThread& operator=(const LineThread&) = delete;  // owns a thread and descriptors

  /// False (errno set) when pipe2 fails.
  bool open_wake() { return wake_.open(); }
  /// Keep `handler` and run `loop` on a new thread.
  void start(LineServer::Handler handler, std::function<void()> loop);
  /// Wake the loop and join it when running, then close the pipe (idempotent).
  void stop();
  bool running() const { return thread_.joinable(); }
  int wake_fd() const { return wake_.read_fd(); }
  /// feed_lines(buffer, chunk, handler) on the loop's thread, counting the lines handled.
  void feed(std::string& buffer, std::string_view chunk);
  long lines_handled() const { return lines_handled_.load(); }

 private:
  LineServer::Handler handler_;
  std::thread thread_;
  WakePipe wake_;
  std::atomic<long> lines_handled_{0};
};

}  // namespace detail
}  // namespace ats::station
