// run_report.hpp — `ats report --run ID`: one offline HTML file about one run.
//
// Sections (each built from the database through ats::db public headers):
//  1. Run: id, GUID, station, operator, status, start/end, software, plan path; devices
//     (serial, model, lot, slot, channel, load resistor, samples, fit); instruments
//     (run_instruments: identity as reported, endpoint, asset, calibration).
//  2. Thermal profile: chamber setpoint, air and product temperature (chamber_log) and
//     each device's DUT sensor (or fixture) temperature against time since start (h).
//  3. Per device: output against temperature, one chart per positioner angle, readings
//     as points; with the run's fit, the fitted model K1(T)·(K0(T) + a_i + …) as a line
//     (run_report_model.hpp). Then the residual after compensation
//     (output/K1(T) − K0(T) − a_i, µg) against time. Without a fit that includes this
//     run, a note says "no fit stored for this run — run `ats fit --run ID`" and the raw
//     outputs are still shown.
//  4. Verdict: the station's end-of-run verdict per device as stored in the run's events
//     ("verdict PASS  SN  check status …", see station verdict.hpp), the plan's limits
//     read from the plan snapshot (runs.plan_toml [limits] and [acceptance]), and, when a
//     fit exists, the fit's acceptance as stored with it (|b0|, |b1|, |s1|, the firmware
//     residual rms and noise: the numbers the verdict recorded), or for a fit stored without
//     one its |b0|, |b1|, |s1| and residual rms against [acceptance].
//     The fit shown is the device's current fit when it used this run (the one `ats export`
//     exports), else the newest complete fit that did, else the newest; the devices table
//     says which ("current", "not the current fit N", "incomplete").
//  5. Fit summary per device: first the firmware residual (rms / max of what the exported
//     blob makes a unit deliver, with the other blob format's beside it), then the
//     full-model residual rms, model temperature, T_ref, orders, b_k, K1_ref, s_k, τ, h;
//     and the events table (state changes, faults, operator actions, …).
//  6. The plan snapshot as run (collapsible).
//
// Output unit: readings in V are converted to mA with the run's load resistor
// (output_ma = volts / load_ohm · 1000); readings in mA are used as they are; others
// are shown in their raw unit and cannot be compared with a fit in another unit.
// a_i = input_g when stored (imported runs), else cos(position_deg); a_p = sin θ, a_o = 0.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <cstddef>
#include <string>

namespace ats::reports {

struct RunReportOptions {
  /// Largest number of points per chart series embedded in the page (min/max
  /// decimation beyond, see html_page.hpp). 4000 keeps a 16-device, 8 h run at 1 s
  /// sampling to a few MB while every peak stays visible.
  std::size_t max_points_per_series = 4000;
};

struct RunReport {
  std::string html;                   ///< the whole document
  std::string run_guid;
  std::size_t charts = 0;             ///< charts in the page
  std::size_t devices = 0;            ///< devices of the run
  std::size_t devices_with_fit = 0;   ///< devices whose stored fit includes this run
};

/// Build the run report of `run_id`. Fails with not_found ("run 12 not found in
/// <file>") for an unknown run, or with the store's error when a read fails. A fit whose
/// result_json cannot be read is reported in the page (the device is shown without model).
[[nodiscard]] db::Result<RunReport> build_run_report(db::Database& db, db::RowId run_id, const RunReportOptions& options = {});

}  // namespace ats::reports
