// html_trend_test.cpp — the trend page renders the I-MR charts, the flagged runs and
// the comparison from the `ats trend --json` documents, escaped and offline.
#include "ats/reports/html_trend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace {

nlohmann::json chart_doc() {
  nlohmann::json d;
  d["parameter"] = "bias_tref_g";
  d["unit"] = "g";
  d["scope"] = "device";
  d["key"] = "SN-<1>";
  d["baseline"] = {{"first_run", 1}, {"last_run", 3}};
  d["limits"] = {{"centre", 1e-3}, {"ucl", 1.1e-3}, {"lcl", 0.9e-3},
                 {"mr_bar", 2e-5}, {"mr_ucl", 6.5e-5}, {"sigma_within", 1.8e-5}};
  d["summary"] = {{"n", 4}, {"mean", 1e-3}, {"stddev", 2e-5}, {"last_n", 3}, {"stddev_last", 1e-5}};
  d["capability"] = nullptr;
  d["spec"] = nullptr;
  d["points"] = nlohmann::json::array();
  const double v[] = {1.0e-3, 1.01e-3, 0.99e-3, 1.5e-3};
  for (int i = 0; i < 4; ++i) {
    d["points"].push_back({{"index", i + 1}, {"run_id", 101 + i}, {"serial", "SN-<1>"}, {"station", "ST-1"},
                           {"started_at", "2026-01-0" + std::to_string(i + 1) + "T08:30:00.000Z"},
                           {"value", v[i]}, {"charted_value", v[i]}, {"sigma", 2e-6},
                           {"moving_range", i == 0 ? nlohmann::json() : nlohmann::json(std::abs(v[i] - v[i - 1]))},
                           {"flags", i == 3 ? nlohmann::json::array({1}) : nlohmann::json::array()},
                           {"mr_flag", i == 3}});
  }
  return d;
}

/// The page's chart specs (the JSON block the page's script reads).
nlohmann::json chart_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"ats-chart-data\">";
  const auto b = html.find(open);
  const auto e = html.find("</script>", b);
  return nlohmann::json::parse(html.substr(b + open.size(), e - b - open.size()));
}

TEST(TrendPage, ShowsTheIAndMrChartsAndTheFlaggedRunWithItsRule) {
  const std::string html = ats::reports::render_trend_page(chart_doc(), nlohmann::json());
  EXPECT_NE(html.find("id=\"chart-i-chart\""), std::string::npos);
  EXPECT_NE(html.find("id=\"chart-mr-chart\""), std::string::npos);
  EXPECT_NE(html.find("Runs flagged by Nelson rules"), std::string::npos);
  // the flagged run's row names it by run id, in µg
  EXPECT_NE(html.find("<td class=\"num\">4</td><td class=\"num\">104</td><td>SN-&lt;1&gt;</td><td>2026-01-04 08:30</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-charts-expected=\"2\""), std::string::npos);
}

TEST(TrendPage, TheIChartIsInMicrogWithZonesBaselineLabelledFlagsAndRunLinks) {
  const auto charts = chart_data(ats::reports::render_trend_page(chart_doc(), nlohmann::json()));
  const auto& i = charts.at(0);
  EXPECT_EQ(i["y_label"], "bias at T_ref (µg)");
  EXPECT_EQ(i["data"][1][3], 1500.0);  // 1.5e-3 g
  EXPECT_TRUE(i["x_integer"].get<bool>());
  // baseline runs 1–3 shaded (x band 0.5 … 3.5), then ±1σ, ±(1–2)σ, ±(2–3)σ about the centre (σ = 18 µg)
  ASSERT_EQ(i["bands"].size(), 6u);
  EXPECT_EQ(i["bands"][0]["axis"], "x");
  EXPECT_EQ(i["bands"][0]["from"], 0.5);
  EXPECT_EQ(i["bands"][0]["to"], 3.5);
  EXPECT_NEAR(i["bands"][1]["from"].get<double>(), 1000.0 - 18.0, 1e-6);
  EXPECT_NEAR(i["bands"][1]["to"].get<double>(), 1000.0 + 18.0, 1e-6);
  EXPECT_NEAR(i["bands"][4]["to"].get<double>(), 1000.0 + 3 * 18.0, 1e-6);
  // the flagged run: large, labelled with its rule; every point has a hover line and a run link
  EXPECT_EQ(i["series"][1]["point_labels"][3], "R1");
  EXPECT_GE(i["series"][1]["point_size"].get<double>(), 10.0);
  EXPECT_EQ(i["row_links"][3], "run-104.html");
  EXPECT_NE(i["row_info"][3].get<std::string>().find("run 104 (#4) · 2026-01-04 08:30 · ST-1"), std::string::npos);
  // the MR chart flags the moving range above its UCL
  EXPECT_EQ(charts.at(1)["series"][1]["point_labels"][3], "MR>UCL");
}

TEST(TrendPage, AScaleFactorReadsInPpmOfTheCentreLine) {
  auto d = chart_doc();
  d["parameter"] = "sf_tref";
  d["unit"] = "mA/g";
  d["limits"]["centre"] = 1.25;
  for (auto& p : d["points"]) p["charted_value"] = 1.25 * (1.0 + 2e-6);
  const auto i = chart_data(ats::reports::render_trend_page(d, nlohmann::json())).at(0);
  EXPECT_EQ(i["y_label"], "scale factor at T_ref (ppm of 1.25 mA/g)");
  EXPECT_NEAR(i["data"][1][0].get<double>(), 2.0, 1e-6);
}

TEST(TrendPage, EscapesTextFromTheDatabase) {
  const std::string html = ats::reports::render_trend_page(chart_doc(), nlohmann::json());
  EXPECT_EQ(html.find("SN-<1>"), std::string::npos);
  EXPECT_NE(html.find("SN-&lt;1&gt;"), std::string::npos);
}

TEST(TrendPage, AComparisonShowsEveryGroupAndTheVerdict) {
  nlohmann::json c;
  c["parameter"] = "residual_rms_ug";
  c["by"] = "station";
  c["unit"] = "ug";
  c["groups"] = {{{"group", "ST-1"}, {"devices", 5}, {"values", 20}, {"device_mean", 5.0},
                  {"device_mean_stddev", 0.1}, {"repeatability_pooled", 0.3}, {"in_test", true}},
                 {{"group", "ST-2"}, {"devices", 1}, {"values", 4}, {"device_mean", 6.0},
                  {"device_mean_stddev", nullptr}, {"repeatability_pooled", 0.2}, {"in_test", false}}};
  c["test"] = {{"method", "welch_t"}, {"statistic", 3.2}, {"df1", 7.1}, {"df2", 0}, {"p_value", 0.003}};
  c["verdict"] = "stations differ: p = 0.0030";
  c["differ"] = true;
  const std::string html = ats::reports::render_trend_page(nlohmann::json(), c);
  EXPECT_NE(html.find("ST-1"), std::string::npos);
  EXPECT_NE(html.find("ST-2"), std::string::npos);
  EXPECT_NE(html.find("no (&lt; 2 devices)"), std::string::npos);
  EXPECT_NE(html.find("stations differ: p = 0.0030"), std::string::npos);
}

TEST(TrendPage, ADocumentWithoutPointsIsAProgrammerError) {
  auto d = chart_doc();
  d.erase("points");
  EXPECT_THROW(ats::reports::render_trend_page(d, nlohmann::json()), std::invalid_argument);
  EXPECT_THROW(ats::reports::render_trend_page(nlohmann::json(), nlohmann::json()), std::invalid_argument);
}

}  // namespace
