// run_report_test.cpp — the run report from a store with known content
// (run_report_test_db.hpp): sections, data, model curve, residuals, verdicts, events.
#include "ats/fit/fit_json.hpp"
#include "ats/reports/run_report.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/reports/run_report_verdict.hpp"
#include "run_report_test_db.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace ats::reports {
namespace {

using testing::kK1_ma_per_g;
using testing::make_test_run;
using testing::model_output_ma;
using testing::TempStore;

/// The page's chart specs (the JSON block the page's script reads).
nlohmann::json chart_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"ats-chart-data\">";
  const auto b = html.find(open);
  const auto e = html.find("</script>", b);
  if (b == std::string::npos || e == std::string::npos) return nlohmann::json::array();
  return nlohmann::json::parse(html.substr(b + open.size(), e - b - open.size()));
}

const nlohmann::json* chart(const nlohmann::json& charts, const std::string& id) {
  for (const auto& c : charts)
    if (c["id"] == id) return &c;
  return nullptr;
}

struct Built {
  testing::TestRun run;
  RunReport report;
};

Built build(const TempStore& store, bool with_fit) {
  Built b;
  b.run = make_test_run(store.db_path(), with_fit);
  auto db = db::Database::open(store.db_path()).value();
  auto r = build_run_report(db, b.run.run_id);
  if (!r) throw std::runtime_error(r.error().message);
  b.report = std::move(r.value());
  return b;
}

TEST(RunReport, ShowsEverySectionWithTheRunsData) {
  // GIVEN a completed run with chamber log, samples, events and a fit of SN-T1
  TempStore store;
  const Built b = build(store, true);
  const std::string& html = b.report.html;
  // THEN the page names the run and has each section, the verdict before the charts
  EXPECT_NE(html.find(b.run.guid), std::string::npos);
  std::size_t last = 0;
  for (const char* heading : {">Run<", ">Verdict<", ">Thermal profile<",
                              ">Bias, scale factor and residuals against temperature<", ">Fit<", ">Events<",
                              ">Plan as run<"}) {
    const auto at = html.find(heading);
    EXPECT_NE(at, std::string::npos) << heading;
    EXPECT_GT(at, last) << heading << " out of order";
    last = at;
  }
  EXPECT_NE(html.find("&lt;Ann &amp; Bob&gt;"), std::string::npos);  // operator, escaped
  EXPECT_NE(html.find("Run 1 completed: 2 device(s), station verdict 1 PASS, 1 FAIL; 1 with a fit."),
            std::string::npos);
  EXPECT_EQ(b.report.devices, 2u);
  EXPECT_EQ(b.report.devices_with_fit, 1u);
  // profile + bias, SF and residual charts of the fitted device + 2 raw-output charts of the other
  constexpr std::size_t kCharts = 1 + 3 + 2;
  EXPECT_EQ(b.report.charts, kCharts);
  EXPECT_NE(html.find("data-charts-expected=\"6\""), std::string::npos);
  // and the device without a fit says how to get one
  EXPECT_NE(html.find("No fit stored for this run \u2014 run `ats fit --run " + std::to_string(b.run.run_id)),
            std::string::npos);
}

TEST(RunReport, ProfileChartCarriesTemperaturesLimitsAndEventMarkers) {
  TempStore store;
  const Built b = build(store, true);
  const auto charts = chart_data(b.report.html);
  const auto* p = chart(charts, "profile");
  ASSERT_NE(p, nullptr);
  std::vector<std::string> labels;
  for (const auto& s : (*p)["series"]) labels.push_back(s["label"]);
  EXPECT_EQ(labels, (std::vector<std::string>{"setpoint", "air", "product", "SN-T1 DUT", "SN-T2 DUT"}));
  // x in hours: the last chamber-log entry at 239 × 30 s, the last SN-T2 sample 1 s later
  const auto& x = (*p)["data"][0];
  EXPECT_NEAR(x.back().get<double>(), (239 * 30.0 + 1.0) / 3600.0, 1e-9);
  EXPECT_NEAR((*p)["data"][1][0].get<double>(), -40.0 + 2.0, 1e-9);  // setpoint at t = 0
  // markers: segments, the cycle, the suspension and the pause with their resumes, two clips in one
  std::vector<std::pair<double, std::string>> markers;
  for (const auto& m : (*p)["markers"]) markers.emplace_back(m["x"].get<double>() * 3600.0, m["label"].get<std::string>());
  const std::vector<std::pair<double, std::string>> expected = {
      {0.0, "cycle 1"},       {0.0, "S1 heat"},    {1830.0, "suspended"},       {2000.0, "resume"},
      {2400.0, "pause"},      {3000.0, "resume"},  {6000.0, "S2 soak +70.0 °C"}, {3600.0, "clip \u00d72"}};
  ASSERT_EQ(markers.size(), expected.size());
  // x in hours with 10 significant digits: ~1e-9 h = 4e-6 s
  constexpr double kPrintedTime_s = 1e-5;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(markers[i].first, expected[i].first, kPrintedTime_s) << i;
    EXPECT_EQ(markers[i].second, expected[i].second) << i;
  }
  // the plan's DUT and air limits as lines
  std::vector<std::string> bands;
  for (const auto& band : (*p)["bands"]) bands.push_back(band["label"]);
  EXPECT_EQ(bands, (std::vector<std::string>{"max DUT +72.0 °C", "min DUT -42.0 °C", "max air +75.0 °C",
                                             "min air -45.0 °C"}));
}

