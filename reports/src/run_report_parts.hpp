// run_report_parts.hpp — pieces of the run report shared by its source files (private).
#pragma once

#include "ats/db/records.hpp"
#include "ats/db/run_instruments.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/reports/run_report.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/reports/run_report_verdict.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ats::reports::detail {

/// One device of the run with everything its sections need.
struct RunDeviceView {
  db::DeviceRecord device;
  db::RunDevice placement;
  std::vector<db::Sample> samples;  ///< by seq: one reading of this device each
  std::string output_unit;          ///< "mA" after conversion, else the raw unit
  std::vector<ModelInput> inputs;   ///< one per reading, same order
  std::optional<db::FitRecord> fit_record;  ///< the device's current fit when it used this run, else
                                            ///< the newest complete fit that did, else the newest that did
  std::optional<db::RowId> current_fit_id;  ///< the device's current fit (db::current_fit), if any
  nlohmann::json fit_doc;                   ///< fit_record's result_json parsed (null when unreadable)
  std::optional<fit::FitResult> fit;        ///< parsed fit_record (nullopt when it did not parse)
  std::string fit_error;                    ///< why fit is missing although fit_record exists
  std::vector<ModelPoint> model;            ///< evaluate_fit(*fit, inputs) when fit is set
};

/// Everything about the run the sections read.
struct RunView {
  db::RunRecord run;
  std::vector<RunDeviceView> devices;
  std::vector<db::ChamberLogEntry> chamber_log;
  std::vector<db::EventRecord> events;
  std::vector<db::RunInstrument> instruments;  ///< run_instruments, in the order recorded
  PlanLimits limits;
};

/// Colours shared by the charts: the thermal branch of a reading, fitted curves, bands.
inline constexpr const char* kHeatingColor = "#d62728";
inline constexpr const char* kCoolingColor = "#1f77b4";
inline constexpr const char* kSoakColor = "#7f7f7f";
inline constexpr const char* kModelColor = "#111111";
inline constexpr const char* kAcceptanceBand = "rgba(44,160,44,0.13)";
inline constexpr const char* kLimitLine = "#cf222e";

/// Output of one sample in mA (V through the load resistor, or mA as read); the raw
/// value otherwise.
double output_of(const db::Sample& s, const db::RunDevice& placement);
/// "mA" when output_of converts, else the raw unit.
std::string output_unit_of(const db::Sample& s, const db::RunDevice& placement);

/// The profile: setpoint, air, product and each device's temperature against time, the
/// plan's temperature limits as lines, and markers for segments, cycles, pauses,
/// suspensions, resumes, faults, limit clips and readings beyond the DUT limits
/// (run_report_profile.cpp).
void add_profile_section(HtmlPage& page, const RunView& view, const RunReportOptions& options);

/// Per device: bias error and scale-factor error against temperature (heating / cooling /
/// soak in their colours, the fitted curve), firmware and full-model residual against
/// temperature with the acceptance band; without a fit the raw outputs per angle
/// (run_report_device.cpp).
void add_device_charts(HtmlPage& page, const RunDeviceView& d, const RunView& view, const RunReportOptions& options);

/// Training runs: bias and scale factor at T_ref per cycle per device with the settling
/// band, and the per-cycle decisions (run_report_training.cpp). Nothing for other runs.
void add_training_section(HtmlPage& page, const RunView& view);

/// The verdict table (each check's measured value and limit as the station stored them),
/// the plan's limits and the stored fit against [acceptance] (run_report_sections.cpp).
void add_verdict_section(HtmlPage& page, const RunView& view);
/// The coefficients of every device's fit in display units, value ± σ (run_report_sections.cpp).
void add_fit_section(HtmlPage& page, const RunView& view);
/// Every event: time since start, kind, message (run_report_sections.cpp).
void add_events_section(HtmlPage& page, const RunView& view);
/// The instruments table (run_instruments): role, identity as reported, endpoint, asset,
/// calibration due and state (expired red, allowed expired amber), how it was matched;
/// a line saying so when the run recorded none (runs before schema v6, imports).
void add_instruments_table(HtmlPage& page, const RunView& view);

/// j[key] when j is an object that has it, else a null JSON value.
const nlohmann::json& member_of(const nlohmann::json& j, const char* key);

/// "3 (bias_sf_lag_hyst, current)" / "2 (…, not the current fit 5)" / "4 (…, incomplete)":
/// which fit the report shows and whether it is the device's current fit (db::current_fit).
std::string fit_label(const RunDeviceView& d);

/// The firmware residual stored with the fit (fit JSON "firmware_residual", docs/fit-json.md)
/// in words. Never recomputed here: the number the fit stored and [acceptance] judged.
struct FirmwareResidualShown {
  std::string rms_max;       ///< "6.1 / 21 µg", or "none" / "not stored"
  std::string format;        ///< "format 2: K0, K1, h" ("" when none)
  std::string other_format;  ///< "format 1: 18 / 37 µg" when both formats are stored, else ""
  std::string reason;        ///< why there is none ("" when there is one)
};
FirmwareResidualShown firmware_residual_shown(const nlohmann::json& fit_doc);
/// "6.1 / 21 µg (format 2: K0, K1, h; format 1: 18 / 37 µg)", or "none: <reason>".
std::string firmware_residual_text(const nlohmann::json& fit_doc);

/// "hh:mm:ss" for a run time in seconds.
std::string format_run_time(double time_s);

}  // namespace ats::reports::detail
