// run_report_parts.hpp — pieces of the run report shared by its source files (private).
#pragma once

#include "ats/db/records.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/reports/run_report.hpp"
#include "ats/reports/run_report_model.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ats::reports::detail {

/// One device of the run with everything its sections need.
struct RunDeviceView {
  db::DeviceRecord device;
  db::RunDevice placement;
  std::vector<db::Sample> samples;  ///< by seq
  std::string output_unit;          ///< "mA" after conversion, else the raw unit
  std::vector<ModelInput> inputs;   ///< one per sample, same order
  std::optional<db::FitRecord> fit_record;  ///< the device's current fit when it used this run, else
                                            ///< the newest complete fit that did, else the newest that did
  std::optional<db::RowId> current_fit_id;  ///< the device's current fit (db::current_fit), if any
  nlohmann::json fit_doc;                   ///< fit_record's result_json parsed (null when unreadable)
  std::optional<fit::FitResult> fit;        ///< parsed fit_record (nullopt when it did not parse)
  std::string fit_error;                    ///< why fit is missing although fit_record exists
  std::vector<ModelPoint> model;            ///< evaluate_fit(*fit, inputs) when fit is set
};

/// Output of one sample in mA (V through the load resistor, or mA as read); the raw
/// value otherwise.
double output_of(const db::Sample& s, const db::RunDevice& placement);
/// "mA" when output_of converts, else the raw unit.
std::string output_unit_of(const db::Sample& s, const db::RunDevice& placement);

/// Charts of one device: output vs temperature per angle (+ model), residuals vs time.
void add_device_charts(HtmlPage& page, const RunDeviceView& d, db::RowId run_id, const RunReportOptions& options);

/// "hh:mm:ss" for a run time in seconds.
std::string format_run_time(double time_s);

}  // namespace ats::reports::detail
