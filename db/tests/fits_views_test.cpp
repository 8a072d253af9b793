// fits_views_test.cpp — fits, coefficient sets, run parameters and the v_… views.
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "store_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::db {
namespace {

// Values are stored and read as IEEE doubles; SQL arithmetic in the views
// (sum of squares) loses a few ulps relative to the values' size.
constexpr double kSqlArithmeticTol = 1e-12;

class FitsAndViews : public testing::StoreFixture {
 protected:
  void fill() override {
    device_a_ = upsert_device(db(), {"SN-A", "QA", "LOT-1"}).value();
    device_b_ = upsert_device(db(), {"SN-B", "QA", "LOT-1"}).value();
    for (int i = 0; i < 3; ++i) {
      NewRun nr;
      nr.station = "ST-1";
      nr.started_at_utc = "2026-12-0" + std::to_string(i + 1) + "T08:00:00.000Z";
      runs_[i] = create_run(db(), nr).value().id;
      ASSERT_TRUE(add_run_device(db(), {runs_[i], device_a_, 1, 101, std::nullopt}));
      ASSERT_TRUE(add_run_device(db(), {runs_[i], device_b_, 2, 102, std::nullopt}));
    }
  }

  RowId device_a_ = 0, device_b_ = 0;
  RowId runs_[3]{};
};

TEST_F(FitsAndViews, AFitRemembersTheRunsItCameFrom) {
  const RowId used[] = {runs_[2], runs_[0]};
  auto fit = insert_fit(db(), {"poly3_bias_sf", R"({"b0":1e-3})", "", "", device_a_}, used);
  ASSERT_TRUE(fit) << fit.error().message;
  auto got = find_fit(db(), fit.value()).value();
  EXPECT_EQ(got.model, "poly3_bias_sf");
  EXPECT_EQ(got.result_json, R"({"b0":1e-3})");
  EXPECT_EQ(fit_run_ids(db(), fit.value()).value(), (std::vector<RowId>{runs_[0], runs_[2]}));
  EXPECT_EQ(got.device_id, std::optional<RowId>(device_a_));
}

TEST_F(FitsAndViews, FitsOfADeviceComeBackOldestFirstAndOnlyThatDevice) {
  const RowId used[] = {runs_[0]};
  const RowId first = insert_fit(db(), {"m", "{}", "", "", device_a_}, used).value();
  insert_fit(db(), {"m", "{}", "", "", device_b_}, used).value();
  const RowId second = insert_fit(db(), {"m", "{}", "", "", device_a_}, used).value();
  auto fits = fits_for_device(db(), device_a_).value();
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[0].id, first);
  EXPECT_EQ(fits[1].id, second);
  EXPECT_EQ(insert_fit(db(), {"m", "{}", "", "", RowId{4242}}, used).error().code, ErrorCode::not_found)
      << "a fit of an unknown device is refused";
}

TEST_F(FitsAndViews, AFitWithInvalidJsonNoRunsOrAMissingRunIsRefusedAndStoresNothing) {
  const RowId one[] = {runs_[0]};
  EXPECT_EQ(insert_fit(db(), {"m", "{oops", "", "", device_a_}, one).error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(insert_fit(db(), {"m", "{}", "", "", device_a_}, {}).error().code, ErrorCode::invalid_argument);
  const RowId missing[] = {runs_[0], 777};
  EXPECT_EQ(insert_fit(db(), {"m", "{}", "", "", device_a_}, missing).error().code, ErrorCode::not_found);
  EXPECT_EQ(db().query_int("SELECT count(*) FROM fits").value(), 0) << "a refused fit must roll back";
}

TEST_F(FitsAndViews, CoefficientBlobsComeBackByteForByte) {
  const RowId used[] = {runs_[0]};
  const RowId fit = insert_fit(db(), {"m", "{}", "", "", device_a_}, used).value();
  const std::string blob("\x00\x01\xff\x7f\x80 ats", 9);  // includes NUL and high bytes
  auto id = insert_coefficient_set(db(), {fit, device_a_, "ats-coef-v1", blob, "bob", "", 0xDEADBEEFu, "out/a.bin"});
  ASSERT_TRUE(id) << id.error().message;
  auto sets = coefficient_sets_for_device(db(), device_a_).value();
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].blob, blob);
  EXPECT_EQ(sets[0].format, "ats-coef-v1");
  EXPECT_EQ(sets[0].exported_by, "bob");
  EXPECT_EQ(sets[0].crc32, std::optional<std::uint32_t>(0xDEADBEEFu)) << "crc32 is unsigned 32-bit";
  EXPECT_EQ(sets[0].output_path, "out/a.bin");
  EXPECT_EQ(db().query_int("SELECT blob_bytes FROM v_coefficient_sets").value(), 9);
  EXPECT_EQ(insert_coefficient_set(db(), {fit + 5, device_a_, "ats-coef-v1", blob, "", "", std::nullopt, ""}).error().code,
            ErrorCode::not_found);
}