/// The non-null value of a row over the heating / cooling / soak series (2..4; 1 is the fit).
double branch_value(const nlohmann::json& c, std::size_t row) {
  for (std::size_t s = 2; s <= 4; ++s)
    if (!c["data"][s][row].is_null()) return c["data"][s][row].get<double>();
  return NAN;
}

// The page writes 10 significant digits: values below 2000 µg / ppm keep 1e-6 of them.
constexpr double kPrintTolerance = 1e-5;

TEST(RunReport, BiasErrorOfReadingsMadeFromTheModelLiesOnTheFittedCurve) {
  TempStore store;
  const Built b = build(store, true);
  const auto charts = chart_data(b.report.html);
  const auto* c = chart(charts, "dev" + std::to_string(b.run.device1) + "-bias-0");
  ASSERT_NE(c, nullptr);
  std::vector<std::string> labels;
  for (const auto& s : (*c)["series"]) labels.push_back(s["label"]);
  EXPECT_EQ(labels, (std::vector<std::string>{"fit", "heating", "cooling", "soak"}));  // no hysteresis in this fit
  const auto& x = (*c)["data"][0];
  ASSERT_EQ(x.size(), 240u);  // every reading, both angles
  EXPECT_TRUE(std::is_sorted(x.begin(), x.end()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = x[i].get<double>();
    // K0(T) − b0 = b1·(T − T_ref), µg; the ramp heats all along (0.92 °C/min)
    EXPECT_NEAR((*c)["data"][1][i].get<double>(), testing::kB1_g_per_c * (t - testing::kTRef_c) * 1e6, kPrintTolerance);
    EXPECT_TRUE((*c)["data"][3][i].is_null() && (*c)["data"][4][i].is_null()) << "row " << i << " not heating";
    EXPECT_NEAR(branch_value(*c, i), (*c)["data"][1][i].get<double>(), kPrintTolerance);
  }
}

TEST(RunReport, ScaleFactorErrorOfReadingsMadeFromTheModelLiesOnTheFittedCurve) {
  TempStore store;
  const Built b = build(store, true);
  const auto charts = chart_data(b.report.html);
  const auto* c = chart(charts, "dev" + std::to_string(b.run.device1) + "-sf-0");
  ASSERT_NE(c, nullptr);
  const auto& x = (*c)["data"][0];
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double curve_ppm = testing::kS1_per_c * (x[i].get<double>() - testing::kTRef_c) * 1e6;
    EXPECT_NEAR((*c)["data"][1][i].get<double>(), curve_ppm, kPrintTolerance);
    EXPECT_NEAR(branch_value(*c, i), curve_ppm, kPrintTolerance);
  }
}

