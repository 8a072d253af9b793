// espec_codec.hpp — the text of the ESPEC ASCII protocol, both directions,
// without I/O: the commands the driver sends and what each reply means. The
// driver (station/instruments espec_chamber.hpp) and the simulator
// (espec_simulator.hpp) share it, and its tests run against replies written
// the way other controllers and tools write them.
//
// Replies, as ESPEC controllers send them (one line each, CR LF stripped):
//   query     the data, comma separated: TEMP? → "23.0,25.0,180.0,-70.0"
//   set       "OK: <echo>" (e.g. "OK: TEMP, S25.0"; "OK:TEMP,S25.0" too)
//   refusal   "NA: <reason>" / "NA:<reason>" (e.g. "NA:DATA NOT READY")
// Numbers may carry a sign, leading zeros and spaces: "25.0", "+025.00", " -5".
//
// Meaning of a refusal: "DATA NOT READY" (the controller is busy; the same
// command may succeed a moment later) is retryable; every other reason
// (COMMAND ERR, PARAMETER ERR, DATA OUT OF RANGE, …) is fatal.
#pragma once

#include "ats/thermal/error.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace ats::thermal {

/// A decimal number as an ESPEC field writes it (sign, leading zeros, spaces
/// around it; "S" prefix of a setpoint field allowed when `allow_s_prefix`).
/// Fatal Error "<what>: expected a number, got \"<field>\"" otherwise
/// (empty, "nan", "inf", trailing text).
[[nodiscard]] Result<double> parse_espec_number(std::string_view field, const std::string& what,
                                                bool allow_s_prefix = false);

/// TEMP? reply: PV, SP and the controller's upper and lower limit, in the
/// controller's units (°C when it is set up as the protocol file says).
struct EspecTemp {
  double pv_c = 0.0;
  double sp_c = 0.0;
  double upper_c = 0.0;
  double lower_c = 0.0;
};
/// Fatal when the reply has not exactly four numeric fields; a refusal as above.
[[nodiscard]] Result<EspecTemp> parse_temp_reply(std::string_view reply);

/// MON? reply: temperature, humidity (empty on a temperature-only chamber),
/// mode word, alarm count.
struct EspecMonitor {
  double temp_c = 0.0;
  std::optional<double> humidity_pct;
  std::string mode;       ///< upper case as sent: "CONSTANT", "STANDBY", "OFF", "RUN", …
  int alarm_count = 0;    ///< >= 0
};
/// Fatal when the reply has not four fields, a number or the mode is malformed.
[[nodiscard]] Result<EspecMonitor> parse_mon_reply(std::string_view reply);

/// MODE? reply: the mode word ("CONSTANT", "STANDBY", "OFF", "RUN 1" → "RUN").
[[nodiscard]] Result<std::string> parse_mode_reply(std::string_view reply);

/// A refusal ("NA: …") as an Error (retryable for DATA NOT READY, else
/// fatal) naming `command`; nullopt when `reply` is not a refusal.
std::optional<Error> espec_refusal(std::string_view reply, std::string_view command);

/// A set command's reply: ok for "OK…", the refusal's Error for "NA…",
/// fatal "unexpected reply" otherwise. Messages name `command` and the reply.
[[nodiscard]] Status check_set_reply(std::string_view reply, std::string_view command);

/// "TEMP, S23.0": the setpoint command with `decimals` decimals (0..3).
/// Throws std::invalid_argument for a non-finite setpoint (programmer error:
/// the guard never gives one).
std::string temp_set_command(double setpoint_c, int decimals);

/// `v` with `decimals` decimals ("%.*f"), as the wire and ATS's messages write it.
std::string espec_decimal_text(double v, int decimals);

/// "MODE, CONSTANT".
std::string mode_set_command(std::string_view mode);

/// `text` with spaces around it removed.
std::string_view trim_espec(std::string_view text);

}  // namespace ats::thermal
