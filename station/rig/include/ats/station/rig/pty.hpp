// pty.hpp — a pseudo-terminal pair for the simulated instruments.
//
// openpty() creates a master/slave pair; both ends are put in raw mode (no
// echo, no line editing, no CR/LF translation), so bytes pass unchanged. The
// simulator serves on the master; the station opens the slave path (e.g.
// "/dev/pts/7") with SerialPort exactly as it would open a real serial device.
// Optionally a symlink (e.g. "/tmp/ats-rig/scanner") is made to the slave so
// plans can name a stable endpoint; its parent directory is created if missing.
//
// The pair keeps its own slave descriptor open for its whole life, so the
// master never sees a hang-up while no client is connected and clients may
// close and reopen the slave path freely.
//
// Owns two descriptors and possibly a symlink: not copyable; movable.
#pragma once

#include "ats/thermal/error.hpp"

#include <string>

namespace ats::station {

class PtyPair {
 public:
  PtyPair() = default;
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;             // owns descriptors and a symlink
  PtyPair& operator=(const PtyPair&) = delete;  // owns descriptors and a symlink
  PtyPair(PtyPair&& other) noexcept;
  PtyPair& operator=(PtyPair&& other) noexcept;

  /// Create the pair (closing any previous one). When `link_path` is not empty,
  /// make a symlink there to the slave, replacing an existing symlink (but never
  /// a regular file or directory: that is an error). Fails fatal with the path
  /// and errno text.
  [[nodiscard]] thermal::Status open(const std::string& link_path = "");

  /// Close both ends and remove the symlink we made (idempotent).
  void close();

  bool is_open() const { return master_fd_ >= 0; }
  int master_fd() const { return master_fd_; }
  /// Path of the slave device, e.g. "/dev/pts/7" (empty when closed).
  const std::string& slave_path() const { return slave_path_; }
  /// The symlink if one was requested, else the slave path: what a client opens.
  const std::string& client_path() const { return link_path_.empty() ? slave_path_ : link_path_; }

 private:
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace ats::station
