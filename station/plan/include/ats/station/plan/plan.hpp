// plan.hpp — a test plan: everything one thermal run needs, read from TOML.
//
// A plan names the station and operator, the chamber link (Modbus TCP or RTU
// and its register map), the instruments (scanner, optional positioner), the
// devices under test, the thermal profile, the sampling interval, the hard
// limits, the control mode and the safe state, and optional settings for the
// fit, thermal training, acceptance verdicts and the covariance plan check.
// Every key, its unit and default are documented in docs/plan.md.
//
// load_plan() checks everything before anything moves: it either returns a
// Plan or every error it found (file, line, column, dotted key, what was
// expected). Unknown keys are errors: a typo must not silently change a test.
// Serial devices are NOT checked for existence here (the virtual rig creates
// them later); the register-map file is.
#pragma once

#include "ats/thermal/profile_spec.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace ats::station {

/// Modbus TCP endpoint of the chamber controller.
struct TcpEndpoint {
  std::string host;  ///< IPv4 address or host name
  int port = 502;    ///< TCP port, 1..65535
};

/// Modbus RTU endpoint of the chamber controller (serial line).
struct RtuEndpoint {
  std::string device;  ///< serial device path, e.g. "/dev/ttyUSB0" (not checked until connect)
  int baud = 19200;    ///< bit rate, one of kSerialBaudRates (instrument_settings.hpp)
  char parity = 'N';   ///< 'N', 'E' or 'O'
  int data_bits = 8;   ///< 7 or 8
  int stop_bits = 1;   ///< 1 or 2
};

/// How the station talks to the chamber controller, and how hard it tries.
/// A Modbus chamber names a register map (transport "tcp" or "rtu"); an ESPEC
/// chamber names a protocol file instead (transport "tcp" or "serial", the
/// serial line kept in RtuEndpoint's device/baud/parity/bits; no unit id).
struct ChamberLink {
  std::variant<TcpEndpoint, RtuEndpoint> transport;
  int unit_id = 1;                        ///< Modbus unit (slave) id, 1..247
  std::string register_map_name;          ///< as written in the plan ("watlow-f4t" or a path); "" for ESPEC
  std::filesystem::path register_map;     ///< resolved, existing register-map file
  std::string protocol_name;              ///< [chamber] protocol as written ("espec-p300" or a path); "" = Modbus
  std::filesystem::path protocol_file;    ///< resolved, existing protocol file (ESPEC)
  /// True when the chamber speaks the ESPEC ASCII protocol (a protocol file, no register map).
  bool is_espec() const { return !protocol_name.empty(); }
  // Same meaning and defaults as ats::thermal::LinkConfig (thermal/link_config.hpp).
  int response_timeout_ms = 500;          ///< wait for the first byte of a reply, ms
  int byte_timeout_ms = 100;              ///< wait between two bytes of one reply, ms
  int retries = 2;                        ///< extra attempts after a retryable failure
  int backoff_ms = 50;                    ///< sleep before each retry, ms
  double outage_to_safe_s = 30.0;         ///< link down this long → safe state, s
};

/// The DMM / scanner that reads every channel (SCPI over a serial line).
struct ScannerConfig {
  std::string device;          ///< serial device path, or "tcp://host:port" (LAN SCPI socket); not checked until connect
  int baud = 115200;           ///< bit rate, one of kSerialBaudRates (serial devices only)
  double nplc = 10.0;          ///< integration time in power-line cycles, one of kScannerNplcChoices
  double mains_hz = 50.0;      ///< mains frequency, Hz (50 or 60)
  double settle_ms = 20.0;     ///< relay settling per channel, ms
  std::vector<int> channels;   ///< scan list, ascending; every channel the plan reads is in it; each exists on the scanner
};

/// Optional positioner (turntable) that sets the input-axis angle of all fixtures.
struct PositionerConfig {
  std::string device;                 ///< serial device path or "tcp://host:port"; not checked until connect
  int baud = 9600;                    ///< bit rate, one of kSerialBaudRates (serial devices only)
  double settle_s = 2.0;              ///< time to move to a new angle and settle, s
  std::vector<double> positions_deg;  ///< angles visited in this order on every sample, degrees
};

