// trend_test.cpp — trend queries and the v3 views agree with each other and with
// the definitions (docs/spc.md), on a generated store with a known model.
#include "ats/db/trend.hpp"
#include "ats/db/trend_gen.hpp"
#include "ats/db/statement.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>

namespace ats::db {
namespace {

using test::TempDir;

// Values go through SQLite as IEEE doubles unchanged; SQL aggregates (avg, sum
// of squares) differ from a C++ loop by summation order only: a few ulps of the
// values' size. Bias ~2e-3 g → 1e-15 absolute; sf ~1.3 → relative 1e-12 is ample.
constexpr double kSumOrderRelTol = 1e-11;

bool near_rel(double a, double b) {
  return std::fabs(a - b) <= kSumOrderRelTol * std::max({1.0e-300, std::fabs(a), std::fabs(b)});
}

double mean_of(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}
double sd_of(const std::vector<double>& x) {
  const double m = mean_of(x);
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

TrendQuery query(TrendScope scope, const std::string& key, const std::string& parameter) {
  TrendQuery q;
  q.scope = scope;
  q.key = key;
  q.parameter = parameter;
  return q;
}

class TrendStore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    auto opened = Database::open(*dir_ / "trend.db");
    ASSERT_TRUE(opened) << opened.error().message;
    db_ = new Database(std::move(opened.value()));
    TrendGenOptions o;
    o.devices = 24;
    o.runs_per_device = 12;
    o.lots = 3;
    o.stations = 2;
    o.step_run_min = 6;
    o.step_run_max = 9;
    o.step_fraction = 0.25;
    auto s = generate_trend_store(*db_, o);
    ASSERT_TRUE(s) << s.error().message;
    summary_ = new TrendGenSummary(s.value());
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete db_;
    delete dir_;
  }
  Database& db() { return *db_; }