TEST(RunReport, ResidualsOfReadingsMadeFromTheModelAreZeroInsideTheAcceptanceBand) {
  TempStore store;
  const Built b = build(store, true);
  const auto charts = chart_data(b.report.html);
  const auto* c = chart(charts, "dev" + std::to_string(b.run.device1) + "-res-0");
  ASSERT_NE(c, nullptr);
  // the full model's residual per branch; this fit stored no firmware residual: no bin series
  ASSERT_EQ((*c)["series"].size(), 3u);
  EXPECT_EQ((*c)["series"][0]["label"], "full model, heating");
  EXPECT_EQ((*c)["x_label"], "model temperature T (°C, device sensor)");
  // Readings are exact model values through a V ↔ mA round trip: only rounding remains.
  constexpr double kRoundingTolerance_ug = 1e-6;
  std::size_t values = 0;
  for (std::size_t s = 1; s <= 3; ++s)
    for (const auto& v : (*c)["data"][s])
      if (!v.is_null()) {
        EXPECT_NEAR(v.get<double>(), 0.0, kRoundingTolerance_ug);
        ++values;
      }
  EXPECT_EQ(values, 240u);
  ASSERT_GE((*c)["bands"].size(), 1u);
  EXPECT_EQ((*c)["bands"][0]["from"], -20.0);  // plan [acceptance] max_residual_ug
  EXPECT_EQ((*c)["bands"][0]["to"], 20.0);
}

/// SN-T1 fitted again, the new fit storing what `ats fit` stores (docs/fit-json.md): the
/// firmware residual (format 2, with format 1 beside it, and its temperature bins) and the
/// acceptance judged on it. Returns the new fit's id.
db::RowId store_fit_with_firmware_residual(const TempStore& store, const testing::TestRun& run) {
  auto db = db::Database::open(store.db_path()).value();
  auto doc = fit::to_json(testing::known_fit("SN-T1"));
  doc["firmware_residual"] = {{"available", true}, {"format_version", 2}, {"terms", {"K0", "K1", "h"}},
                              {"rms_ug", 6.25}, {"max_abs_ug", 21.5},
                              {"bins", {{{"temp_lo_c", 20.0}, {"temp_hi_c", 25.0}, {"n", 100}, {"rms_ug", 5.5},
                                         {"max_abs_ug", 17.0}},
                                        {{"temp_lo_c", 25.0}, {"temp_hi_c", 30.0}, {"n", 140}, {"rms_ug", 6.75},
                                         {"max_abs_ug", 21.5}}}},
                              {"v1", {{"rms_ug", 18.75}, {"max_abs_ug", 37.5}}},
                              {"v2", {{"rms_ug", 6.25}, {"max_abs_ug", 21.5}}}};
  doc["acceptance"] = {{"overall", "fail"},
                       {"checks",
                        {{{"name", "abs_bias"}, {"status", "pass"}, {"value", 1.0}, {"limit", 5.0}, {"unit", "mg"},
                          {"detail", "|b0| 1 mg"}},
                         {{"name", "residual"}, {"status", "fail"}, {"value", 6.25}, {"limit", 5.0}, {"unit", "ug"},
                          {"detail", "firmware residual (blob format 2: K0, K1, h) rms 6.25 ug (limit 5)"}}}}};
  db::NewFit nf;
  nf.model = "bias_sf_lag_hyst";
  nf.result_json = doc.dump();
  nf.device_id = run.device1;
  const db::RowId runs[] = {run.run_id};
  return db::insert_fit(db, nf, runs).value();
}