/// One device (accelerometer) under test.
struct DeviceSpec {
  std::string serial;                 ///< unique serial number
  std::string model;                  ///< model / part number
  std::string lot;                    ///< production lot
  int output_channel = 0;             ///< scanner channel reading the voltage across load_ohm
  std::optional<int> temp_channel;    ///< scanner channel of the device's internal temperature sensor
  double load_ohm = 0.0;              ///< precision load resistor: output_ma = volts / load_ohm · 1000
  std::vector<double> positions_deg;  ///< angles of the input axis at which it is read, degrees
};

/// How a run heals and when it gives up (section [recovery], docs/plan.md).
struct RecoveryConfig {
  /// A suspended run resumes only after every condition held clear this long, s.
  double clear_for_s = 60.0;
  /// More suspensions than this within any hour of run time abort the run.
  int max_suspensions_per_hour = 5;
  /// A suspension that has not cleared after this long aborts the run, s
  /// (default: safe_state.safe_hold_s, when the chamber is stopped anyway).
  double recover_within_s = 600.0;
  /// Reconnect attempts of a lost instrument link: the first at once, then
  /// after reconnect_min_s, doubling up to reconnect_max_s between attempts, s.
  double reconnect_min_s = 2.0;
  double reconnect_max_s = 60.0;
  /// A channel whose reading is faulted (overload, out of range) is read again
  /// on its own this many times before it is recorded as missing.
  int channel_retries = 1;
};

/// Compensation-fit settings (section [fit]).
struct FitConfig {
  double t_ref_c = 25.0;       ///< reference temperature T_ref of the polynomials, °C
  int max_bias_order = 3;      ///< highest power n in K0(T) = Σ b_k (T − T_ref)^k
  int max_sf_order = 2;        ///< highest power m in K1(T) = K1_ref (1 + Σ s_k (T − T_ref)^k)
  bool use_lag = false;        ///< fit a first-order thermal lag τ
  bool use_hysteresis = false; ///< fit a heating/cooling hysteresis term
  /// White noise of each temperature reading the fit uses (device sensor or fixture probe),
  /// °C rms, propagated into the σ (docs/fit-json.md "Uncertainties"); ≥ 0.
  double temp_noise_c = 0.01;
};

/// Thermal-training settings (section [training]).
struct TrainingConfig {
  int max_cycles = 10;                 ///< stop after this many cycles even if not settled
  int last_n = 3;                      ///< settled when the last N cycles agree within the limits
  double bias_spread_limit_ug = 10.0;  ///< max spread of bias at T_ref over the last N cycles, µg
  double sf_spread_limit_ppm = 10.0;   ///< max spread of scale factor at T_ref over the last N, ppm
  /// true: end the run (normally, chamber to its safe state) after the cycle
  /// at which every unit has settled; false: run the profile on (up to
  /// max_cycles), recording every decision. Spread = sample std-dev (docs/training.md).
  bool stop_early = true;
  int bias_order = 2;                  ///< fixed n of the per-cycle fit K0(T), 0..3
  int sf_order = 1;                    ///< fixed m of the per-cycle fit K1(T), 0..2
};

/// Verdict limits per device (section [acceptance]).
struct AcceptanceLimits {
  double max_abs_bias_mg = 5.0;         ///< |K0(T_ref)|, mg
  double max_bias_tc_ug_per_c = 50.0;   ///< |b_1|, µg/°C
  double max_sf_tc_ppm_per_c = 300.0;   ///< |s_1|, ppm/°C
  double max_residual_ug = 20.0;        ///< rms residual after compensation, µg
  double max_noise_ug = 20.0;           ///< per-reading noise on soaks, µg rms
};