  static TempDir* dir_;
  static Database* db_;
  static TrendGenSummary* summary_;
};
TempDir* TrendStore::dir_ = nullptr;
Database* TrendStore::db_ = nullptr;
TrendGenSummary* TrendStore::summary_ = nullptr;

TEST_F(TrendStore, TheGeneratorWritesOneRunPerDeviceAndRunIndexAndRecordsItsSteps) {
  EXPECT_EQ(summary_->runs, 24 * 12);
  EXPECT_EQ(db().query_int("SELECT count(*) FROM runs").value(), 24 * 12);
  EXPECT_EQ(summary_->parameter_rows, 24 * 12 * 8);
  ASSERT_EQ(summary_->steps.size(), 6u);  // every 4th device
  for (const auto& st : summary_->steps) {
    EXPECT_GE(st.run_index, 6);
    EXPECT_LE(st.run_index, 9);
  }
  // The run where a step starts carries a note.
  EXPECT_EQ(db().query_int("SELECT count(*) FROM runs WHERE notes LIKE '%injected bias step%'")
                .value(),
            6);
}

TEST_F(TrendStore, ADeviceSeriesEqualsTheViewRowForRow) {
  auto series = parameter_series(db(), query(TrendScope::device, "TG-0004", "bias_tref_g"));
  ASSERT_TRUE(series) << series.error().message;
  auto st = Statement::prepare(db(),
                               "SELECT run_id, value, sigma, started_at, run_index, lot, station "
                               "FROM v_parameter_series WHERE serial = 'TG-0004' AND "
                               "parameter = 'bias_tref_g' ORDER BY run_index")
                .value();
  std::size_t i = 0;
  while (st.step_row()) {
    ASSERT_LT(i, series.value().size());
    const TrendPoint& p = series.value()[i];
    EXPECT_EQ(p.run_id, st.column_int(0));
    EXPECT_EQ(p.value, st.column_double(1));  // same stored double
    EXPECT_EQ(p.sigma, st.column_optional_double(2));
    EXPECT_EQ(p.started_at_utc, st.column_text(3));
    EXPECT_EQ(p.device_run_index, st.column_int(4));
    EXPECT_EQ(p.lot, st.column_text(5));
    EXPECT_EQ(p.station, st.column_text(6));
    ++i;
  }
  EXPECT_EQ(i, 12u);
  EXPECT_EQ(i, series.value().size());
}

TEST_F(TrendStore, ALotAndAStationSeriesEqualTheViewFilteredTheSameWay) {
  for (auto [scope, key, column] :
       {std::tuple{TrendScope::lot, "TLOT-02", "lot"}, std::tuple{TrendScope::station, "TST-2", "station"}}) {
    auto series = parameter_series(db(), query(scope, key, "sf_tref"));
    ASSERT_TRUE(series) << series.error().message;
    auto st = Statement::prepare(db(), std::string("SELECT run_id, value FROM v_parameter_series WHERE ") +
                                           column + " = ? AND parameter = 'sf_tref' "
                                           "ORDER BY started_at, run_id, serial")
                  .value();
    st.bind(1, key);
    std::size_t i = 0;
    while (st.step_row()) {
      ASSERT_LT(i, series.value().size());
      EXPECT_EQ(series.value()[i].run_id, st.column_int(0));
      EXPECT_EQ(series.value()[i].value, st.column_double(1));
      ++i;
    }
    EXPECT_EQ(i, series.value().size()) << key;
    EXPECT_GT(i, 0u);
  }
}

TEST_F(TrendStore, SinceKeepsOnlyRunsStartedOnOrAfterTheDate) {
  auto all = parameter_series(db(), query(TrendScope::device, "TG-0001", "tau_s")).value();
  TrendQuery q = query(TrendScope::device, "TG-0001", "tau_s");
  q.since_utc = all[5].started_at_utc;
  auto later = parameter_series(db(), q).value();
  ASSERT_EQ(later.size(), all.size() - 5);
  EXPECT_EQ(later.front().run_id, all[5].run_id);
  EXPECT_EQ(later.front().device_run_index, 1);
  q.since_utc = "2100-01-01";
  EXPECT_TRUE(parameter_series(db(), q).value().empty());
}

TEST_F(TrendStore, MovingRangeViewEqualsTheDifferencesOfTheSeries) {
  auto series = parameter_series(db(), query(TrendScope::device, "TG-0008", "bias_tref_g")).value();
  auto st = Statement::prepare(db(), "SELECT run_index, moving_range FROM v_parameter_moving_range "
                                     "WHERE serial = 'TG-0008' AND parameter = 'bias_tref_g' "
                                     "ORDER BY run_index")
                .value();
  while (st.step_row()) {
    const auto i = static_cast<std::size_t>(st.column_int(0)) - 1;
    if (i == 0) {
      EXPECT_TRUE(st.column_is_null(1));
      continue;
    }
    EXPECT_EQ(st.column_double(1), std::fabs(series[i].value - series[i - 1].value));
  }
}

TEST_F(TrendStore, DeviceImrViewEqualsTheChartDefinitionOverAllRuns) {
  auto series = parameter_series(db(), query(TrendScope::device, "TG-0012", "bias_tref_g")).value();
  std::vector<double> x, mr;
  for (std::size_t i = 0; i < series.size(); ++i) {
    x.push_back(series[i].value);
    if (i > 0) mr.push_back(std::fabs(series[i].value - series[i - 1].value));
  }
  auto st = Statement::prepare(db(), "SELECT run_count, centre, stddev, mr_bar, ucl, lcl, mr_ucl, "
                                     "sigma_within FROM v_device_parameter_imr WHERE serial = "
                                     "'TG-0012' AND parameter = 'bias_tref_g'")
                .value();
  ASSERT_TRUE(st.step_row());
  const double mr_bar = mean_of(mr);
  EXPECT_EQ(st.column_int(0), static_cast<std::int64_t>(x.size()));
  EXPECT_TRUE(near_rel(st.column_double(1), mean_of(x)));
  EXPECT_TRUE(near_rel(st.column_double(2), sd_of(x)));
  EXPECT_TRUE(near_rel(st.column_double(3), mr_bar));
  EXPECT_TRUE(near_rel(st.column_double(4), mean_of(x) + 2.66 * mr_bar));
  EXPECT_TRUE(near_rel(st.column_double(5), mean_of(x) - 2.66 * mr_bar));
  EXPECT_TRUE(near_rel(st.column_double(6), 3.267 * mr_bar));
  EXPECT_TRUE(near_rel(st.column_double(7), mr_bar / 1.128));
}

TEST_F(TrendStore, LotSummaryViewEqualsTheStatisticsOfTheLotSeries) {
  auto series = parameter_series(db(), query(TrendScope::lot, "TLOT-03", "hysteresis_g")).value();
  std::vector<double> all;
  std::map<RowId, std::vector<double>> per_device;
  for (const auto& p : series) {
    all.push_back(p.value);
    per_device[p.device_id].push_back(p.value);
  }
  std::vector<double> device_means;
  double ss_within = 0.0;
  for (const auto& [id, v] : per_device) {
    device_means.push_back(mean_of(v));
    for (double x : v) ss_within += (x - mean_of(v)) * (x - mean_of(v));
  }
  const double pooled = std::sqrt(ss_within / static_cast<double>(all.size() - per_device.size()));
  auto st = Statement::prepare(db(), "SELECT device_count, value_count, mean, stddev, device_mean, "
                                     "device_mean_stddev, repeatability_pooled, unit FROM "
                                     "v_lot_parameter_summary WHERE lot = 'TLOT-03' AND "
                                     "parameter = 'hysteresis_g'")
                .value();
  ASSERT_TRUE(st.step_row());
  EXPECT_EQ(st.column_int(0), static_cast<std::int64_t>(per_device.size()));
  EXPECT_EQ(st.column_int(1), static_cast<std::int64_t>(all.size()));
  EXPECT_TRUE(near_rel(st.column_double(2), mean_of(all)));
  EXPECT_TRUE(near_rel(st.column_double(3), sd_of(all)));
  EXPECT_TRUE(near_rel(st.column_double(4), mean_of(device_means)));
  EXPECT_TRUE(near_rel(st.column_double(5), sd_of(device_means)));
  EXPECT_TRUE(near_rel(st.column_double(6), pooled));
  EXPECT_EQ(st.column_text(7), "g");
}

TEST_F(TrendStore, StationSummaryViewCountsEveryRunOfTheStationOnce) {
  auto series = parameter_series(db(), query(TrendScope::station, "TST-1", "residual_rms_ug")).value();
  std::vector<double> all;
  for (const auto& p : series) all.push_back(p.value);
  auto st = Statement::prepare(db(), "SELECT value_count, mean, stddev FROM "
                                     "v_station_parameter_summary WHERE station = 'TST-1' AND "
                                     "parameter = 'residual_rms_ug'")
                .value();
  ASSERT_TRUE(st.step_row());
  EXPECT_EQ(st.column_int(0), static_cast<std::int64_t>(all.size()));
  EXPECT_TRUE(near_rel(st.column_double(1), mean_of(all)));
  EXPECT_TRUE(near_rel(st.column_double(2), sd_of(all)));
}

TEST_F(TrendStore, AnUnknownDeviceOrParameterIsNotFoundAndTheMessageListsTheParameters) {
  auto dev = parameter_series(db(), query(TrendScope::device, "NOPE", "bias_tref_g"));
  ASSERT_FALSE(dev);
  EXPECT_EQ(dev.error().code, ErrorCode::not_found);
  EXPECT_NE(dev.error().message.find("device 'NOPE' not found in "), std::string::npos);
  auto par = parameter_series(db(), query(TrendScope::device, "TG-0001", "bias_g"));
  ASSERT_FALSE(par);
  EXPECT_EQ(par.error().code, ErrorCode::not_found);
  EXPECT_NE(par.error().message.find("available: bias_b1_g_per_c, bias_instability_ug"),
            std::string::npos)
      << par.error().message;
  auto lot = parameter_series(db(), query(TrendScope::lot, "LOT-X", "sf_tref"));
  ASSERT_FALSE(lot);
  EXPECT_NE(lot.error().message.find("lot 'LOT-X' not found in "), std::string::npos);
}

TEST_F(TrendStore, TheGeneratorRefusesAStoreThatAlreadyHasRuns) {
  auto again = generate_trend_store(db(), {});
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(again.error().message.find("already holds 288 runs"), std::string::npos);
}

}  // namespace
}  // namespace ats::db
