// run_report_test.cpp — the run report from a store with known content
// (run_report_test_db.hpp): sections, data, model curve, residuals, verdicts, events.
#include "ats/fit/fit_json.hpp"
#include "ats/reports/run_report.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/reports/run_report_verdict.hpp"
#include "run_report_test_db.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
  // THEN the page names the run and has each section
  EXPECT_NE(html.find(b.run.guid), std::string::npos);
  for (const char* heading : {">Run<", ">Thermal profile<", ">Outputs against temperature<", ">Verdict<", ">Fit<",
                              ">Events<", ">Plan as run<"})
    EXPECT_NE(html.find(heading), std::string::npos) << heading;
  EXPECT_NE(html.find("&lt;Ann &amp; Bob&gt;"), std::string::npos);  // operator, escaped
  EXPECT_EQ(b.report.devices, 2u);
  EXPECT_EQ(b.report.devices_with_fit, 1u);
  // profile + 2 angles per device + one residual chart for the device with a fit
  constexpr std::size_t kCharts = 1 + 2 * 2 + 1;
  EXPECT_EQ(b.report.charts, kCharts);
  EXPECT_NE(html.find("data-charts-expected=\"6\""), std::string::npos);
  // and the device without a fit says how to get one
  EXPECT_NE(html.find("No fit stored for this run \u2014 run `ats fit --run " + std::to_string(b.run.run_id)),
            std::string::npos);
}

TEST(RunReport, ProfileChartCarriesSetpointAirProductAndDeviceTemperatures) {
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
}

TEST(RunReport, ModelCurveIsTheStoredFitEvaluatedAtEachReadingsTemperature) {
  TempStore store;
  const Built b = build(store, true);
  const auto charts = chart_data(b.report.html);
  const std::string id0 = "dev" + std::to_string(b.run.device1) + "-out-0";  // θ = 0°, a_i = +1 g
  const auto* c = chart(charts, id0);
  ASSERT_NE(c, nullptr);
  ASSERT_EQ((*c)["series"].size(), 2u);
  const auto& x = (*c)["data"][0];
  const auto& raw = (*c)["data"][1];
  const auto& model = (*c)["data"][2];
  ASSERT_EQ(x.size(), 120u);  // every other reading
  // The page writes 10 significant digits: 1.3 mA → 1e-9 mA resolution, so allow 1e-8 mA.
  constexpr double kPrintTolerance_ma = 1e-8;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = x[i].get<double>();
    EXPECT_NEAR(model[i].get<double>(), model_output_ma(t, 1.0), kPrintTolerance_ma);
    EXPECT_NEAR(raw[i].get<double>(), model_output_ma(t, 1.0), kPrintTolerance_ma);
  }
  EXPECT_TRUE(std::is_sorted(x.begin(), x.end()));
}

TEST(RunReport, ResidualAfterCompensationIsZeroForReadingsMadeFromTheModel) {
  TempStore store;
  const Built b = build(store, true);
  const auto charts = chart_data(b.report.html);
  const auto* c = chart(charts, "dev" + std::to_string(b.run.device1) + "-res-0");
  ASSERT_NE(c, nullptr);
  ASSERT_EQ((*c)["series"].size(), 2u);  // one series per angle
  // Readings are exact model values through a V ↔ mA round trip: only rounding remains.
  constexpr double kRoundingTolerance_ug = 1e-6;
  std::size_t values = 0;
  for (std::size_t s = 1; s <= 2; ++s)
    for (const auto& v : (*c)["data"][s])
      if (!v.is_null()) {
        EXPECT_NEAR(v.get<double>(), 0.0, kRoundingTolerance_ug);
        ++values;
      }
  EXPECT_EQ(values, 240u);
}

