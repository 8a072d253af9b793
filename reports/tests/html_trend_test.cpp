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
    d["points"].push_back({{"index", i + 1}, {"serial", "SN-<1>"}, {"started_at", "2026-01-0" + std::to_string(i + 1)},
                           {"value", v[i]}, {"sigma", 2e-6},
                           {"moving_range", i == 0 ? nlohmann::json() : nlohmann::json(std::abs(v[i] - v[i - 1]))},
                           {"flags", i == 3 ? nlohmann::json::array({1}) : nlohmann::json::array()}});
  }
  return d;
}

TEST(TrendPage, ShowsTheIAndMrChartsAndTheFlaggedRunWithItsRule) {
  const std::string html = ats::reports::render_trend_page(chart_doc(), nlohmann::json());
  EXPECT_NE(html.find("id=\"chart-i-chart\""), std::string::npos);
  EXPECT_NE(html.find("id=\"chart-mr-chart\""), std::string::npos);
  EXPECT_NE(html.find("Runs flagged by Nelson rules"), std::string::npos);
  EXPECT_NE(html.find("2026-01-04"), std::string::npos);  // the flagged run's row
  EXPECT_NE(html.find("data-charts-expected=\"2\""), std::string::npos);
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
