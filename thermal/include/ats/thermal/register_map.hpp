// register_map.hpp — a controller model's Modbus register map, loaded from a
// TOML data file (thermal/register-maps/<name>.toml; format in
// docs/register-maps.md). The driver (ModbusChamber) and the simulator's
// server (ChamberModbusServer) read the same files, so adding a controller
// needs no code.
#pragma once

#include "ats/thermal/error.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::thermal {

enum class RegisterType { holding, input };  ///< FC 03/06/16 vs FC 04 (read-only)

/// How a value is stored in 16-bit registers.
///   int16 / uint16: one register, value = raw · scale
///   int32 / uint32: two registers, value = raw · scale
///   float32:        two registers, IEEE-754 single, value = raw · scale
enum class Encoding { int16, uint16, int32, uint32, float32 };

/// Order of the two 16-bit words of a 32-bit value (bytes inside a word are
/// always big-endian, as Modbus defines). For a float with bytes A B C D
/// (A most significant): big = ABCD (high word at the lower address),
/// little = CDAB (low word at the lower address).
enum class WordOrder { big, little };

enum class Access { read_only, read_write };

/// Engineering units of the register's value (after scaling). The driver
/// converts to °C and °C/min: degF → (F − 32)·5/9, degF_per_min → ·5/9,
/// degC_per_h → /60.
enum class Units { none, deg_c, deg_f, deg_c_per_min, deg_c_per_h, deg_f_per_min };

/// One variable of the map (pv, setpoint, ...).
struct RegisterSpec {
  std::string name;                        ///< "pv", "setpoint", ... (the TOML table name)
  int address = 0;                         ///< 0-based PDU address (mbpoll -0 convention)
  RegisterType type = RegisterType::holding;
  Encoding encoding = Encoding::int16;
  WordOrder word_order = WordOrder::big;   ///< 32-bit encodings only
  double scale = 1.0;                      ///< value = raw · scale (decimals = n → scale = 10^−n)
  Access access = Access::read_only;
  Units units = Units::none;
  int line = 0;                            ///< line of the table in the file (for messages)

  /// Number of 16-bit registers the value occupies (1 or 2).
  int word_count() const;
  /// True when [address, address + word_count()) contains `register_address`.
  bool covers(int register_address) const;
};

/// The run/stop (or mode) register: writing run_value starts the controller's
/// loop, stop_value stops it; reading run_value back means "running" (any
/// other value, e.g. a manual mode, means "not running").
struct RunControl {
  RegisterSpec reg;
  std::int64_t run_value = 1;
  std::int64_t stop_value = 0;
  /// The station may write run_value once by itself when it finds the loop
  /// not running during a run (TOML `remote_restore`, default true). false for
  /// controllers where a remote mode change is not wanted (front-panel lock).
  bool remote_restore = true;
};

struct RegisterMap {
  std::string name;       ///< file stem, e.g. "watlow-f4"
  std::string model;      ///< controller model, e.g. "Watlow Series F4"
  std::string source;     ///< manual / driver section the addresses came from
  bool verified = false;  ///< false: addresses not yet checked against the manual
  int default_unit_id = 1;
  std::string file;       ///< path it was loaded from ("" when parsed from text)

  RegisterSpec pv;                          ///< process value: air temperature (read-only)
  RegisterSpec setpoint;                    ///< air setpoint (read-write)
  std::optional<RegisterSpec> product_temp; ///< product / fixture probe (read-only)
  std::optional<RegisterSpec> ramp_rate;    ///< controller-side setpoint ramp rate (read-write)
  RunControl run;                           ///< run/stop command or mode register (read-write)
  std::optional<RegisterSpec> alarm;        ///< alarm word (integer encoding)

  /// All variables present, in the order pv, setpoint, product_temp, ramp_rate, run, alarm.
  std::vector<const RegisterSpec*> registers() const;
};

/// Parse a register map from TOML text. `source_name` names the text in
/// messages (file path). Every key is checked: text that is not UTF-8 or holds a
/// control character (also inside strings), unknown keys, missing required keys,
/// wrong types, bad enum words, run_value / stop_value that the run register's
/// encoding cannot hold (65536 in a uint16), overlapping registers, registers
/// inside the simulator control block (sim_control.hpp) and out-of-range addresses
/// are fatal errors of the form "<file>:<line>: <table>.<key>: <what was expected>",
/// always one printable line.
[[nodiscard]] Result<RegisterMap> parse_register_map(std::string_view toml_text, const std::string& source_name);

/// Read and parse a register-map file (see parse_register_map). The map's
/// name is the file stem. Fatal when the file cannot be read or is not a regular
/// file of at most 1 MiB (input::kMaxConfigFileBytes).
[[nodiscard]] Result<RegisterMap> load_register_map(const std::string& path);

/// Resolve a register-map reference from a plan: a bare name (no '/', no
/// ".toml"), e.g. "watlow-f4", means <ATS_SOURCE_DIR>/thermal/register-maps/<name>.toml;
/// anything else is a path, relative ones taken from `plan_dir`.
/// Returns the path of an existing file, or a fatal Error naming what was tried.
[[nodiscard]] Result<std::string> find_register_map(std::string_view name_or_path, const std::string& plan_dir);

/// Directory of the maps shipped with ATS: <ATS_SOURCE_DIR>/thermal/register-maps.
std::string builtin_register_map_dir();

/// Names (file stems) of the shipped maps, sorted.
std::vector<std::string> builtin_register_map_names();

}  // namespace ats::thermal