TEST(RunReport, AFitWithItsFirmwareResidualShowsTheStoredNumbersFirstAndItsStoredAcceptance) {
  // GIVEN the run fitted again with a fit that stores its firmware residual and acceptance
  TempStore store;
  const testing::TestRun run = make_test_run(store.db_path(), true);
  const std::string fit_id = std::to_string(store_fit_with_firmware_residual(store, run));
  // WHEN the report is built
  auto db = db::Database::open(store.db_path()).value();
  const auto r = build_run_report(db, run.run_id);
  ASSERT_TRUE(r) << r.error().message;
  const std::string& html = r.value().html;
  // THEN it shows the new (current) fit, its stored firmware residual (format 1's beside it)
  // before the full model's residual, and the acceptance numbers as the fit stored them —
  // not judged again on the coefficients (that would give residual 4.5 µg, a pass)
  EXPECT_NE(html.find("<td>fit</td><td class=\"num\">" + fit_id + " (bias_sf_lag_hyst, current)</td>"),
            std::string::npos);
  const auto fw = html.find("<td>firmware residual rms / max</td><td class=\"num\">6.25 / 21.5 µg</td>");
  EXPECT_NE(fw, std::string::npos);
  EXPECT_NE(html.find("<td>firmware blob</td><td class=\"num\">format 2: K0, K1, h</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>other blob format</td><td class=\"num\">format 1: 18.8 / 37.5 µg</td>"), std::string::npos);
  EXPECT_LT(fw, html.find("<td>full-model residual rms / max</td>"));
  EXPECT_NE(html.find("<tr><td>SN-T1 (fit " + fit_id + ")</td><td class=\"num pass\">1 mg</td>"
                      "<td class=\"num fail\">6.25 µg</td></tr>"),
            std::string::npos);
  EXPECT_EQ(html.find("stored without its acceptance"), std::string::npos);
  // and the residual chart draws the stored bins: rms and max |r| at each bin's centre
  const auto charts = chart_data(html);
  const auto* c = chart(charts, "dev" + std::to_string(run.device1) + "-res-0");
  ASSERT_NE(c, nullptr);
  ASSERT_EQ((*c)["series"].size(), 5u);
  EXPECT_EQ((*c)["series"][3]["label"], "firmware (format 2: K0, K1, h), rms per bin");
  std::vector<std::pair<double, double>> rms, max_abs;
  const auto& x = (*c)["data"][0];
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(*c)["data"][4][i].is_null()) rms.emplace_back(x[i], (*c)["data"][4][i]);
    if (!(*c)["data"][5][i].is_null()) max_abs.emplace_back(x[i], (*c)["data"][5][i]);
  }
  EXPECT_EQ(rms, (std::vector<std::pair<double, double>>{{22.5, 5.5}, {27.5, 6.75}}));
  EXPECT_EQ(max_abs, (std::vector<std::pair<double, double>>{{22.5, 17.0}, {27.5, 21.5}}));
}

