// csv_import.hpp — `ats import`: runs measured elsewhere, brought in from a CSV file.
//
// The format is documented for users in docs/csv-format.md. In short:
//
//   # station: ST-EXT-02            optional metadata lines `# key: value`, before the header
//   # load_ohm: 250                 (needed when the output column is in V)
//   device,time_s,temp_c,input_g,output[mA],case_temp_c
//   SN1001,0,20.01,1,1.300212,20.00
//
// One file is one run (runs.source = 'import', status completed). Mapping of a
// data row to one row of `samples` (run-relative seq = 0, 1, … in file order):
//
//   device          -> device_id (devices.serial, upserted)
//   time_s          -> time_s                 s since run start, >= 0, increasing per device
//   temp_c          -> dut_temp_c             the device's own sensor, degC (with the metadata
//                                             line `# temperature_source: case`: -> fixture_temp_c)
//   input_g         -> input_g                a_i, g
//   output[mA|V]    -> raw_value, raw_unit    the reading as given ('mA' or 'V')
//   case_temp_c     -> fixture_temp_c         NULL when the column is absent
// A file needs temp_c or case_temp_c (or both). With the case temperature only, the fit
// uses it through the lag τ it finds ("case_lagged"); with the device sensor, the sensor.
//   pendulous_g     -> pendulous_g            a_p, g; 0 when the column is absent
//   output_axis_g   -> output_axis_g          a_o, g; 0 when the column is absent
//   position        -> position_deg           degrees; NULL when absent
//   setpoint_c, air_temp_c -> same columns    NULL when absent
//   cycle, segment  -> same columns           0 when absent
//   load_ohm        -> run_devices.load_ohm   per device (constant per device)
//
// For readings in V the load resistor turns them into current,
// output_ma = raw_value / load_ohm · 1000 (DOMAIN.md); it is stored in
// run_devices.load_ohm, from the load_ohm column, else options.load_ohm, else
// the `# load_ohm:` metadata line.
//
// All or nothing: every line is checked before anything is written; then one
// transaction writes stations, lots, devices, the run, run_devices, one event
// and all samples; any failure rolls it back, leaving the store as it was.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::db {

/// Physical sanity limits applied to every row (see docs/csv-format.md).
inline constexpr double kCsvMaxAbsAccelG = 1.5;   ///< |input_g|, |pendulous_g|, |output_axis_g| ≤ this
inline constexpr double kCsvMinTempC = -100.0;    ///< temperatures below are refused
inline constexpr double kCsvMaxTempC = 200.0;     ///< temperatures above are refused
/// time_s ≤ this: one run of 366 days. A thermal run lasts hours to weeks; a larger time
/// is a unit mix-up (ms, µs, epoch seconds) and would push ended_at past any date.
inline constexpr double kCsvMaxTimeS = 366.0 * 86400.0;
/// `# started_at:` years accepted: from the Unix epoch to the last year ATS formats
/// with four digits (a date outside is a typo or a clock that was never set).
inline constexpr int kCsvMinStartYear = 1970;
inline constexpr int kCsvMaxStartYear = 2999;
/// Largest CSV file read, bytes (input::kMaxDataFileBytes, 256 MiB).
inline constexpr std::size_t kCsvMaxFileBytes = std::size_t{256} << 20;
inline constexpr std::size_t kCsvDefaultMaxIssues = 20;  ///< issues listed before "… and N more"

/// What the caller may set on top of (and overriding) the file's metadata lines.
struct CsvImportOptions {
  std::string station;                ///< overrides `# station:`; empty = keep the file's
  std::string lot;                    ///< overrides `# lot:`
  std::string model;                  ///< overrides `# model:`
  std::string operator_name;          ///< overrides `# operator:`
  std::optional<double> load_ohm;     ///< overrides `# load_ohm:` (a load_ohm column wins over both)
  std::size_t max_issues = kCsvDefaultMaxIssues;  ///< issues kept in the result; the count goes on
};