/// Inputs of the covariance plan check (section [check]).
struct CheckConfig {
  double noise_ug = 5.0;            ///< assumed per-reading output noise, µg rms
  double temp_noise_c = 0.01;       ///< assumed temperature-reading noise, °C rms
  double residual_limit_ug = 2.0;   ///< largest acceptable predicted compensation error, µg
};

/// A validated, normalised plan: all defaults filled in, paths resolved.
struct Plan {
  std::filesystem::path path;   ///< the file it was read from
  std::string source_text;      ///< the file's text as read (snapshot stored with the run)

  std::string station_id;
  std::string operator_name;
  ChamberLink chamber;
  ScannerConfig scanner;
  std::optional<PositionerConfig> positioner;
  std::vector<DeviceSpec> devices;
  std::optional<int> fixture_channel;  ///< fixture temperature sensor channel
  thermal::ProfileSpec profile;
  double interval_s = 10.0;            ///< sampling interval, s (absolute deadlines)
  thermal::ThermalLimits limits;
  thermal::ControlMode control_mode = thermal::ControlMode::cascade;
  thermal::SafeStateSpec safe_state;
  RecoveryConfig recovery;
  FitConfig fit;
  std::optional<TrainingConfig> training;
  std::optional<AcceptanceLimits> acceptance;
  std::optional<CheckConfig> check;
};

/// One problem found in a plan.
struct PlanError {
  std::string file;     ///< plan path as given
  int line = 0;         ///< 1-based; 0 when no position applies (e.g. file unreadable)
  int column = 0;       ///< 1-based; 0 when unknown
  std::string key;      ///< dotted path, e.g. "devices[2].load_ohm"; empty for syntax errors
  std::string message;  ///< what was expected (type, unit, range) and what was found
};

/// Either a Plan or the non-empty list of every error found (sorted by line).
struct PlanLoadResult {
  std::optional<Plan> plan;
  std::vector<PlanError> errors;
  bool ok() const { return plan.has_value(); }
};

struct PlanLoadOptions {
  /// Where a bare register-map name ("watlow-f4t") is looked up as
  /// <dir>/<name>.toml. Empty: default_register_map_dir().
  std::filesystem::path register_map_dir;
};

/// <repo>/thermal/register-maps (from the ATS_SOURCE_DIR build definition),
/// or the ATS_REGISTER_MAP_DIR environment variable when set.
std::filesystem::path default_register_map_dir();

/// Where a bare chamber protocol name ("espec-p300") is looked up as
/// <dir>/<name>.toml: <repo>/thermal/protocols, or ATS_PROTOCOL_DIR when set.
std::filesystem::path default_protocol_dir();

/// Read and validate the plan at `path`. Never throws for bad input: a file that
/// is not a regular file of at most 1 MiB (input::kMaxConfigFileBytes; a directory,
/// /dev/zero, a FIFO),
/// text that is not UTF-8 or holds a control character, a TOML syntax error, a wrong
/// type, a value out of range, an unknown key or an inconsistent combination all
/// become PlanErrors, and all of them are collected (a text or syntax error stops at
/// that one). Every error of a file that could be read has a line and column;
/// messages are one printable line (raw text quoted from the file is escaped).
PlanLoadResult load_plan(const std::filesystem::path& path, const PlanLoadOptions& options = {});

/// Same as load_plan() for text already in memory (from the text check on); `path`
/// names it in errors and relative register-map paths are resolved against its directory.
PlanLoadResult load_plan_text(const std::string& text, const std::filesystem::path& path,
                              const PlanLoadOptions& options = {});

/// Duration of one sample, s: for every position, move and settle, then scan
/// every channel once.
///
///   t_scan   = channels · (nplc / mains_hz + settle_ms / 1000)
///   t_sample = P · t_scan + (P > 1 ? P · settle_s : 0)        P = number of positioner angles
///
/// A sampling interval shorter than t_sample is infeasible (load_plan reports it).
double scan_duration_s(const Plan& plan);

/// "file:line:col: key: message" (position and key parts left out when absent).
std::string format_plan_error(const PlanError& error);

}  // namespace ats::station
