// fit_job_test.cpp — `ats fit` job on a real SQLite file: samples written through the
// SampleWriter from the simulated accelerometer, fitted, checked against its known truth.
#include "ats/station/jobs/fit_job.hpp"

#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace ats::station {
namespace {

namespace fs = std::filesystem;

// |estimate − truth| ≤ 4σ: a correct σ fails this with probability 6e-5 per coefficient.
constexpr double kSigmas = 4.0;
constexpr double kLoadOhm = 1000.0;
constexpr double kIntervalS = 30.0;
constexpr double kNoiseUg = 5.0;  // DOMAIN.md illustrative per-reading noise

class TempDb {
 public:
  TempDb() {
    std::string tmpl = (fs::temp_directory_path() / "ats_fit_job_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  TempDb(const TempDb&) = delete;
  TempDb& operator=(const TempDb&) = delete;
  ~TempDb() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path path() const { return dir_ / "ats.db"; }

 private:
  fs::path dir_;
};

// Case temperature: soak +20 °C 30 min, ramp to +60 at 1 °C/min, soak, ramp to −20, soak, back to +20.
double case_temp_c(double t) {
  constexpr double kSoakS = 1800.0, kRate = 1.0 / 60.0;
  const double legs[] = {kSoakS, 40.0 / kRate, kSoakS, 80.0 / kRate, kSoakS, 40.0 / kRate};
  double t0 = 0.0;
  if (t < (t0 += legs[0])) return 20.0;
  if (t < t0 + legs[1]) return 20.0 + kRate * (t - t0);
  t0 += legs[1];
  if (t < (t0 += legs[2])) return 60.0;
  if (t < t0 + legs[3]) return 60.0 - kRate * (t - t0);
  t0 += legs[3];
  if (t < (t0 += legs[4])) return -20.0;
  if (t < t0 + legs[5]) return -20.0 + kRate * (t - t0);
  return 20.0;
}
constexpr double kProfileS = 3 * 1800.0 + 160.0 * 60.0;

SimAccelerometerParams device_params(const std::string& serial, std::uint64_t seed) {
  SimAccelerometerParams p;
  p.serial = serial;
  p.seed = seed;
  p.t_ref_c = 25.0;
  p.bias_g = {1.0e-3, 20e-6};  // 1 mg + 20 µg/°C
  p.k1_ref_ma_per_g = 1.3;
  p.sf_tc = {150e-6};          // 150 ppm/°C
  p.noise_ug = kNoiseUg;
  p.r_load_ohm = kLoadOhm;
  p.run_to_run = RunToRunParams{0, 0, 0, 0, 4, 0, 0};  // identical runs: truth is the same every run
  return p;
}

struct Rig {
  db::RowId two_pos = 0, one_pos = 0;
  std::map<db::RowId, AccelTruth> truth;
};

/// One run of two devices: `two_pos` read at 0° and 180°, `one_pos` only at 0°.
db::RowId write_run(const fs::path& path, Rig& rig, int run_number, bool with_samples = true) {
  auto db = db::Database::open(path).value();
  rig.two_pos = db::upsert_device(db, {"SIM-FJ-1", "QA", "L1"}).value();
  rig.one_pos = db::upsert_device(db, {"SIM-FJ-2", "QA", "L1"}).value();
  db::NewRun nr;
  nr.started_at_utc = "2026-12-0" + std::to_string(run_number + 1) + "T08:00:00.000Z";
  const db::RowId run = db::create_run(db, nr).value().id;
  EXPECT_TRUE(db::add_run_device(db, {run, rig.two_pos, 1, 101, kLoadOhm}));
  EXPECT_TRUE(db::add_run_device(db, {run, rig.one_pos, 2, 103, kLoadOhm}));
  if (with_samples) {
    SimAccelerometer a(device_params("SIM-FJ-1", 11)), b(device_params("SIM-FJ-2", 12));
    a.start_run(run_number);
    b.start_run(run_number);
    rig.truth[rig.two_pos] = a.truth();
    rig.truth[rig.one_pos] = b.truth();
    auto w = db::SampleWriter::open(path).value();
    std::int64_t seq = 0;
    for (double t = 0.0; t <= kProfileS; t += kIntervalS) {
      const double c = case_temp_c(t);
      auto push = [&](SimAccelerometer& s, db::RowId dev, double deg) {
        db::Sample row;
        row.run_id = run;
        row.device_id = dev;
        row.seq = seq++;
        row.time_s = t;
        row.fixture_temp_c = c;
        row.dut_temp_c = s.internal_temp_c(t, c);
        row.position_deg = deg;
        const double th = deg * M_PI / 180.0;
        row.raw_value = s.output_volts(t, c, std::cos(th), std::sin(th), 0.0);
        row.raw_unit = "V";
        w->push(row);
      };
      push(a, rig.two_pos, 0.0);
      push(b, rig.one_pos, 0.0);
      push(a, rig.two_pos, 180.0);
    }
    EXPECT_TRUE(w->close());
  }
  EXPECT_TRUE(db::set_run_status(db, run, db::RunStatus::completed));
  return run;
}

void expect_within_sigma(const fit::Coefficient& c, double truth) {
  ASSERT_EQ(c.status, fit::TermStatus::estimated) << c.name << ": " << c.reason;
  ASSERT_TRUE(c.value && c.sigma) << c.name;
  EXPECT_LE(std::abs(*c.value - truth), kSigmas * *c.sigma)
      << c.name << " = " << *c.value << " ± " << *c.sigma << ", truth " << truth;
}

const DeviceFit& by_serial(const FitJobResult& r, const std::string& serial) {
  for (const auto& d : r.devices)
    if (d.serial == serial) return d;
  throw std::runtime_error("no device " + serial);
}

std::map<std::string, db::RunParameter> params_of(db::Database& db, db::RowId run, db::RowId dev) {
  std::map<std::string, db::RunParameter> out;
  const auto all = db::run_parameters_for_run(db, run);
  for (const auto& p : all.value())
    if (p.device_id == dev) out[p.name] = p;
  return out;
}

TEST(FitJob, FittingARunRecoversTheSimulatedCoefficientsWithinTheirSigma) {
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  FitJobRequest req;
  req.run_id = run;
  req.model = FitModel::bias_sf;
  req.bias_order = 1;
  req.sf_order = 1;
  const auto res = run_fit_job(db, req);
  ASSERT_EQ(res.failure, FitJobFailure::none) << res.message;
  const DeviceFit& d = by_serial(res, "SIM-FJ-1");
  ASSERT_TRUE(d.ok) << d.error;
  const AccelTruth& tr = rig.truth.at(rig.two_pos);
  expect_within_sigma(d.result.bias[0], tr.bias_g[0]);
  expect_within_sigma(d.result.bias[1], tr.bias_g[1]);
  expect_within_sigma(d.result.k1_ref, tr.k1_ref_ma_per_g);
  expect_within_sigma(d.result.sf[0], tr.sf_tc[0]);
  // The residual is the white noise: within 20 % of it (≈ 1000 samples).
  constexpr double kNoiseTolerance = 0.2;
  EXPECT_NEAR(d.result.residual_rms_ug, kNoiseUg, kNoiseUg * kNoiseTolerance);
}

TEST(FitJob, StoresOneFitPerDeviceWithItsRunsAndTheRunParameters) {
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  FitJobRequest req;
  req.run_id = run;
  const auto res = run_fit_job(db, req);
  ASSERT_TRUE(res.all_ok()) << res.message;
  ASSERT_EQ(res.devices.size(), 2u);
  for (const auto& d : res.devices) {
    ASSERT_TRUE(d.fit_id) << d.serial;
    const auto rec = db::find_fit(db, *d.fit_id).value();
    EXPECT_EQ(rec.device_id, std::optional<db::RowId>(d.device_id));
    EXPECT_EQ(rec.model, "bias_sf_lag_hyst");
    EXPECT_EQ(db::fit_run_ids(db, *d.fit_id).value(), std::vector<db::RowId>{run});
    const auto j = nlohmann::json::parse(rec.result_json);
    EXPECT_EQ(j["device_serial"], d.serial);
    EXPECT_EQ(j["runs"][0]["run_id"], run);
  }
  const auto two = params_of(db, run, rig.two_pos);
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
  TempDb tmp;
  Rig rig;
  const db::RowId run = write_run(tmp.path(), rig, 0);
  auto db = db::Database::open(tmp.path()).value();
  FitJobRequest req;
  req.run_id = run;
  const auto res = run_fit_job(db, req);
  const DeviceFit& d = by_serial(res, "SIM-FJ-2");
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_FALSE(d.result.scale_factor_determined);
  EXPECT_NE(d.result.k1_ref.reason.find("one orientation"), std::string::npos) << d.result.k1_ref.reason;
  EXPECT_EQ(d.json["nominal_k1_source"], "default");
  const auto p = params_of(db, run, rig.one_pos);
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
  expect_bad(unknown_run, "no run with id 999");
  FitJobRequest unknown_dev;
  unknown_dev.device_serial = "NOPE-1";
  expect_bad(unknown_dev, "no device with serial 'NOPE-1'");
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
