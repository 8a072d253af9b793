// espec_peer.hpp — the ESPEC-P-300-like controller ATS did not write
// (tests/python/espec_peer.py: pyserial on a socat pty pair, its own reply
// formatting), started as a child process of a test.
#pragma once

#include "ats/test/child.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace ats::test {

struct EspecPeerOptions {
  double setpoint_c = 20.0;        ///< held at start (the air starts there)
  std::string mode = "STANDBY";    ///< CONSTANT | STANDBY | OFF at start
  int not_ready_every = 0;         ///< "NA:DATA NOT READY" to every Nth query (0 never)
  bool fahrenheit = false;         ///< misconfigured: set to °F
  bool ignore_setpoint = false;    ///< misconfigured: answers OK, keeps its setpoint
  double time_scale = 1.0;         ///< the peer's simulated s per wall s
};

/// One set command the peer received and what it held after it.
struct EspecPeerWrite {
  double t_s = 0.0;
  std::string command;
  double setpoint_c = 0.0;
  std::string mode;
};

class EspecPeer {
 public:
  /// Starts the peer under /usr/bin/python3 in `dir` and waits (at most 20 s)
  /// for its ready line. Throws std::runtime_error with its output otherwise.
  static std::unique_ptr<EspecPeer> start(const std::filesystem::path& dir, const EspecPeerOptions& options = {});
  EspecPeer(const EspecPeer&) = delete;             // owns a process
  EspecPeer& operator=(const EspecPeer&) = delete;

  /// The station's end of the pty pair.
  const std::string& device() const { return device_; }
  /// Someone at the front panel switches the controller to STANDBY (SIGUSR1).
  void panel_standby();
  /// Every set command the peer logged, in order.
  std::vector<EspecPeerWrite> writes() const;

 private:
  EspecPeer(Child child, std::string device, std::filesystem::path log);
  Child child_;
  std::string device_;
  std::filesystem::path log_;
};

}  // namespace ats::test
