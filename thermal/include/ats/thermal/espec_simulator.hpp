// espec_simulator.hpp — the simulator side of an ESPEC controller: one
// command line in, one reply line out, over the same chamber physics the
// Modbus server serves (SimulatedController). No I/O and no lock: the rig
// serves it on a pseudo-terminal and calls answer() under the model's lock.
//
// Commands answered (espec_codec.hpp for the reply formats):
//   ROM?            options.rom
//   TEMP?           "PV,SP,upper,lower" with one decimal (PV = the controller's air sensor)
//   TEMP, S<v>      setpoint v when lower <= v <= upper: "OK: TEMP, S<v>";
//                   else "NA:DATA OUT OF RANGE"; a malformed value "NA:PARAMETER ERR"
//   MODE?           "CONSTANT" while the loop runs, else the last stop word ("STANDBY" / "OFF")
//   MODE, <word>    CONSTANT starts the loop, STANDBY / OFF stop it: "OK: MODE, <word>";
//                   other words "NA:PARAMETER ERR"
//   MON?            "PV,,mode,alarm count" (no humidity: a temperature chamber)
//   ALARM?          "0", or "1,<code>" while the model's alarm word is set (code 1..31:
//                   the lowest set bit's position + 1)
//   anything else   "NA:COMMAND ERR"
// The upper and lower limits are the protocol file's range.
#pragma once

#include "ats/thermal/espec_protocol.hpp"
#include "ats/thermal/simulated_controller.hpp"

#include <string>
#include <string_view>

namespace ats::thermal {

struct EspecSimOptions {
  std::string rom = "P-300 (ATS simulator) Ver 1.00";  ///< what ROM? answers
};

class EspecSimulator {
 public:
  EspecSimulator(const EspecProtocol& protocol, EspecSimOptions options = {});

  /// The reply to one command line (without CR LF) for the controller `c`.
  std::string answer(SimulatedController& c, std::string_view line);

  /// Fault injection: answer "OK" to TEMP, S<v> but keep the setpoint (a
  /// controller in local operation, or a locked setpoint).
  void set_ignore_setpoints(bool ignore) { ignore_setpoints_ = ignore; }

 private:
  EspecProtocol protocol_;
  EspecSimOptions options_;
  std::string stop_word_;  ///< what MODE? says while the loop is stopped
  bool ignore_setpoints_ = false;
};

}  // namespace ats::thermal
