// tcp_line_server.hpp — serve a line protocol on a TCP socket, as a LAN
// instrument's raw socket does (SCPI on port 5025).
//
// Listens on 127.0.0.1:port (0 = a free port the kernel picks; SO_REUSEADDR,
// so a rig started again after a kill gets its port back at once) and serves
// one client at a time with the LineServer thread (line_server.hpp). A new
// connection replaces the one before (closed): a station that reconnects
// after a lost link is served at once, whatever became of its old socket.
// A client that closes is forgotten; the server goes on listening.
//
// Owns a thread and descriptors: not copyable, not movable.
#pragma once

#include "ats/station/rig/line_server.hpp"
#include "ats/thermal/error.hpp"

#include <atomic>
#include <string>

namespace ats::station {

class TcpLineServer final : public LineServer {
 public:
  TcpLineServer() = default;
  ~TcpLineServer() override { stop(); }

  /// Listen on 127.0.0.1:`port` and start serving. Fails fatal when already
  /// running or the port cannot be bound (the message names it and the errno text).
  [[nodiscard]] thermal::Status start(int port, Handler handler);

  void stop() override;
  bool running() const override { return thread_.running(); }
  /// "tcp://127.0.0.1:PORT" (the port actually bound).
  const std::string& client_path() const override { return endpoint_; }
  int port() const { return port_; }
  void reply(const std::string& line) override;
  long lines_handled() const override { return thread_.lines_handled(); }
  /// Connections accepted so far.
  long connections() const { return connections_.load(); }

 private:
  void run();
  void drop_client();

  int listen_fd_ = -1;
  int client_fd_ = -1;  ///< server thread only (reply() is called from the handler, on it)
  int port_ = 0;
  std::string endpoint_;
  detail::LineThread thread_;
  std::atomic<long> connections_{0};
};

}  // namespace ats::station
