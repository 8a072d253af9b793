// records.hpp — plain data types stored in and read from the ATS database.
//
// Units are in the field names (time_s, *_temp_c, position_deg). Times of day
// are UTC ISO-8601 text ("2026-12-13T18:20:00.123Z"); run-relative times are
// seconds since the run started (time_s).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ats::db {

using RowId = std::int64_t;

// ---- runs -------------------------------------------------------------------

/// Lifecycle of a run as stored in runs.status.
///   running     — started, samples are being written (or the station crashed
///                 and nobody has closed it yet);
///   completed   — the plan ran to its end;
///   aborted     — stopped on purpose (operator or a fault the engine handled);
///   interrupted — found still `running` after a restart (power loss, crash).
enum class RunStatus { running, completed, aborted, interrupted };

std::string_view to_string(RunStatus s);
/// Parse "running" / "completed" / "aborted" / "interrupted"; nullopt otherwise.
std::optional<RunStatus> parse_run_status(std::string_view text);

/// What the caller provides to create a run. Empty started_at_utc means "now".
struct NewRun {
  std::string station;           ///< station name, upserted; empty = no station
  std::string operator_name;
  std::string plan_path;         ///< where the plan was read from
  std::string plan_toml;         ///< full snapshot of the plan text as run
  std::string software_version;  ///< empty = this build's ATS_SOFTWARE_VERSION
  std::string started_at_utc;    ///< ISO-8601 UTC; empty = utc_now_iso8601()
  std::string notes;
};

struct RunRef {
  RowId id = 0;
  std::string guid;  ///< RFC 4122 version 4, lowercase "xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx"
};

struct RunRecord {
  RowId id = 0;
  std::string guid;
  std::optional<RowId> station_id;
  std::string station;  ///< station name, "" when none
  std::string operator_name;
  std::string plan_path;
  std::string plan_toml;
  RunStatus status = RunStatus::running;
  std::string software_version;
  std::string started_at_utc;
  std::optional<std::string> ended_at_utc;
  std::string notes;
};

// ---- devices ----------------------------------------------------------------

struct DeviceInfo {
  std::string serial;  ///< unique over the whole database
  std::string model;
  std::string lot;     ///< lot name, upserted; empty = no lot
};

struct DeviceRecord {
  RowId id = 0;
  std::string serial;
  std::string model;
  std::optional<RowId> lot_id;
  std::string lot;
};

/// A device taking part in a run, with where it sat.
struct RunDevice {
  RowId run_id = 0;
  RowId device_id = 0;
  std::optional<std::int64_t> slot;     ///< fixture position
  std::optional<std::int64_t> channel;  ///< scanner channel, e.g. 101
  std::optional<double> load_ohm;       ///< precision load resistor, ohm
};

// ---- events -----------------------------------------------------------------

/// events.kind. Stored as the text in parentheses.
enum class EventKind {
  state,            ///< ("state")    run-engine state change, e.g. "soak → ramp"
  fault,            ///< ("fault")    a failure the engine saw (timeout, out of limits)
  operator_action,  ///< ("operator") something an operator did (pause, abort, note)
  training,         ///< ("training") thermal-training decision (cycle settled, …)
  info,             ///< ("info")
  warning,          ///< ("warning")
};
std::string_view to_string(EventKind k);
std::optional<EventKind> parse_event_kind(std::string_view text);

struct NewEvent {
  RowId run_id = 0;
  double time_s = 0.0;      ///< since run start, s
  EventKind kind = EventKind::info;
  std::string message;      ///< one line for people
  std::string detail_json;  ///< optional JSON object; empty = NULL
};

struct EventRecord {
  RowId id = 0;
  RowId run_id = 0;
  double time_s = 0.0;
  EventKind kind = EventKind::info;
  std::string message;
  std::string detail_json;  ///< "" when NULL
  std::string created_at_utc;
};

// ---- samples ----------------------------------------------------------------

