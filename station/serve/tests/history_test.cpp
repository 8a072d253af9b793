// History, device and compare pages from a store with known runs.
#include "ats/db/fits.hpp"
#include "ats/station/serve/history.hpp"
#include "ats/test/temp_dir.hpp"
#include "stored_run.hpp"

#include <gtest/gtest.h>

namespace ats::station::serve {
namespace history_test {

struct Store {
  test::TempDir dir{"ats-history"};
  std::filesystem::path db = dir.path() / "ats.db";
  // Run 1 (lot L-A, 2026-11-02, completed) and run 2 (lot L-B, 2026-11-05, running) of
  // the same four units; run 3 (other units, 2026-11-07, aborted).
  stored_run::Run r1 = stored_run::write_run(db, stored_run::demo_plan({}, "L-A"), 2, "2026-11-02T08:00:00.000Z");
  stored_run::Run r2 = stored_run::write_run(db, stored_run::demo_plan({}, "L-B"), 2, "2026-11-05T08:00:00.000Z");
  stored_run::Run r3 =
      stored_run::write_run(db, stored_run::demo_plan({"ZZ-1", "ZZ-2", "ZZ-3", "ZZ-4"}, "L-Z"), 2, "2026-11-07T08:00:00.000Z");
  Store() {
    stored_run::set_status(db, r1.id, db::RunStatus::completed);
    stored_run::set_status(db, r3.id, db::RunStatus::aborted);
    stored_run::add_event(db, r1.id, 9.0, db::EventKind::info, "verdict PASS  QA-0001  completeness pass  temp_band pass");
    stored_run::add_event(db, r1.id, 9.0, db::EventKind::warning,
                          "verdict FAIL  QA-0002  completeness pass  temp_band fail (out of band)");
  }
  db::Database open() { return std::move(db::Database::open(db)).value(); }
};

std::vector<db::RowId> ids(const nlohmann::json& list) {
  std::vector<db::RowId> out;
  for (const auto& r : list["runs"]) out.push_back(r["run_id"].get<db::RowId>());
  return out;
}

TEST(History, RunsAreNewestFirstAndEachFilterNarrowsThem) {
  Store s;
  auto db = s.open();
  auto all = list_runs_json(db, {});
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(ids(all.value()), (std::vector<db::RowId>{s.r3.id, s.r2.id, s.r1.id}));
  EXPECT_EQ(all.value()["runs"][2]["verdicts"]["pass"], 1);
  EXPECT_EQ(all.value()["runs"][2]["verdicts"]["fail"], 1);
  EXPECT_EQ(all.value()["runs"][2]["serials"], "QA-0001 QA-0002 QA-0003 QA-0004");
  const auto by = [&](std::string RunFilter::*field, std::string value, std::string RunFilter::*field2 = nullptr,
                      std::string value2 = "") {
    RunFilter f;
    f.*field = std::move(value);
    if (field2) f.*field2 = std::move(value2);
    return ids(list_runs_json(db, f).value());
  };
  EXPECT_EQ(by(&RunFilter::status, "completed"), std::vector<db::RowId>{s.r1.id});
  EXPECT_EQ(by(&RunFilter::plan, "demo").size(), 3u);
  EXPECT_EQ(by(&RunFilter::serial, "ZZ-"), std::vector<db::RowId>{s.r3.id});
  // devices.lot is the unit's current lot (the last run that named it): L-B
  EXPECT_EQ(by(&RunFilter::lot, "L-B"), (std::vector<db::RowId>{s.r2.id, s.r1.id}));
  EXPECT_EQ(by(&RunFilter::from_date, "2026-11-03", &RunFilter::to_date, "2026-11-05"), std::vector<db::RowId>{s.r2.id});
  EXPECT_EQ(by(&RunFilter::to_date, "2026-11-02"), std::vector<db::RowId>{s.r1.id});
}

TEST(History, AFilterThatIsNotOneIsRefusedNamingIt) {
  Store s;
  auto db = s.open();
  RunFilter status, from, to, limit;
  status.status = "done";
  from.from_date = "2026-13-01";
  to.to_date = "2026-02-30";
  limit.limit = 0;
  for (const auto& [f, text] : std::vector<std::pair<RunFilter, std::string>>{
           {status, "status 'done'"}, {from, "from '2026-13-01'"}, {to, "to '2026-02-30'"}, {limit, "limit 0"}}) {
    auto r = list_runs_json(db, f);
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().code, db::ErrorCode::invalid_argument);
    EXPECT_NE(r.error().message.find(text), std::string::npos) << r.error().message;
  }
}

TEST(History, TheDevicePageHasItsRunsVerdictsFitAndTrend) {
  Store s;
  auto db = s.open();
  // GIVEN a complete fit of QA-0001 over runs 1 and 2 (with its calibrated range, so the
  // current-fit rule can choose it) and its per-run parameters
  const db::RowId dev = s.r1.device_ids[0];
  const std::string fit_json = R"({"fit_model":"bias_sf","t_ref_c":25,"temperature_source":"device_sensor",
    "bias":[{"name":"b0","unit":"g","status":"estimated","value":0.001,"sigma":1e-6}],
    "scale_factor":{"k1_ref":{"name":"K1_ref","unit":"mA/g","status":"estimated","value":1.25,"sigma":1e-5},"s":[]},
    "temp_range_c":[-40,70],"residual":{"rms_ug":3.5},"runs":[{"run_id":1},{"run_id":2}]})";
  auto fit = db::insert_fit(db, {"poly_bias_sf", fit_json, "", "", dev}, std::vector<db::RowId>{s.r1.id, s.r2.id});
  ASSERT_TRUE(fit) << fit.error().message;
  std::vector<db::RunParameter> ps{{s.r1.id, dev, "bias_tref_g", 1.0e-3, 2e-6, "g", fit.value()},
                                   {s.r2.id, dev, "bias_tref_g", 1.1e-3, 2e-6, "g", fit.value()}};
  ASSERT_TRUE(db::put_run_parameters(db, ps));
  // WHEN the device page is read
  auto d = device_json(db, "QA-0001");
  ASSERT_TRUE(d) << d.error().message;
  // THEN it has both runs, the stored verdict of run 1, the fit and the trend
  EXPECT_EQ(d.value()["runs"].size(), 2u);
  EXPECT_EQ(d.value()["runs"][0]["verdict"]["verdict"], "PASS");
  EXPECT_TRUE(d.value()["runs"][1]["verdict"].is_null());
  EXPECT_EQ(d.value()["current_fit"]["fit_id"], fit.value());
  EXPECT_EQ(d.value()["current_fit"]["coefficients"].size(), 2u);
  EXPECT_EQ(d.value()["current_fit"]["residual_rms_ug"], 3.5);
  ASSERT_EQ(d.value()["trend"]["bias_tref_g"]["points"].size(), 2u);
  EXPECT_EQ(d.value()["trend"]["bias_tref_g"]["points"][1]["value"], 1.1e-3);
  EXPECT_TRUE(d.value()["trend"]["sf_tref"]["points"].empty());
  // AND an unknown serial is not_found
  auto none = device_json(db, "NO-SUCH");
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, db::ErrorCode::not_found);
}

