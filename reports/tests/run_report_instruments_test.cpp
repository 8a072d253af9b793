// run_report_instruments_test.cpp — the run report's instruments table from the rows
// ats run stores in run_instruments: what each instrument reported, where, its asset
// and calibration, an expired one red and one allowed by the flag amber.
#include "ats/db/run_instruments.hpp"
#include "ats/test/run_instruments.hpp"
#include "ats/reports/run_report.hpp"
#include "run_report_test_db.hpp"

#include <gtest/gtest.h>

#include <string>

namespace ats::reports {
namespace run_report_instruments_test {

using testing::make_test_run;
using testing::TempStore;

/// The HTML table row (<tr …>…</tr>) that holds `text`, "" when none does.
std::string row_with(const std::string& html, const std::string& text) {
  const auto at = html.find(text);
  if (at == std::string::npos) return "";
  const auto b = html.rfind("<tr", at);
  const auto e = html.find("</tr>", at);
  return html.substr(b, e - b);
}

TEST(RunReportInstruments, TheTableShowsEachInstrumentAsReportedWithItsAssetAndCalibration) {
  TempStore store;
  const auto run = make_test_run(store.db_path(), false);
  auto db = db::Database::open(store.db_path()).value();
  ASSERT_TRUE(db::add_run_instrument(db, test::expired_scanner_row(run.run_id)));
  ASSERT_TRUE(db::add_run_instrument(db, test::bare_chamber_row(run.run_id, 0.0)));
  const auto r = build_run_report(db, run.run_id);
  ASSERT_TRUE(r) << r.error().message;
  const std::string& html = r.value().html;
  EXPECT_NE(html.find("Instruments"), std::string::npos);
  const std::string s = row_with(html, "Keysight Technologies,DAQ970A,MY59001234,A.03.02");
  ASSERT_FALSE(s.empty());
  for (const char* cell : {"scpi:/dev/ttyUSB0@9600 8N1", "AT-0042", "MY59001234 (station file: MY59009999)", "2001-02-03",
                           "expired (allowed by --allow-expired-calibration)", ">role<"})
    EXPECT_NE(s.find(cell), std::string::npos) << cell << "\n" << s;
  EXPECT_NE(s.find("warn"), std::string::npos) << "an allowed expired calibration is amber: " << s;
  const std::string c = row_with(html, "tcp://10.0.0.5:502 unit 1");
  EXPECT_NE(c.find("the protocol has no identity query"), std::string::npos) << c;
}

TEST(RunReportInstruments, ARunWithoutInstrumentRowsSaysSo) {
  TempStore store;
  const auto run = make_test_run(store.db_path(), false);
  auto db = db::Database::open(store.db_path()).value();
  const auto r = build_run_report(db, run.run_id);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NE(r.value().html.find("Instruments: none recorded with this run"), std::string::npos);
}

}  // namespace run_report_instruments_test
}  // namespace ats::reports