TEST(RunReport, VerdictTableShowsStoredVerdictsLimitsAndTheFitAgainstAcceptance) {
  TempStore store;
  const Built b = build(store, true);
  const std::string& html = b.report.html;
  EXPECT_NE(html.find("<tr class=\"pass\"><td>SN-T1</td><td>PASS</td>"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"fail\"><td>SN-T2</td><td>FAIL</td>"), std::string::npos);
  EXPECT_NE(html.find("abs_bias: |b0| 6.1 mg &gt; 5 mg"), std::string::npos);
  EXPECT_NE(html.find("<td>max_abs_bias_mg</td><td>5</td><td>mg</td>"), std::string::npos);
  // fit: |b0| = 1 mg ≤ 5 mg passes; |b1| = 20 µg/°C > 10 µg/°C fails; residual 4.5 µg ≤ 20 passes
  // (the device's only fit, fit 1)
  EXPECT_NE(html.find("<td>SN-T1</td><td>1</td><td>abs_bias</td><td>1</td><td>5</td><td>mg</td><td>pass</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>SN-T1</td><td>1</td><td>bias_tc</td><td>20</td><td>10</td><td>µg/°C</td><td>fail</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>SN-T1</td><td>1</td><td>residual</td><td>4.5</td><td>20</td><td>µg</td><td>pass</td>"),
            std::string::npos);
}

TEST(RunReport, AFitWithItsFirmwareResidualShowsItFirstAndItsStoredAcceptanceNumbers) {
  // GIVEN the run fitted again, the new fit storing what `ats fit` stores: the firmware
  // residual and the acceptance judged on it (docs/fit-json.md)
  TempStore store;
  const Built first = build(store, true);
  auto db = db::Database::open(store.db_path()).value();
  auto doc = fit::to_json(testing::known_fit("SN-T1"));
  doc["firmware_residual"] = {{"available", true}, {"format_version", 2}, {"terms", {"K0", "K1", "h"}},
                              {"rms_ug", 6.25}, {"max_abs_ug", 21.5}, {"v1", {{"rms_ug", 18.75}, {"max_abs_ug", 37.5}}},
                              {"v2", {{"rms_ug", 6.25}, {"max_abs_ug", 21.5}}}};
  doc["acceptance"] = {{"overall", "fail"},
                       {"checks",
                        {{{"name", "residual"}, {"status", "fail"}, {"value", 6.25}, {"limit", 5.0}, {"unit", "ug"},
                          {"detail", "firmware residual (blob format 2: K0, K1, h) rms 6.25 ug (limit 5)"}}}}};
  db::NewFit nf;
  nf.model = "bias_sf_lag_hyst";
  nf.result_json = doc.dump();
  nf.device_id = first.run.device1;
  const db::RowId runs[] = {first.run.run_id};
  const db::RowId id = db::insert_fit(db, nf, runs).value();
  // WHEN the report is built THEN it shows the new (current) fit: firmware residual first,
  // with format 1's beside it, then the full model's; the acceptance as stored with the fit
  const auto r = build_run_report(db, first.run.run_id);
  ASSERT_TRUE(r) << r.error().message;
  const std::string& html = r.value().html;
  const std::string fit_id = std::to_string(id);
  EXPECT_NE(html.find("<td>" + fit_id + " (bias_sf_lag_hyst, current)</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>6.25 / 21.5 (format 2: K0, K1, h); format 1: 18.75 / 37.5</td><td>4.5</td>"),
            std::string::npos);
  EXPECT_LT(html.find("firmware residual rms / max"), html.find("full-model residual rms"));
  EXPECT_NE(html.find("<td>SN-T1</td><td>" + fit_id + "</td><td>residual</td><td>6.25</td><td>5</td><td>ug</td>"
                      "<td>fail</td>"),
            std::string::npos);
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

TEST(RunReport, UnknownRunIsNotFoundNamingTheRunAndFile) {
  TempStore store;
  auto db = db::Database::open(store.db_path()).value();
  auto r = build_run_report(db, 4242);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, db::ErrorCode::not_found);
  EXPECT_NE(r.error().message.find("run 4242 not found in"), std::string::npos);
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
  ASSERT_EQ(l.limits.size(), 6u);
  EXPECT_EQ(l.limits[0].key, "min_air_temp_c");
  EXPECT_EQ(l.limits[0].unit, "°C");
  EXPECT_EQ(l.limits[2].unit, "°C/min");
  EXPECT_EQ(l.find("acceptance", "max_bias_tc_ug_per_c"), 10.0);
  EXPECT_NE(plan_limits_from_toml("[limits\nx=1").error.find("plan snapshot:1:"), std::string::npos);
}

}  // namespace
}  // namespace ats::reports