TEST_F(FitsAndViews, PuttingAParameterTwiceForTheSameRunReplacesIt) {
  ASSERT_TRUE(put_run_parameters(db(), std::vector<RunParameter>{{runs_[0], device_a_, "bias_tref_g", 1e-3, 1e-6, "g", std::nullopt}}));
  ASSERT_TRUE(put_run_parameters(db(), std::vector<RunParameter>{{runs_[0], device_a_, "bias_tref_g", 2e-3, 2e-6, "g", std::nullopt}}));
  auto params = run_parameters_for_run(db(), runs_[0]).value();
  ASSERT_EQ(params.size(), 1u);
  EXPECT_DOUBLE_EQ(params[0].value, 2e-3);
  EXPECT_DOUBLE_EQ(params[0].sigma.value_or(0.0), 2e-6);
}

TEST_F(FitsAndViews, ABatchOfParametersWithOneBadRowStoresNone) {
  const std::vector<RunParameter> batch{
      {runs_[0], device_a_, "sf_tref", 1.3, std::nullopt, "mA/g", std::nullopt},
      {runs_[0], 9999, "sf_tref", 1.3, std::nullopt, "mA/g", std::nullopt},
  };
  auto s = put_run_parameters(db(), batch);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::not_found);
  EXPECT_EQ(db().query_int("SELECT count(*) FROM run_parameters").value(), 0);
}

