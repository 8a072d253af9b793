// foreign_peer.hpp — the Watlow-F4T-like chamber controller built on pymodbus
// (tests/python/f4t_peer.py: a Modbus stack, word order and mode register set
// ATS did not write), started as a child process of a test, and the test
// harness's own link to its private block (simulated time, the fixture probe,
// the front panel). The controller's registers are for the station only.
#pragma once

#include "ats/test/child.hpp"
#include "ats/thermal/link_config.hpp"
#include "ats/thermal/modbus_link.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ats::test {

struct ForeignPeerOptions {
  std::string word_order = "low-high";  ///< the F4T's Modbus Word Order setting: "low-high" or "high-low"
  double air_c = 20.0;                  ///< air and fixture at start, °C
  double setpoint_c = 20.0;             ///< setpoint the controller holds at start, °C
  int mode = 10;                        ///< mode at start: 10 Auto, 62 Off
};

/// One write the peer received and what it made of it.
struct PeerWrite {
  double t_s = 0.0;        ///< the peer's simulated time, s
  std::string reg;         ///< "setpoint" or "mode"
  double value = 0.0;      ///< what the peer holds after the write (°C, or the mode)
};

class ForeignPeer {
 public:
  /// Starts the peer under /usr/bin/python3 with its log in `dir` and waits
  /// (at most 20 s) for its ready line. Throws std::runtime_error with its
  /// output when it does not come up.
  static std::unique_ptr<ForeignPeer> start(const std::filesystem::path& dir, const ForeignPeerOptions& options = {});
  ForeignPeer(const ForeignPeer&) = delete;             // owns a process and a link
  ForeignPeer& operator=(const ForeignPeer&) = delete;

  int port() const { return port_; }
  /// tcp://127.0.0.1:<port> unit 1, the controller's endpoint for the station.
  thermal::ModbusEndpoint endpoint() const;

  // The harness's private block (throw std::runtime_error when the peer does not answer).
  void advance_s(double dt_s);
  double sim_time_s();
  double fixture_temp_c();
  /// 0 normal, 1 loop switched Off at the panel, 2 Off with remote mode writes ignored.
  void set_panel(int panel);

  /// Every setpoint / mode write the peer logged, in order.
  std::vector<PeerWrite> writes() const;
  std::vector<PeerWrite> setpoint_writes() const;

 private:
  ForeignPeer(Child child, int port, std::filesystem::path log);
  Child child_;
  int port_;
  std::filesystem::path log_;
  std::unique_ptr<thermal::ModbusLink> link_;
};

}  // namespace ats::test
