// station_file.hpp — the station file (station.toml): which station this machine is,
// the instruments it owns with their asset numbers, serials and calibration due dates,
// and what each provides (docs/instruments.md "The station file").
//
//   [station]
//   id = "ST-01"
//
//   [[instrument]]
//   role = "scanner"                  # scanner | positioner | chamber
//   asset = "AT-0042"                 # the test floor's asset number
//   serial = "MY59001234"             # as the instrument reports it (*IDN? third field)
//   model = "DAQ970A"                 # optional, for people
//   calibration_due = 2027-03-31      # the last day the calibration is valid (TOML date)
//   channels = [101, 102, 103, 104]   # optional: scanner channels it provides
//   sensors = ["air"]                 # optional: sensors it provides (names)
//
//   [central]                         # read by `ats sync` (central_config), allowed here
//
// The file is read with the project's input rules (a regular file, at most 1 MiB, UTF-8
// without control characters) and every error carries file:line:column like the plan's.
//
// Calibration state on a day D (a calendar date of the station):
//     expired   D > calibration_due
//     due soon  0 ≤ calibration_due − D ≤ kCalibrationWarningDays   ("due in N days")
//     ok        otherwise
// An instrument past its due date refuses a run (ats run) unless the run is started with
// --allow-expired-calibration.
#pragma once

#include "ats/station/plan/plan.hpp"

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ats::station {

/// Days before the due date from which `ats station check` says "due in N days".
inline constexpr int kCalibrationWarningDays = 30;

struct StationInstrument {
  std::string role;    ///< "scanner", "positioner" or "chamber"
  std::string asset;   ///< asset number (required)
  std::string serial;  ///< serial as the instrument reports it ("" when not given)
  std::string model;   ///< free text ("" when not given)
  std::chrono::year_month_day calibration_due{};  ///< last valid day
  std::vector<int> channels;         ///< scanner channels it provides
  std::vector<std::string> sensors;  ///< sensors it provides
  int line = 0;                      ///< line of its [[instrument]] header, for messages
};

struct StationFile {
  std::filesystem::path path;
  std::string station_id;  ///< [station] id ("" when the file has no [station])
  std::vector<StationInstrument> instruments;
};

/// Either the file or the non-empty list of every error (sorted by line), as PlanError
/// (file, line, column, key, message; format_plan_error prints them).
struct StationLoadResult {
  std::optional<StationFile> station;
  std::vector<PlanError> errors;
  bool ok() const { return station.has_value(); }
};

/// Read `path`. Errors: the file cannot be read (not a regular file, over 1 MiB), text
/// that is not UTF-8 or has control characters, TOML syntax, a missing or mistyped key,
/// an unknown key (with the nearest allowed spelling), a role not in the list, a date
/// that is not a calendar date, two instruments with the same asset number.
StationLoadResult load_station_file(const std::filesystem::path& path);
/// The same from text already read (`path` names it in messages).
StationLoadResult load_station_text(const std::string& text, const std::filesystem::path& path);

/// Where the station file is: `given` when not empty, else $ATS_STATION_CONFIG when set,
/// else ./station.toml when it exists, else /etc/ats/station.toml when it exists, else ""
/// (no station file: nothing to check).
std::filesystem::path find_station_file(const std::string& given);

enum class CalibrationState { ok, due_soon, expired };

/// calibration_due − today, days (negative once expired).
int days_until_due(const StationInstrument& instrument, std::chrono::year_month_day today);
CalibrationState calibration_state(const StationInstrument& instrument, std::chrono::year_month_day today);
/// "ok", "due in 12 days", "due today", "expired 3 days ago".
std::string describe_calibration(const StationInstrument& instrument, std::chrono::year_month_day today);
/// "YYYY-MM-DD".
std::string date_text(std::chrono::year_month_day day);
/// The station's calendar date now (local time).
std::chrono::year_month_day local_today();

/// The serial field of an identity "maker,model,serial,firmware" (the third field,
/// trimmed); "" when the identity does not have four fields.
std::string identity_serial(const std::string& identity);

/// How a connected instrument was matched to the station file.
struct InstrumentMatch {
  const StationInstrument* instrument = nullptr;  ///< null: no instrument of the file
  std::string matched_by = "none";                ///< "serial", "role" or "none"
  std::string note;  ///< why the match is not by serial (for the operator), "" when it is
};

/// The station file's instrument for a connected `role` whose identity reports
/// `reported_serial` ("" when it reports none): the one of that role with that serial;
/// else, when the file has exactly one of that role, that one (matched by role, with a
/// note saying the serial does not match); else none (with a note when the file has
/// several of that role and none has the serial).
InstrumentMatch match_instrument(const StationFile& file, const std::string& role, const std::string& reported_serial);

}  // namespace ats::station