TEST_F(FitsAndViews, TrendViewsGiveEachDevicesHistoryAndItsSpreadOverRuns) {
  // GIVEN bias values 10, 14, 12 ug over three runs for SN-A, stored out of order.
  const double bias_g[3] = {10e-6, 14e-6, 12e-6};
  std::vector<RunParameter> batch;
  for (int i : {2, 0, 1}) batch.push_back({runs_[i], device_a_, "bias_tref_g", bias_g[i], 1e-7, "g", std::nullopt});
  batch.push_back({runs_[0], device_b_, "bias_tref_g", 20e-6, 1e-7, "g", std::nullopt});
  ASSERT_TRUE(put_run_parameters(db(), batch));

  // WHEN the history is read THEN it follows run start time.
  auto hist = parameter_history(db(), device_a_, "bias_tref_g").value();
  ASSERT_EQ(hist.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(hist[i].value, bias_g[i]);

  auto st = Statement::prepare(db(), "SELECT run_index, value FROM v_device_trend WHERE serial = 'SN-A' "
                                     "AND parameter = 'bias_tref_g' ORDER BY run_index");
  ASSERT_TRUE(st);
  int n = 0;
  while (st.value().step_row()) {
    EXPECT_EQ(st.value().column_int(0), n + 1);
    EXPECT_DOUBLE_EQ(st.value().column_double(1), bias_g[n]);
    ++n;
  }
  EXPECT_EQ(n, 3);

  // AND the run-to-run spread is the sample standard deviation: mean 12 ug, s = 2 ug.
  auto stats = Statement::prepare(db(), "SELECT run_count, mean, stddev FROM v_device_parameter_stats "
                                        "WHERE serial = 'SN-A' AND parameter = 'bias_tref_g'");
  ASSERT_TRUE(stats);
  ASSERT_TRUE(stats.value().step_row());
  EXPECT_EQ(stats.value().column_int(0), 3);
  EXPECT_NEAR(stats.value().column_double(1), 12e-6, kSqlArithmeticTol);
  EXPECT_NEAR(stats.value().column_double(2), 2e-6, kSqlArithmeticTol);

  auto lot = Statement::prepare(db(), "SELECT device_count, value_count FROM v_lot_parameter_stats "
                                      "WHERE lot = 'LOT-1' AND parameter = 'bias_tref_g'");
  ASSERT_TRUE(lot);
  ASSERT_TRUE(lot.value().step_row());
  EXPECT_EQ(lot.value().column_int(0), 2);
  EXPECT_EQ(lot.value().column_int(1), 4);
}

TEST_F(FitsAndViews, RunToRunSpreadOfAScaleFactorIsExactAtPpmLevel) {
  // GIVEN sf_tref = 1.3 mA/g + {1, 2, 3} x 1e-7: sample standard deviation 1e-7.
  // A one-pass sum-of-squares formula would be ~1 % off here; two-pass is exact
  // to a few ulps of 1.3 (named tolerance: 1e-5 relative of the spread).
  constexpr double kRelTol = 1e-5;
  std::vector<RunParameter> batch;
  for (int i = 0; i < 3; ++i) batch.push_back({runs_[i], device_a_, "sf_tref", 1.3 + (i + 1) * 1e-7, std::nullopt, "mA/g", std::nullopt});
  ASSERT_TRUE(put_run_parameters(db(), batch));
  auto st = Statement::prepare(db(), "SELECT stddev FROM v_device_parameter_stats WHERE serial = 'SN-A' AND parameter = 'sf_tref'");
  ASSERT_TRUE(st);
  ASSERT_TRUE(st.value().step_row());
  EXPECT_NEAR(st.value().column_double(0), 1e-7, 1e-7 * kRelTol);
  auto lot = Statement::prepare(db(), "SELECT stddev FROM v_lot_parameter_stats WHERE lot = 'LOT-1' AND parameter = 'sf_tref'");
  ASSERT_TRUE(lot);
  ASSERT_TRUE(lot.value().step_row());
  EXPECT_NEAR(lot.value().column_double(0), 1e-7, 1e-7 * kRelTol);
}

TEST_F(FitsAndViews, RunSummaryCountsDevicesEventsFaultsAndDuration) {
  ASSERT_TRUE(add_event(db(), {runs_[1], 5.0, EventKind::fault, "timeout", ""}));
  ASSERT_TRUE(add_event(db(), {runs_[1], 6.0, EventKind::state, "abort", ""}));
  ASSERT_TRUE(set_run_status(db(), runs_[1], RunStatus::aborted, "2026-12-02T09:30:00.000Z"));
  auto st = Statement::prepare(db(), "SELECT device_count, sample_count, event_count, fault_count, "
                                     "duration_s, status, station FROM v_run_summary WHERE run_id = ?");
  ASSERT_TRUE(st);
  st.value().bind(1, runs_[1]);
  ASSERT_TRUE(st.value().step_row());
  EXPECT_EQ(st.value().column_int(0), 2);
  EXPECT_EQ(st.value().column_int(1), 0);
  EXPECT_EQ(st.value().column_int(2), 2);
  EXPECT_EQ(st.value().column_int(3), 1);
  EXPECT_NEAR(st.value().column_double(4), 5400.0, 1e-3);  // 1 h 30 min; view rounds to ms
  EXPECT_EQ(st.value().column_text(5), "aborted");
  EXPECT_EQ(st.value().column_text(6), "ST-1");
}

TEST_F(FitsAndViews, DeviceRunsViewNumbersEachDevicesRunsInStartOrder) {
  auto st = Statement::prepare(db(), "SELECT run_id, run_index, lot FROM v_device_runs WHERE serial = 'SN-B' "
                                     "ORDER BY run_index");
  ASSERT_TRUE(st);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(st.value().step_row());
    EXPECT_EQ(st.value().column_int(0), runs_[i]);
    EXPECT_EQ(st.value().column_int(1), i + 1);
    EXPECT_EQ(st.value().column_text(2), "LOT-1");
  }
  EXPECT_FALSE(st.value().step_row());
}

}  // namespace
}  // namespace ats::db
