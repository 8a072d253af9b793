// pty_line_server.hpp — serve a line protocol on the master side of a pty.
//
// The simulated instruments (SimScannerServer, SimPositionerServer) use this
// (or TcpLineServer): it owns a PtyPair and the LineServer thread (line_server.hpp).
//
// Owns a thread and descriptors: not copyable, not movable.
#pragma once

#include "ats/station/rig/line_server.hpp"
#include "ats/station/rig/pty.hpp"
#include "ats/thermal/error.hpp"

#include <string>

namespace ats::station {

class PtyLineServer final : public LineServer {
 public:
  PtyLineServer() = default;
  ~PtyLineServer() override { stop(); }

  /// Open the pty (symlink at `link_path` when not empty) and start serving.
  /// Fails fatal when already running or the pty cannot be made.
  [[nodiscard]] thermal::Status start(const std::string& link_path, Handler handler);

  void stop() override;
  bool running() const override { return thread_.running(); }
  /// The symlink if one was asked for, else /dev/pts/N.
  const std::string& client_path() const override { return pty_.client_path(); }
  void reply(const std::string& line) override;
  long lines_handled() const override { return thread_.lines_handled(); }

 private:
  void run();

  PtyPair pty_;
  detail::LineThread thread_;
};

}  // namespace ats::station
