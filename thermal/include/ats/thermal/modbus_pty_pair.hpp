// modbus_pty_pair.hpp — a pair of connected pseudo-terminals for Modbus RTU
// between two processes or threads on one machine, made by socat:
//   socat pty,raw,echo=0,link=<dir>/a pty,raw,echo=0,link=<dir>/b
// Bytes written to one end come out of the other. The server opens a_path()
// (modbus_new_rtu), the client b_path(). A pty does not emulate the baud rate:
// bytes move as fast as the kernel copies them.
//
// Owns the socat child process: non-copyable; the destructor ends it (SIGTERM
// to its pid only) and removes the links.
#pragma once

#include "ats/thermal/error.hpp"

#include <string>
#include <sys/types.h>

namespace ats::thermal {

class PtyPair {
 public:
  PtyPair() = default;
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;             // owns a child process
  PtyPair& operator=(const PtyPair&) = delete;  // owns a child process

  /// Start socat with links <dir>/a and <dir>/b (dir must exist and be
  /// writable) and wait up to timeout_ms for both links to appear.
  /// Fatal when socat cannot be started or the links do not appear.
  [[nodiscard]] Status open(const std::string& dir, int timeout_ms = 3000);
  /// End socat and remove the links (idempotent).
  void close();

  const std::string& a_path() const { return a_path_; }
  const std::string& b_path() const { return b_path_; }

 private:
  pid_t pid_ = -1;
  std::string a_path_;
  std::string b_path_;
};

}  // namespace ats::thermal
