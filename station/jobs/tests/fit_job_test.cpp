// fit_job_test.cpp — `ats fit` job on a real SQLite file: samples written through the
// SampleWriter from the simulated accelerometer, fitted, checked against its known truth.
#include "fit_job_fixture.hpp"

namespace ats::station {
namespace {

using namespace fit_job_fixture;

TEST(FitJob, FittingARunRecoversTheSimulatedCoefficientsWithinTheirSigma) {
  OneStoredRun s;
  FitJobRequest req;
  req.run_id = s.run;
  req.model = FitModel::bias_sf;
  req.bias_order = 1;
  req.sf_order = 1;
  const auto res = run_fit_job(s.db, req);
  ASSERT_EQ(res.failure, FitJobFailure::none) << res.message;
  const DeviceFit& d = by_serial(res, "SIM-FJ-1");
  ASSERT_TRUE(d.ok) << d.error;
  const AccelTruth& tr = s.rig.truth.at(s.rig.two_pos);
  expect_within_sigma(d.result.bias[0], tr.bias_g[0]);
  expect_within_sigma(d.result.bias[1], tr.bias_g[1]);
  expect_within_sigma(d.result.k1_ref, tr.k1_ref_ma_per_g);
  expect_within_sigma(d.result.sf[0], tr.sf_tc[0]);
  // The residual is the white noise: within 20 % of it (≈ 1000 samples).
  constexpr double kNoiseTolerance = 0.2;
  EXPECT_NEAR(d.result.residual_rms_ug, kNoiseUg, kNoiseUg * kNoiseTolerance);
}

TEST(FitJob, StoresOneFitPerDeviceWithItsRunsAndTheRunParameters) {
  OneStoredRun s;
  FitJobRequest req;
  req.run_id = s.run;
  const auto res = run_fit_job(s.db, req);
  ASSERT_TRUE(res.all_ok()) << res.message;
  ASSERT_EQ(res.devices.size(), 2u);
  for (const auto& d : res.devices) {
    ASSERT_TRUE(d.fit_id) << d.serial;
    const auto rec = db::find_fit(s.db, *d.fit_id).value();
    EXPECT_EQ(rec.device_id, std::optional<db::RowId>(d.device_id));
    EXPECT_EQ(rec.model, "bias_sf_lag_hyst");
    EXPECT_EQ(db::fit_run_ids(s.db, *d.fit_id).value(), std::vector<db::RowId>{s.run});
    const auto j = nlohmann::json::parse(rec.result_json);
    EXPECT_EQ(j["device_serial"], d.serial);
    EXPECT_EQ(j["runs"][0]["run_id"], s.run);
  }
  const auto two = params_of(s.db, s.run, s.rig.two_pos);
  for (const char* name : {"bias_tref_g", "bias_b1_g_per_c", "sf_tref", "sf_s1_per_c", "residual_rms_ug",
                           "bias_instability_ug"})
    ASSERT_TRUE(two.count(name)) << name;
  EXPECT_EQ(two.at("sf_tref").unit, "mA/g");
  EXPECT_EQ(two.at("bias_tref_g").fit_id, by_serial(res, "SIM-FJ-1").fit_id);
  ASSERT_TRUE(two.at("bias_tref_g").sigma.has_value());
  // In-run stability of white noise: the ADEV floor is at the longest τ, far below one reading's noise.
  EXPECT_LT(two.at("bias_instability_ug").value, kNoiseUg);
  EXPECT_EQ(two.count("tau_s"), 0u);  // device sensor read: τ not modelled, not stored
}

TEST(FitJob, ADeviceReadAtOneOrientationGetsABiasOnlyFitAndNoScaleFactorRow) {
  OneStoredRun s;
  FitJobRequest req;
  req.run_id = s.run;
  const auto res = run_fit_job(s.db, req);
  const DeviceFit& d = by_serial(res, "SIM-FJ-2");
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_FALSE(d.result.scale_factor_determined);
  EXPECT_NE(d.result.k1_ref.reason.find("one orientation"), std::string::npos) << d.result.k1_ref.reason;
  EXPECT_EQ(d.json["nominal_k1_source"], "default");
  const auto p = params_of(s.db, s.run, s.rig.one_pos);
  EXPECT_EQ(p.count("sf_tref"), 0u);
  EXPECT_EQ(p.count("bias_tref_g"), 1u);
}

TEST(FitJob, ADeviceOverThreeRunsIsFittedOnceWithCrossValidatedOrdersAndPerRunParameters) {
  TempDb tmp;
  Rig rig;
  std::vector<db::RowId> runs;
  for (int r = 0; r < 3; ++r) runs.push_back(write_run(tmp.path(), rig, r));
  auto db = db::Database::open(tmp.path()).value();
  FitJobRequest req;
  req.device_serial = "SIM-FJ-1";
  req.model = FitModel::bias_sf;
  req.order_select = OrderSelect::cv;
  const auto res = run_fit_job(db, req);
  ASSERT_TRUE(res.all_ok()) << res.message << (res.devices.empty() ? "" : res.devices[0].error);
  ASSERT_EQ(res.devices.size(), 1u);
  const DeviceFit& d = res.devices[0];
  EXPECT_EQ(d.result.order_method, "cv");
  EXPECT_EQ(d.result.bias_order, 1);  // the truth is linear in T
  EXPECT_EQ(d.result.sf_order, 1);
  EXPECT_EQ(db::fit_run_ids(db, *d.fit_id).value(), runs);
  EXPECT_EQ(db::fits_for_device(db, rig.two_pos).value().size(), 1u);
  for (db::RowId run : runs) EXPECT_EQ(params_of(db, run, rig.two_pos).count("bias_tref_g"), 1u) << run;
  ASSERT_TRUE(d.json.contains("stability"));
  EXPECT_EQ(d.json["stability"]["bias_tref_g"]["run_to_run"]["n"], 3);
}

TEST(FitJob, BadRequestsAreRefusedNamingWhatWasWrong) {
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  const db::RowId empty = write_run(tmp.path(), rig, 1, /*with_samples=*/false);
  auto db = db::Database::open(tmp.path()).value();
  auto expect_bad = [&](FitJobRequest req, const std::string& words) {
    const auto res = run_fit_job(db, req);
    EXPECT_EQ(res.failure, FitJobFailure::bad_input) << words;
    EXPECT_NE(res.message.find(words), std::string::npos) << res.message;
  };
  FitJobRequest unknown_run;
  unknown_run.run_id = 999;
  expect_bad(unknown_run, "run 999 not found in ");
  FitJobRequest unknown_dev;
  unknown_dev.device_serial = "NOPE-1";
  expect_bad(unknown_dev, "device 'NOPE-1' not found in ");
  FitJobRequest no_samples;
  no_samples.run_id = empty;
  expect_bad(no_samples, "run " + std::to_string(empty) + " has no samples");
  FitJobRequest cv_one_run;
  cv_one_run.run_id = run;
  cv_one_run.order_select = OrderSelect::cv;
  expect_bad(cv_one_run, "needs at least 3 runs");
}

}  // namespace
}  // namespace ats::station