TEST(RunReport, VerdictTableShowsEachChecksMeasuredValueAndLimit) {
  TempStore store;
  const Built b = build(store, true);
  const std::string& html = b.report.html;
  // SN-T1 stored its values: the limits (the same for every device) head the columns, each
  // cell is the measured value, toned by its status
  EXPECT_NE(html.find("<th class=\"num\">completeness \u2265 99.0 %</th><th class=\"num\">readings outside the temperature band \u2264 0</th>"
                      "<th class=\"num\">|bias| \u2264 5 mg</th>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>SN-T1</td><td class=\"pass\">PASS</td><td class=\"num pass\">99.6 %</td>"
                      "<td class=\"num pass\">0 readings</td><td class=\"num pass\">1.02 mg</td></tr>"),
            std::string::npos);
  // SN-T2's verdict is the older line: statuses only, and the failed check's detail below
  EXPECT_NE(html.find("<tr><td>SN-T2</td><td class=\"fail\">FAIL</td><td class=\"num pass\">pass</td>"
                      "<td class=\"num pass\">pass</td><td class=\"num fail\">fail</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("SN-T2 abs_bias: |b0| 6.1 mg &gt; 5 mg"), std::string::npos);
  EXPECT_NE(html.find("max_abs_bias_mg = 5 mg"), std::string::npos);
  // fit: |b0| = 1 mg ≤ 5 mg passes; |b1| = 20 µg/°C > 10 µg/°C fails; residual 4.5 µg ≤ 20 passes
  EXPECT_NE(html.find("<th class=\"num\">|bias| \u2264 5 mg</th><th class=\"num\">|bias TC| \u2264 10 µg/°C</th>"
                      "<th class=\"num\">rms residual \u2264 20 µg</th>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>SN-T1 (fit 1)</td><td class=\"num pass\">1 mg</td><td class=\"num fail\">20 µg/°C</td>"
                      "<td class=\"num pass\">4.5 µg</td></tr>"),
            std::string::npos);
}

TEST(RunReport, FitTableShowsCoefficientsInDisplayUnitsWithSigma) {
  TempStore store;
  const Built b = build(store, true);
  const std::string& html = b.report.html;
  // b1 = 20 µg/°C ± 0.006 µg/°C (6e-9 g/°C), s1 = 150 ± 0.006 ppm/°C
  EXPECT_NE(html.find("<td>b1</td><td class=\"num\">+20.0000 ± 0.0060 µg/°C</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>s1</td><td class=\"num\">+150.0000 ± 0.0060 ppm/°C</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>b0</td><td class=\"num\">+1000.00 ± 0.20 µg</td>"), std::string::npos);
  // terms not estimated say so in the cell, and why once below the table
  EXPECT_NE(html.find("<td>K2</td><td class=\"num\">undetermined</td>"), std::string::npos);
  EXPECT_NE(html.find("K2 undetermined: 2 orientation(s)"), std::string::npos);
}

TEST(RunReport, EventsTableListsFaultsSuspensionsAndOperatorActionsEscaped) {
  TempStore store;
  const Built b = build(store, false);
  const std::string& html = b.report.html;
  EXPECT_NE(html.find("<tr class=\"fail\"><td>00:30:00</td><td>fault</td><td>sample 60: scanner timeout &lt;ch 101&gt;"),
            std::string::npos);
  EXPECT_NE(html.find("running → suspended: instruments not answering"), std::string::npos);
  EXPECT_NE(html.find("<td>00:40:00</td><td>operator</td><td>pause requested</td>"), std::string::npos);
}

TEST(RunReport, WithoutAFitSaysSoAndStillShowsProfileAndRawOutputs) {
  TempStore store;
  const Built b = build(store, false);
  EXPECT_EQ(b.report.devices_with_fit, 0u);
  EXPECT_NE(b.report.html.find("No fit stored for this run \u2014 run `ats fit --run " +
                               std::to_string(b.run.run_id) + "`. The profile, raw outputs and events are shown."),
            std::string::npos);
  const auto charts = chart_data(b.report.html);
  EXPECT_NE(chart(charts, "profile"), nullptr);
  const auto* c = chart(charts, "dev" + std::to_string(b.run.device1) + "-out-1");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ((*c)["series"].size(), 1u);  // readings only
  EXPECT_EQ(chart(charts, "dev" + std::to_string(b.run.device1) + "-res-0"), nullptr);
  EXPECT_EQ(b.report.charts, 5u);
}

TEST(RunReport, TrainingRunsGetBiasAndScaleFactorPerCycleWithTheSettlingBand) {
  TempStore store;
  const testing::TestRun run = make_test_run(store.db_path(), true);
  testing::add_training_events(store.db_path(), run.run_id);
  auto db = db::Database::open(store.db_path()).value();
  const auto r = build_run_report(db, run.run_id);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r.value().charts, 8u);  // the six above and the two training charts
  const auto charts = chart_data(r.value().html);
  const auto* bias = chart(charts, "training-bias");
  const auto* sf = chart(charts, "training-sf");
  ASSERT_TRUE(bias && sf);
  // about the mean of the last 3 cycles: (1030 + 1012 + 1010)/3 = 1017.33 µg
  const double mean_ug = (1030.0 + 1012.0 + 1010.0) / 3.0;
  const double bias_ug[] = {1000.0, 1030.0, 1012.0, 1010.0};
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR((*bias)["data"][1][k].get<double>(), bias_ug[k] - mean_ug, kPrintTolerance);
  // SF: (1 + p_k)/(1 + mean of the last 3) − 1, ppm; mean of {−20, 5, 0} ppm = −5 ppm
  const double sf_ppm[] = {40.0, -20.0, 5.0, 0.0};
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_NEAR((*sf)["data"][1][k].get<double>(), ((1 + sf_ppm[k] * 1e-6) / (1 - 5e-6) - 1) * 1e6, kPrintTolerance);
  EXPECT_EQ((*bias)["bands"][0]["from"], -11.0);
  EXPECT_EQ((*sf)["bands"][0]["to"], 16.0);
  EXPECT_EQ((*bias)["markers"][0]["label"], "SN-T1 ready");
  EXPECT_EQ((*bias)["markers"][0]["x"], 4.0);
  EXPECT_TRUE((*bias)["x_integer"].get<bool>());
  EXPECT_NE(r.value().html.find("<tr class=\"pass\"><td>SN-T1</td><td>settled</td><td class=\"num\">4</td>"),
            std::string::npos);
}

TEST(RunReport, UnknownRunIsNotFoundNamingTheRunAndFile) {
  TempStore store;
  auto db = db::Database::open(store.db_path()).value();
  auto r = build_run_report(db, 4242);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, db::ErrorCode::not_found);
  EXPECT_NE(r.error().message.find("run 4242 not found in"), std::string::npos);
  EXPECT_NE(r.error().message.find("(it holds no runs)"), std::string::npos);  // the store is empty
}

