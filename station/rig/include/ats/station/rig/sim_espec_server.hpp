// sim_espec_server.hpp — the rig's ESPEC controller: the EspecSimulator
// (thermal/espec_simulator.hpp) over the chamber model that the rig's
// ChamberModbusServer drives, served on a pseudo-terminal, replies ending
// CR LF as an ESPEC controller's do. The model's time (stepped or scaled)
// stays the Modbus server's: both faces of the rig see one chamber and one clock.
//
// Besides the ESPEC command set it answers one query no ESPEC controller
// knows (a real one answers "NA:COMMAND ERR"): the rig's time,
//   SIM?  →  "SIM,<stepped|scaled>,<time scale>,<simulated time s>,<control port>"
// which the station reads to share the rig's clock (station/run run_session):
// on stepped time it advances the rig through the Modbus server's simulator
// control block at 127.0.0.1:<control port>, as with a Modbus chamber.
//
// Owns a pty and a thread: not copyable.
#pragma once

#include "ats/station/rig/pty_line_server.hpp"
#include "ats/thermal/espec_simulator.hpp"
#include "ats/thermal/modbus_server.hpp"

#include <mutex>
#include <string>

namespace ats::station {

class SimEspecServer {
 public:
  /// `server` (the chamber model, its clock and control block on TCP) must
  /// outlive this object; `time_scale` is the server's (scaled time), for SIM?.
  SimEspecServer(thermal::ChamberModbusServer& server, double time_scale, const thermal::EspecProtocol& protocol,
                 thermal::EspecSimOptions options = {});
  SimEspecServer(const SimEspecServer&) = delete;             // owns a pty and a thread
  SimEspecServer& operator=(const SimEspecServer&) = delete;  // owns a pty and a thread

  /// Serve on a new pty, symlinked at `link_path` when not empty. Fatal when the pty cannot be made.
  [[nodiscard]] thermal::Status start(const std::string& link_path);
  void stop() { lines_.stop(); }
  /// What the station opens (the symlink, else /dev/pts/N).
  const std::string& client_path() const { return lines_.client_path(); }

  /// Fault injection (EspecSimulator::set_ignore_setpoints).
  void set_ignore_setpoints(bool ignore);
  /// Fault injection: while silent, no command is answered (a cable pulled).
  void set_silent(bool silent);

 private:
  void handle(const std::string& line);

  thermal::ChamberModbusServer& server_;
  double time_scale_;
  bool silent_ = false;
  std::mutex mutex_;  ///< the simulator's own state (stop word, faults)
  thermal::EspecSimulator sim_;
  PtyLineServer lines_;
};

}  // namespace ats::station
