// run_report_instruments.cpp — the run report's instruments table (run_report_parts.hpp).
#include "run_report_parts.hpp"

namespace ats::reports::detail {

void add_instruments_table(HtmlPage& page, const RunView& view) {
  if (view.instruments.empty()) {
    page.add_paragraph("Instruments: none recorded with this run (recorded by `ats run` from schema v6 on; imported "
                       "runs have none).");
    return;
  }
  HtmlTable t{{"role", "identity (as reported)", "endpoint", "asset", "serial", "calibration due", "calibration",
               "matched by", "recorded at (s)"},
              {},
              "Instruments",
              {}};
  t.numeric_columns = {8};
  for (const auto& i : view.instruments) {
    std::string cal = i.calibration;
    std::string tone;
    if (i.calibration == "expired") {
      tone = i.expired_allowed ? "warn" : "fail";
      if (i.expired_allowed) cal += " (allowed by --allow-expired-calibration)";
    }
    std::string serial = i.serial.value_or("—");
    if (i.asset_serial && i.serial && *i.asset_serial != *i.serial) serial += " (station file: " + *i.asset_serial + ")";
    t.rows.push_back({i.role, i.identity.empty() ? "— (the protocol has no identity query)" : i.identity, i.endpoint,
                      i.asset.value_or("—"), serial, i.calibration_due.value_or("—"), cal, i.matched_by,
                      format_number(i.time_s)});
    t.row_tones.push_back(tone);
  }
  page.add_table(std::move(t));
}

}  // namespace ats::reports::detail