TEST(FitResultFromJson, ReadsBackWhatToJsonWrote) {
  const fit::FitResult f = testing::known_fit("SN-X");
  auto back = fit_result_from_json(fit::to_json(f));
  ASSERT_TRUE(back) << back.error().message;
  const fit::FitResult& g = back.value();
  EXPECT_EQ(g.t_ref_c, f.t_ref_c);
  EXPECT_EQ(g.temp_min_c, f.temp_min_c);
  EXPECT_EQ(g.temp_max_c, f.temp_max_c);
  ASSERT_EQ(g.bias.size(), 2u);
  EXPECT_EQ(g.bias[1].value, f.bias[1].value);
  EXPECT_EQ(g.k1_ref.value, f.k1_ref.value);
  ASSERT_EQ(g.sf.size(), 1u);
  EXPECT_EQ(g.sf[0].value, f.sf[0].value);
  EXPECT_EQ(g.k2.status, fit::TermStatus::undetermined);
  EXPECT_EQ(g.temperature_source, "device_sensor");
}

TEST(FitResultFromJson, RefusesADocumentWithoutBiasNamingTheField) {
  auto j = fit::to_json(testing::known_fit("SN-X"));
  j.erase("bias");
  auto r = fit_result_from_json(j);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("bias"), std::string::npos);
  EXPECT_FALSE(fit_result_from_json_text("{not json"));
}

TEST(ModelTemperatures, CaseLaggedFitsUseTheLaggedCaseTemperature) {
  // GIVEN a fit on the lagged case temperature (τ = 600 s) and a case step 20 → 30 °C
  fit::FitResult f = testing::known_fit("SN-X");
  f.temperature_source = "case_lagged";
  f.tau_s = {"tau", "s", fit::TermStatus::estimated, 600.0, 1.0, ""};
  std::vector<ModelInput> in(3);
  in[0].time_s = 0.0;
  in[0].case_temp_c = 20.0;
  in[1].time_s = 1.0;
  in[1].case_temp_c = 30.0;
  in[2].time_s = 601.0;
  in[2].case_temp_c = 30.0;
  const auto t = model_temperatures(f, in);
  // THEN the element starts in equilibrium and follows the first-order lag:
  //   after the 1 s ramp T ≈ 20 + 10·(1 − (τ/h)(1 − e^{−h/τ})) ≈ 20.0083; one τ later 30 − 9.99·e^{−1}
  EXPECT_DOUBLE_EQ(t[0], 20.0);
  const double t1 = 30.0 - 10.0 * 600.0 * (1.0 - std::exp(-1.0 / 600.0));
  EXPECT_NEAR(t[1], t1, 1e-9);
  EXPECT_NEAR(t[2], 30.0 + (t1 - 30.0) * std::exp(-1.0), 1e-9);
}

TEST(VerdictEvent, ParsesTheStationsVerdictLine) {
  auto v = parse_verdict_event("verdict FAIL  SN-9  completeness pass  abs_bias fail (|b0| 6 mg > 5 mg)  noise not_evaluated");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->overall, "FAIL");
  EXPECT_EQ(v->serial, "SN-9");
  ASSERT_EQ(v->checks.size(), 3u);
  EXPECT_EQ(v->checks[1].status, "fail");
  EXPECT_EQ(v->checks[1].detail, "|b0| 6 mg > 5 mg");
  EXPECT_EQ(v->checks[2].status, "not_evaluated");
  EXPECT_FALSE(parse_verdict_event("verdict computed for 4 device(s)"));
  EXPECT_FALSE(parse_verdict_event("state change"));
}

TEST(PlanLimits, ReadsLimitsAndAcceptanceInFileOrderWithUnits) {
  const PlanLimits l = plan_limits_from_toml(testing::kPlanToml);
  ASSERT_TRUE(l.error.empty()) << l.error;
  ASSERT_EQ(l.limits.size(), 8u);
  EXPECT_EQ(l.limits[0].key, "min_air_temp_c");
  EXPECT_EQ(l.limits[0].unit, "°C");
  EXPECT_EQ(l.limits[2].unit, "°C/min");
  EXPECT_EQ(l.find("acceptance", "max_bias_tc_ug_per_c"), 10.0);
  EXPECT_NE(plan_limits_from_toml("[limits\nx=1").error.find("plan snapshot:1:"), std::string::npos);
}

}  // namespace
}  // namespace ats::reports