/// One device reading (one row of `samples`).
/// seq is numbered PER RUN, strictly increasing in the order readings were
/// taken, across all devices of the run (device 1 reading seq 10, device 2 seq
/// 11, …). (run_id, seq) is the primary key.
struct Sample {
  RowId run_id = 0;
  RowId device_id = 0;
  std::int64_t seq = 0;
  double time_s = 0.0;        ///< since run start, s
  std::int32_t cycle = 0;     ///< thermal cycle index (training), 0-based
  std::int32_t segment = 0;   ///< plan segment index, 0-based
  /// Chamber setpoint and air, degC; NaN where the store holds none (a CSV import
  /// without those columns, or a sample the station took without a chamber reading:
  /// SQLite stores a NaN as NULL), never a made-up 0.0.
  double setpoint_c = 0.0;
  double air_temp_c = 0.0;
  std::optional<double> fixture_temp_c;  ///< fixture / case, degC
  std::optional<double> dut_temp_c;      ///< device internal sensor, degC
  double position_deg = 0.0;  ///< positioner angle theta, deg (a_i = cos theta)
  double raw_value = 0.0;     ///< reading in raw_unit
  std::string raw_unit = "V"; ///< e.g. "V" (across the load resistor), "mA"
};

/// One chamber reading for the profile plot (one row of `chamber_log`).
struct ChamberLogEntry {
  RowId run_id = 0;
  double time_s = 0.0;  ///< since run start, s; unique per run
  std::optional<double> setpoint_c;
  std::optional<double> air_temp_c;
  std::optional<double> product_temp_c;  ///< fixture / product probe, degC
};

/// Where a run's samples end: for resuming after a crash.
struct SamplePosition {
  std::int64_t seq = 0;  ///< largest committed seq of the run
  double time_s = 0.0;   ///< its time_s
};

// ---- fits, coefficients, parameters ----------------------------------------

struct NewFit {
  std::string model;             ///< model name, e.g. "poly3_bias_sf"
  std::string result_json;       ///< full fit results, must be valid JSON
  std::string software_version;  ///< empty = this build's version
  std::string created_at_utc;    ///< empty = now
  std::optional<RowId> device_id;  ///< the device this fit describes (one fit per device)
  std::string request_key{};       ///< what the fit was made from (fits.request_key); "" = NULL
  bool incomplete = false;         ///< a run it used was neither completed nor imported
};

struct FitRecord {
  RowId id = 0;
  std::string model;
  std::string result_json;
  std::string software_version;
  std::string created_at_utc;
  std::optional<RowId> device_id;  ///< NULL only for fits stored by schema v1
  std::string request_key{};       ///< "" when NULL (fits stored before schema v5)
  bool incomplete = false;         ///< see NewFit
  std::optional<double> temp_min_c{}, temp_max_c{};  ///< calibrated range (result_json temp_range_c), °C
};

struct NewCoefficientSet {
  RowId fit_id = 0;
  RowId device_id = 0;
  std::string format;  ///< blob layout name, e.g. "ats-coef-v1"
  std::string blob;    ///< bytes as stored (std::string holds arbitrary bytes)
  std::string exported_by;
  std::string exported_at_utc;  ///< empty = now
  std::optional<std::uint32_t> crc32;  ///< CRC-32 carried by the blob, when it has one
  std::string output_path;             ///< file written, "" = stdout
};

struct CoefficientSetRecord {
  RowId id = 0;
  RowId fit_id = 0;
  RowId device_id = 0;
  std::string format;
  std::string blob;
  std::string exported_by;
  std::string exported_at_utc;
  std::optional<std::uint32_t> crc32;
  std::string output_path;
};

/// One fitted parameter of one device in one run (row of run_parameters).
/// Names used by ATS: bias_tref_g, sf_tref (unit per g), bias_tc_g_per_c, …
struct RunParameter {
  RowId run_id = 0;
  RowId device_id = 0;
  std::string name;
  double value = 0.0;
  std::optional<double> sigma;  ///< 1-sigma, same unit as value
  std::string unit;
  std::optional<RowId> fit_id;  ///< the fit that produced it
};

}  // namespace ats::db
