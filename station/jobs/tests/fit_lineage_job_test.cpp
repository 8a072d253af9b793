// fit_lineage_job_test.cpp — what `ats fit` fits and stores: only completed (or imported)
// runs unless asked, marked when asked; the stored fit back for the same request; run
// parameters that follow the device's current fit and its pin; the firmware residual of both
// blob formats; the acceptance judged on it (and recorded for a run by accept_run).
#include "ats/station/jobs/fit_lineage.hpp"
#include "ats/station/jobs/run_acceptance.hpp"
#include "ats/test/files.hpp"
#include "fit_job_fixture.hpp"

namespace ats::station {
namespace fit_lineage_job_test {

using namespace fit_job_fixture;

FitJobResult fit_run(db::Database& db, db::RowId run, bool allow_incomplete = false) {
  FitJobRequest req;
  req.run_id = run;
  req.model = FitModel::bias_sf_lag_hyst;
  req.allow_incomplete = allow_incomplete;
  return run_fit_job(db, req);
}

TEST(FitLineageJob, RunningAndAbortedRunsAreRefusedNamingTheirStatus) {
  TempDb tmp;
  Rig rig;
  const db::RowId running = write_run(tmp.path(), rig, 0, true, db::RunStatus::running);
  const db::RowId aborted = write_run(tmp.path(), rig, 1, true, db::RunStatus::aborted);
  auto db = db::Database::open(tmp.path()).value();
  for (const auto& [run, status] : {std::pair{running, "running"}, std::pair{aborted, "aborted"}}) {
    const auto res = fit_run(db, run);
    EXPECT_EQ(res.failure, FitJobFailure::bad_input) << status;
    EXPECT_NE(res.message.find("run " + std::to_string(run) + " is " + status +
                               ": a fit uses completed or imported runs only"),
              std::string::npos)
        << res.message;
  }
  FitJobRequest by_device;
  by_device.device_serial = "SIM-FJ-1";
  const auto res = run_fit_job(db, by_device);
  EXPECT_EQ(res.failure, FitJobFailure::bad_input);
  EXPECT_NE(res.message.find("status aborted (only completed or imported runs"), std::string::npos) << res.message;
  EXPECT_TRUE(db::fits_for_device(db, rig.two_pos).value().empty()) << "nothing stored";
}

TEST(FitLineageJob, AnIncompleteFitIsStoredMarkedNeverCurrentAndFeedsNoTrendUnlessPinned) {
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0, true, db::RunStatus::aborted);
  auto db = db::Database::open(tmp.path()).value();
  const auto res = fit_run(db, run, /*allow_incomplete=*/true);
  ASSERT_TRUE(res.all_ok()) << res.message;
  const DeviceFit& d = by_serial(res, "SIM-FJ-1");
  EXPECT_TRUE(d.incomplete);
  EXPECT_TRUE(d.json["incomplete"].get<bool>());
  EXPECT_EQ(d.json["runs"][0]["status"], "aborted");
  EXPECT_TRUE(db::find_fit(db, *d.fit_id).value().incomplete);
  EXPECT_FALSE(db::current_fit(db, rig.two_pos).value().has_value());
  EXPECT_TRUE(params_of(db, run, rig.two_pos).empty());
  // pinned by hand, it becomes current and its parameters the trend's
  ASSERT_TRUE(pin_current_fit(db, *d.fit_id, "tester"));
  EXPECT_EQ(db::current_fit(db, rig.two_pos).value()->fit.id, *d.fit_id);
  EXPECT_EQ(params_of(db, run, rig.two_pos).at("bias_tref_g").fit_id, d.fit_id);
}

TEST(FitLineageJob, TheSameRunsWithTheSameOptionsGiveTheStoredFitBackNotADuplicate) {
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  const auto first = fit_run(db, run);
  ASSERT_TRUE(first.all_ok()) << first.message;
  const auto again = fit_run(db, run);
  ASSERT_TRUE(again.all_ok()) << again.message;
  const DeviceFit& a = by_serial(first, "SIM-FJ-1");
  const DeviceFit& b = by_serial(again, "SIM-FJ-1");
  EXPECT_FALSE(a.reused);
  EXPECT_TRUE(b.reused);
  EXPECT_EQ(a.fit_id, b.fit_id);
  EXPECT_EQ(b.json["fit_id"], *a.fit_id);
  EXPECT_EQ(a.json["firmware_residual"], b.json["firmware_residual"]);
  EXPECT_EQ(db::fits_for_device(db, rig.two_pos).value().size(), 1u);
  // another option is another fit
  FitJobRequest other;
  other.run_id = run;
  other.model = FitModel::bias_sf_lag_hyst;
  other.t_ref_c = 30.0;
  const auto third = run_fit_job(db, other);
  ASSERT_TRUE(third.all_ok()) << third.message;
  EXPECT_FALSE(by_serial(third, "SIM-FJ-1").reused);
  EXPECT_EQ(db::fits_for_device(db, rig.two_pos).value().size(), 2u);
}

TEST(FitLineageJob, RunParametersFollowTheCurrentFitAndItsPin) {
  // GIVEN a fit at T_ref 25 °C (A) and a newer one of the same run at T_ref 30 °C (B)
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  const auto a = by_serial(fit_run(db, run), "SIM-FJ-1");
  FitJobRequest warmer;
  warmer.run_id = run;
  warmer.model = FitModel::bias_sf_lag_hyst;
  warmer.t_ref_c = 30.0;
  const auto b = by_serial(run_fit_job(db, warmer), "SIM-FJ-1");
  // THEN B is current and the trend's bias at T_ref is B's (20 µg/°C × 5 °C higher than A's)
  ASSERT_TRUE(b.current);
  EXPECT_EQ(b.current->fit.id, *b.fit_id);
  const auto pb = params_of(db, run, rig.two_pos).at("bias_tref_g");
  EXPECT_EQ(pb.fit_id, b.fit_id);
  EXPECT_EQ(pb.value, *b.result.bias[0].value);
  // WHEN A is pinned THEN the run's parameters are A's again, bit for bit
  ASSERT_TRUE(pin_current_fit(db, *a.fit_id, "tester"));
  const auto pa = params_of(db, run, rig.two_pos).at("bias_tref_g");
  EXPECT_EQ(pa.fit_id, a.fit_id);
  EXPECT_EQ(pa.value, *a.result.bias[0].value);
  // and unpinning lets the rule choose B again
  EXPECT_TRUE(unpin_current_fit(db, rig.two_pos).value());
  EXPECT_EQ(params_of(db, run, rig.two_pos).at("bias_tref_g").fit_id, b.fit_id);
}

TEST(FitLineageJob, TheFirmwareResidualOfBothBlobFormatsIsStoredWithTheFit) {
  // GIVEN devices with 15 µg of hysteresis (read by their own sensor: no lag)
  TempDb tmp;
  Rig rig;
  rig.hysteresis_ug = 15.0;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  const DeviceFit d = by_serial(fit_run(db, run), "SIM-FJ-1");
  ASSERT_TRUE(d.ok) << d.error;
  const auto& fw = d.json["firmware_residual"];
  ASSERT_TRUE(fw["available"].get<bool>()) << fw.dump();
  // the fit found h, so `ats export` writes format 2, and that is the figure at the top
  EXPECT_EQ(fw["format_version"], 2);
  EXPECT_EQ(fw["terms"], nlohmann::json({"K0", "K1", "h"}));
  EXPECT_EQ(fw["rms_ug"], fw["v2"]["rms_ug"]);
  EXPECT_EQ(fw["n"].get<std::size_t>(), d.result.n_samples);
  // format 1 leaves the hysteresis (~15 µg on the ramps); format 2 leaves little more than
  // the 5 µg of noise and its late branch switch at the ramps' ends
  const double v1 = fw["v1"]["rms_ug"].get<double>(), v2 = fw["v2"]["rms_ug"].get<double>();
  EXPECT_GT(v1, 10.0);
  EXPECT_LT(v2, 0.6 * v1) << "v1 " << v1 << " µg, v2 " << v2 << " µg";
  EXPECT_GT(v2, 0.9 * kNoiseUg);
  // the one-orientation device: no set can be exported, and the reason is stored
  const auto again = fit_run(db, run);
  const auto& none = by_serial(again, "SIM-FJ-2").json["firmware_residual"];
  EXPECT_FALSE(none["available"].get<bool>());
  EXPECT_NE(none["reason"].get<std::string>().find("scale factor not determined"), std::string::npos);
}

TEST(FitLineageJob, AcceptanceIsJudgedOnTheFirmwareResidualStoredAndRecordedForTheRun) {
  // GIVEN runs whose plan snapshot has [acceptance] with a 10 µg residual limit, and devices
  // whose format-2 firmware residual is about 6 µg
  TempDb tmp;
  Rig rig;
  rig.hysteresis_ug = 15.0;
  rig.plan_toml = test::read_file(test::fixture("fixtures/plans/demo.toml"));
  test::replace_all(rig.plan_toml, "max_residual_ug = 20", "max_residual_ug = 10");
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  // WHEN the run is judged
  const auto acc = accept_run(db, run, 3600.0);
  ASSERT_EQ(acc.failure, FitJobFailure::none) << acc.message;
  ASSERT_EQ(acc.devices.size(), 2u);
  const DeviceAcceptance* two = nullptr;
  for (const auto& a : acc.devices)
    if (a.verdict.serial == "SIM-FJ-1") two = &a;
  ASSERT_NE(two, nullptr);
  // THEN the residual check's value is the stored firmware residual, and it passes 10 µg
  const auto rec = db::find_fit(db, *two->fit_id).value();
  const auto doc = nlohmann::json::parse(rec.result_json);
  const double fw = doc["firmware_residual"]["rms_ug"].get<double>();
  const VerdictCheck* residual = nullptr;
  for (const auto& c : two->verdict.checks)
    if (c.name == "residual") residual = &c;
  ASSERT_NE(residual, nullptr);
  EXPECT_EQ(residual->value, fw);
  EXPECT_EQ(residual->status, fw <= 10.0 ? CheckStatus::pass : CheckStatus::fail);
  EXPECT_EQ(doc["acceptance"]["checks"][3]["value"].get<double>(), fw);
  // and the event carries the same numbers
  std::size_t acceptance_events = 0;
  const auto events = db::events_for_run(db, run).value();
  for (const auto& e : events) {
    if (e.message.rfind("acceptance ", 0) != 0) continue;
    ++acceptance_events;
    const auto detail = nlohmann::json::parse(e.detail_json);
    if (detail["serial"] != "SIM-FJ-1") continue;
    EXPECT_EQ(detail["fit_id"], *two->fit_id);
    EXPECT_EQ(detail["checks"][3]["name"], "residual");
    EXPECT_EQ(detail["checks"][3]["value"].get<double>(), fw);
  }
  EXPECT_EQ(acceptance_events, 2u);
  // the one-orientation device has no firmware residual to judge (its b1 also holds the scale
  // factor's TC at a_i = 1 g, and fails)
  for (const auto& a : acc.devices) {
    if (a.verdict.serial != "SIM-FJ-2") continue;
    ASSERT_EQ(a.verdict.checks.size(), 5u);
    EXPECT_EQ(a.verdict.checks[3].status, CheckStatus::not_evaluated) << format_verdict_line(a.verdict);
    EXPECT_NE(a.verdict.checks[3].detail.find("one orientation"), std::string::npos);
  }
  // and `ats fit --run` afterwards returns the fit accept_run stored
  EXPECT_TRUE(by_serial(fit_run(db, run), "SIM-FJ-1").reused);
}

}  // namespace fit_lineage_job_test
}  // namespace ats::station
