// pty_line_server.hpp — serve a line protocol on the master side of a pty.
//
// The simulated instruments (SimScannerServer, SimPositionerServer) use this:
// it owns a PtyPair and one thread that waits (poll) for bytes from the
// client, splits them into '\n'-terminated lines (dropping a trailing '\r')
// and calls the handler for each line, in order, on that thread. The handler
// answers with reply(). stop() wakes the thread at once (self-pipe) and joins.
//
// Owns a thread and descriptors: not copyable, not movable.
#pragma once

#include "ats/station/rig/pty.hpp"
#include "ats/thermal/error.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <thread>

namespace ats::station {

class PtyLineServer {
 public:
  using Handler = std::function<void(const std::string& line)>;

  PtyLineServer() = default;
  ~PtyLineServer() { stop(); }
  PtyLineServer(const PtyLineServer&) = delete;             // owns a thread and descriptors
  PtyLineServer& operator=(const PtyLineServer&) = delete;  // owns a thread and descriptors

  /// Open the pty (symlink at `link_path` when not empty) and start serving.
  /// Fails fatal when already running or the pty cannot be made.
  [[nodiscard]] thermal::Status start(const std::string& link_path, Handler handler);

  /// Stop the thread and close the pty (idempotent).
  void stop();

  bool running() const { return thread_.joinable(); }

  /// Path a client opens (the symlink if one was asked for, else /dev/pts/N).
  const std::string& client_path() const { return pty_.client_path(); }

  /// Send `line` + '\n' to the client. Call from the handler. Bytes are written
  /// exactly as given, so a fault injector may send garbage.
  void reply(const std::string& line);

  /// Lines received so far (all handlers have returned for them).
  long lines_handled() const { return lines_handled_.load(); }

 private:
  void run();

  PtyPair pty_;
  Handler handler_;
  std::thread thread_;
  int wake_fds_[2] = {-1, -1};
  std::atomic<long> lines_handled_{0};
};

}  // namespace ats::station