TEST(History, CompareGivesParameterDifferencesAndTheOutputPerTemperatureBin) {
  Store s;
  auto db = s.open();
  const db::RowId dev = s.r1.device_ids[0];
  std::vector<db::RunParameter> ps{{s.r1.id, dev, "bias_tref_g", 1.0e-3, 3e-6, "g", std::nullopt},
                                   {s.r2.id, dev, "bias_tref_g", 1.0e-3 + 5e-5, 4e-6, "g", std::nullopt}};
  ASSERT_TRUE(db::put_run_parameters(db, ps));
  auto c = compare_json(db, "QA-0001", s.r1.id, s.r2.id);
  ASSERT_TRUE(c) << c.error().message;
  const auto& row = c.value()["parameters"][0];
  EXPECT_EQ(row["name"], "bias_tref_g");
  EXPECT_NEAR(row["difference"].get<double>(), -5e-5, 1e-15);
  EXPECT_NEAR(row["z"].get<double>(), 5e-5 / 5e-6, 1e-9);  // √(3² + 4²) = 5 µg
  // samples 0 and 1: device temperature 20.0 and 20.1 °C → both in the 20…21 °C bin
  const auto& curve = c.value()["curve"];
  ASSERT_EQ(curve["temp_c"].size(), 1u);
  EXPECT_EQ(curve["temp_c"][0], 20.5);
  EXPECT_EQ(curve["angle_deg"], 0.0);
  const double mean_ma = (stored_run::volts(0, 0, 0) + stored_run::volts(0, 1, 0)) / 2 / stored_run::kLoadOhm * 1000.0;
  EXPECT_NEAR(curve["a_ma"][0].get<double>(), mean_ma, 1e-12);
  EXPECT_NEAR(curve["difference_ua"][0].get<double>(), 0.0, 1e-9);
  // a run the device was not in is refused
  auto other = compare_json(db, "QA-0001", s.r1.id, s.r3.id);
  ASSERT_FALSE(other);
  EXPECT_EQ(other.error().code, db::ErrorCode::not_found);
}

}  // namespace history_test
}  // namespace ats::station::serve
