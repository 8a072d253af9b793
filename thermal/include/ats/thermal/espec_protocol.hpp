// espec_protocol.hpp — an ESPEC controller family's protocol file: what the
// ASCII driver (station/instruments espec_chamber.hpp) and the simulator
// (espec_simulator.hpp) need to know about one controller model, loaded from
// a TOML data file (thermal/protocols/<name>.toml; format in
// docs/chamber-protocols.md). Like a register map it is data: a second ESPEC
// model with another range or stop mode needs no code.
#pragma once

#include "ats/thermal/error.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace ats::thermal {

struct EspecProtocol {
  std::string name;        ///< file stem, e.g. "espec-p300"
  std::string model;       ///< controller model, e.g. "ESPEC P-300"
  std::string source;      ///< manual / public tool the command set came from
  bool verified = false;   ///< false: command set and range not yet checked against the manual
  std::string file;        ///< path it was loaded from ("" when parsed from text)

  /// The chamber's temperature range, °C: the controller's reported upper and
  /// lower limits must lie inside it (a controller set to °F reports limits
  /// outside it and is refused at connect), and no setpoint outside it is sent.
  double range_min_c = -70.0;
  double range_max_c = 180.0;
  /// Decimals of the setpoint on the wire ("TEMP, S23.0" = 1), 0..3.
  int setpoint_decimals = 1;

  std::string run_mode = "CONSTANT";  ///< MODE word that runs the loop (reads back as running)
  std::string stop_mode = "STANDBY";  ///< MODE word of the station's stop: "STANDBY" or "OFF"
  bool remote_restore = true;         ///< the station may send run_mode once by itself (Chamber::may_restore_mode)

  std::string identity_query = "ROM?";  ///< the query whose reply is Chamber::identity()

  /// One step of the setpoint on the wire, °C (10^−setpoint_decimals).
  double setpoint_step_c() const;
};

/// Parse a protocol file from TOML text; `source_name` names it in messages.
/// Every key is checked: text that is not UTF-8 or holds a control character,
/// unknown keys, missing required keys, wrong types, a protocol other than
/// "espec", range_min_c >= range_max_c or outside −100..+200 °C, decimals
/// outside 0..3, mode words other than the ESPEC ones (run: CONSTANT; stop:
/// STANDBY, OFF), an identity query that is not a query ("…?"). Fatal errors
/// of the form "<file>:<line>: <table>.<key>: <what was expected>", one line.
[[nodiscard]] Result<EspecProtocol> parse_espec_protocol(std::string_view toml_text, const std::string& source_name);

/// Read and parse a protocol file (regular file of at most 1 MiB,
/// input::kMaxConfigFileBytes); the name is the file stem.
[[nodiscard]] Result<EspecProtocol> load_espec_protocol(const std::string& path);

/// Directory of the protocol files shipped with ATS: <ATS_SOURCE_DIR>/thermal/protocols.
std::string builtin_protocol_dir();

}  // namespace ats::thermal