/// One problem found in the file. line is 1-based; 0 = the file as a whole.
/// column is the header name involved ("" when none).
struct CsvIssue {
  std::size_t line = 0;
  std::string column;
  std::string message;  ///< what was expected and what was found
};

/// "FILE:LINE: column 'NAME': MESSAGE" (parts omitted when line is 0 / column empty).
std::string format_csv_issue(std::string_view file, const CsvIssue& issue);

/// Per device, what the file holds.
struct CsvDeviceSummary {
  std::string serial;
  std::int64_t samples = 0;
  double first_time_s = 0.0;
  double last_time_s = 0.0;
  std::optional<double> load_ohm;
};

/// The checked content of a file (no database involved).
struct CsvCheck {
  std::vector<CsvIssue> issues;  ///< the first max_issues problems, in line order
  std::size_t issue_count = 0;   ///< all problems found (may exceed issues.size())
  bool ok() const { return issue_count == 0; }

  // Valid when ok():
  std::vector<std::string> columns;  ///< header names as written
  std::string output_unit;           ///< "mA" or "V"
  /// "device_sensor" (a device-sensor temperature is stored: temp_c) or "case" (only the
  /// case temperature: the fit finds the lag)
  std::string temperature_source;
  std::string station, lot, model, operator_name, started_at_utc, notes;  ///< metadata after options
  std::vector<std::string> comments;      ///< free '#' lines before the header (kept in the snapshot)
  std::vector<CsvDeviceSummary> devices;  ///< in order of first appearance
  std::int64_t rows = 0;                  ///< data rows (= samples to write)
  double last_time_s = 0.0;               ///< largest time_s over all devices
  std::string content_hash;  ///< FNV-1a 64-bit of the file bytes, 16 lowercase hex digits
};

/// Parse and check `text` (the file's bytes). Pure: no I/O. Never throws on bad
/// input; every problem is an issue (prefix the file name with format_csv_issue).
/// The text comes first: bytes that are not UTF-8, and control characters other
/// than TAB and the line ends LF / CRLF, are issues at their line ("character N: …")
/// and nothing else is checked until they are fixed. Text fields (device serials,
/// metadata values) and the text options are one line without TAB.
CsvCheck check_csv(std::string_view text, const CsvImportOptions& options = {});

/// Why an import did not happen.
enum class CsvImportFailure {
  none,
  unreadable,  ///< the file could not be read (issue names it)
  bad_input,   ///< the content has issues; nothing written
  duplicate,   ///< an imported run with the same content hash exists; nothing written
  store,       ///< the database failed (store_error); the transaction was rolled back
};

struct CsvImportResult {
  CsvImportFailure failure = CsvImportFailure::none;
  bool ok() const { return failure == CsvImportFailure::none; }

  CsvCheck check;                    ///< issues for unreadable / bad_input / duplicate; summary when ok
  std::optional<Error> store_error;  ///< for failure == store
  RunRef run;                        ///< the run created (when ok)
  std::optional<RunRef> existing;    ///< the earlier import of the same content (duplicate)
};

/// Read `file` (a regular file of at most kCsvMaxFileBytes, else `unreadable` with
/// the reason: a directory, a device, too large), check it (check_csv) and write it
/// as one new completed run of
/// source 'import' with source_file = file as given, in ONE transaction on `db`
/// (which must not be inside a transaction). The run's plan_toml is a TOML
/// snapshot describing the import (file, content hash, columns, units, options).
/// Refuses (duplicate) a file whose content hash matches an earlier import.
/// On any failure the store is unchanged.
CsvImportResult import_csv(Database& db, const std::filesystem::path& file,
                           const CsvImportOptions& options = {});

/// Same with the bytes already in memory (`file` is what source_file records).
CsvImportResult import_csv_text(Database& db, std::string_view text, const std::string& file,
                                const CsvImportOptions& options = {});

}  // namespace ats::db
