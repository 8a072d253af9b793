// device_report_test.cpp — a unit's history: runs, parameter charts, repeatability,
// latest coefficients, exported sets.
#include "ats/db/fits.hpp"
#include "ats/reports/device_report.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/test/sample_stats.hpp"
#include "run_report_test_db.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace ats::reports {
namespace {

using testing::TempStore;

/// bias_tref_g of the device's runs: 1000, 1010, 990, 1004, 998 µg (known sample std-devs).
constexpr double kBias_ug[] = {1000.0, 1010.0, 990.0, 1004.0, 998.0};

struct History {
  db::RowId device = 0;
  std::vector<db::RowId> runs;
};

History make_history(const std::filesystem::path& path) {
  History h;
  // The first run (with samples, fit, verdict events) comes from the shared fixture.
  const auto first = testing::make_test_run(path, true);
  h.device = first.device1;
  h.runs.push_back(first.run_id);
  auto db = db::Database::open(path).value();
  for (std::size_t i = 1; i < std::size(kBias_ug); ++i) {
    db::NewRun nr;
    nr.station = "ST-T";
    const auto ref = db::create_run(db, nr).value();
    db::RunDevice rd;
    rd.run_id = ref.id;
    rd.device_id = h.device;
    EXPECT_TRUE(db::add_run_device(db, rd));
    h.runs.push_back(ref.id);
  }
  const db::RowId fit_id = db::fits_for_device(db, h.device).value().back().id;
  std::vector<db::RunParameter> params;
  for (std::size_t i = 0; i < h.runs.size(); ++i) {
    params.push_back({h.runs[i], h.device, "bias_tref_g", kBias_ug[i] * 1e-6, 2e-7, "g", fit_id});
    params.push_back({h.runs[i], h.device, "sf_tref", 1.3 * (1.0 + 1e-6 * static_cast<double>(i)), 3e-7, "mA/g", fit_id});
  }
  EXPECT_TRUE(db::put_run_parameters(db, params));
  db::NewCoefficientSet cs;
  cs.fit_id = fit_id;
  cs.device_id = h.device;
  cs.format = "ats-coef-v1";
  cs.blob = std::string(64, '\x01');
  cs.exported_by = "tester";
  cs.crc32 = 0xDEADBEEFu;
  cs.output_path = "out/SN-T1.bin";
  EXPECT_TRUE(db::insert_coefficient_set(db, cs));
  return h;
}

using test::sample_std;

TEST(DeviceReport, ShowsRunsParameterHistoryRepeatabilityCoefficientsAndExports) {
  // GIVEN five runs of SN-T1 with bias and scale factor at T_ref, a fit and one export
  TempStore store;
  const History h = make_history(store.db_path());
  auto db = db::Database::open(store.db_path()).value();
  // WHEN the device report is built (last N = 3)
  DeviceReportOptions o;
  o.repeatability_last_n = 3;
  auto r = build_device_report(db, "SN-T1", o);
  ASSERT_TRUE(r) << r.error().message;
  const std::string& html = r.value().html;
  // THEN runs, one chart per parameter, and the station's verdict of the first run
  EXPECT_EQ(r.value().runs, 5u);
  EXPECT_EQ(r.value().parameters, 2u);
  EXPECT_EQ(r.value().charts, 2u);
  EXPECT_NE(html.find("id=\"chart-param-0\""), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"pass\"><td>1</td><td>" + std::to_string(h.runs[0]) + "</td>"), std::string::npos);
  // repeatability of bias_tref_g in µg: all five runs and the last three (2 significant digits);
  // the mean to the decimal place of its run-to-run σ (7.4 µg → one decimal)
  const std::string all = format_number(sample_std({1000, 1010, 990, 1004, 998}), 2);
  const std::string last3 = format_number(sample_std({990, 1004, 998}), 2);
  EXPECT_NE(html.find("<td>bias at T_ref (bias_tref_g)</td><td>µg</td><td class=\"num\">5</td><td class=\"num\">1000.4</td>"
                      "<td class=\"num\">" + all + "</td><td class=\"num\">" + last3 + "</td>"),
            std::string::npos)
      << "expected std-devs " << all << " / " << last3;
  // the scale factor reads in ppm of its mean: steps of 1 ppm → std of 0..4 = 1.58 ppm
  EXPECT_NE(html.find("<td>scale factor at T_ref (sf_tref)</td><td>ppm of mean</td><td class=\"num\">5</td>"
                      "<td class=\"num\">1.3000026 mA/g</td><td class=\"num\">" +
                      format_number(sample_std({0, 1, 2, 3, 4}), 2) + "</td>"),
            std::string::npos);
  // latest coefficients with σ in display units and the undetermined K2 flagged
  EXPECT_NE(html.find("<td>K1_ref</td><td class=\"num\">1.30000000 ± 0.00000030</td><td>mA/g</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>b1</td><td class=\"num\">+20.0000 ± 0.0060</td><td>µg/°C</td>"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"warn\"><td>K2</td>"), std::string::npos);
  // the exported set with its CRC
  EXPECT_NE(html.find("<td>ats-coef-v1</td><td>64</td><td>0xDEADBEEF</td><td>tester</td>"), std::string::npos);
}

TEST(DeviceReport, ParameterChartsAreInMicrogAndTheScaleFactorInPpmOfItsMean) {
  TempStore store;
  make_history(store.db_path());
  auto db = db::Database::open(store.db_path()).value();
  auto r = build_device_report(db, "SN-T1");
  ASSERT_TRUE(r);
  EXPECT_NE(r.value().html.find("\"y_label\":\"bias at T_ref (µg)\""), std::string::npos);
  EXPECT_NE(r.value().html.find("[1000,1010,990,1004,998]"), std::string::npos);
  EXPECT_NE(r.value().html.find("\"y_label\":\"scale factor at T_ref (ppm)\""), std::string::npos);
  EXPECT_NE(r.value().html.find("scale factor at T_ref over runs (ppm of the mean 1.3000026 mA/g)"), std::string::npos);
}

TEST(DeviceReport, DeviceWithoutParametersSaysHowToGetThem) {
  TempStore store;
  testing::make_test_run(store.db_path(), false);
  auto db = db::Database::open(store.db_path()).value();
  auto r = build_device_report(db, "SN-T2");
  ASSERT_TRUE(r);
  EXPECT_EQ(r.value().charts, 0u);
  EXPECT_NE(r.value().html.find("run `ats fit --device SN-T2`"), std::string::npos);
  EXPECT_NE(r.value().html.find("No fit stored for this device."), std::string::npos);
}

TEST(DeviceReport, UnknownSerialIsNotFound) {
  TempStore store;
  auto db = db::Database::open(store.db_path()).value();
  auto r = build_device_report(db, "SN-NOPE");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, db::ErrorCode::not_found);
  EXPECT_NE(r.error().message.find("device 'SN-NOPE' not found in"), std::string::npos);
}

}  // namespace
}  // namespace ats::reports
