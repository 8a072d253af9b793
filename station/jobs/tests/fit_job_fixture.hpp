// fit_job_fixture.hpp — a real SQLite file with runs of two simulated accelerometers (samples
// through the SampleWriter, the simulated device's known truth kept), for the fit job's tests.
#pragma once

#include "ats/station/jobs/fit_job.hpp"

#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace ats::station::fit_job_fixture {

namespace fs = std::filesystem;

// |estimate − truth| ≤ 4σ: a correct σ fails this with probability 6e-5 per coefficient.
constexpr double kSigmas = 4.0;
constexpr double kLoadOhm = 1000.0;
constexpr double kIntervalS = 30.0;
constexpr double kNoiseUg = 5.0;  // DOMAIN.md illustrative per-reading noise

/// A database file in a fresh folder (removed with it).
struct TempDb {
  ats::test::TempDir dir{"ats_fit_job"};
  fs::path path() const { return dir / "ats.db"; }
};

// Case temperature: soak +20 °C 30 min, ramp to +60 at 1 °C/min, soak, ramp to −20, soak, back to +20.
inline double case_temp_c(double t) {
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

inline SimAccelerometerParams device_params(const std::string& serial, std::uint64_t seed, double hysteresis_ug = 0.0) {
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
  p.hysteresis_ug = hysteresis_ug;
  return p;
}

struct Rig {
  db::RowId two_pos = 0, one_pos = 0;
  std::map<db::RowId, AccelTruth> truth;
  double hysteresis_ug = 0.0;  ///< of both simulated devices (DOMAIN.md: 5–20 µg)
  std::string plan_toml;       ///< the runs' plan snapshot ("" = none: library defaults)
};

/// One run of two devices: `two_pos` read at 0° and 180°, `one_pos` only at 0°; its status
/// set to `status` at the end (a finished run: completed).
inline db::RowId write_run(const fs::path& path, Rig& rig, int run_number, bool with_samples = true,
                           db::RunStatus status = db::RunStatus::completed) {
  auto db = db::Database::open(path).value();
  rig.two_pos = db::upsert_device(db, {"SIM-FJ-1", "QA", "L1"}).value();
  rig.one_pos = db::upsert_device(db, {"SIM-FJ-2", "QA", "L1"}).value();
  db::NewRun nr;
  nr.started_at_utc = "2026-12-0" + std::to_string(run_number + 1) + "T08:00:00.000Z";
  nr.plan_toml = rig.plan_toml;
  const db::RowId run = db::create_run(db, nr).value().id;
  EXPECT_TRUE(db::add_run_device(db, {run, rig.two_pos, 1, 101, kLoadOhm}));
  EXPECT_TRUE(db::add_run_device(db, {run, rig.one_pos, 2, 103, kLoadOhm}));
  if (with_samples) {
    SimAccelerometer a(device_params("SIM-FJ-1", 11, rig.hysteresis_ug)),
        b(device_params("SIM-FJ-2", 12, rig.hysteresis_ug));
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
  EXPECT_TRUE(db::set_run_status(db, run, status));
  return run;
}

/// The first run of write_run() in a fresh store, and the store open on it.
struct OneStoredRun {
  TempDb tmp;
  Rig rig;
  db::RowId run = write_run(tmp.path(), rig, 0);
  db::Database db = db::Database::open(tmp.path()).value();
};

inline void expect_within_sigma(const fit::Coefficient& c, double truth) {
  ASSERT_EQ(c.status, fit::TermStatus::estimated) << c.name << ": " << c.reason;
  ASSERT_TRUE(c.value && c.sigma) << c.name;
  EXPECT_LE(std::abs(*c.value - truth), kSigmas * *c.sigma)
      << c.name << " = " << *c.value << " ± " << *c.sigma << ", truth " << truth;
}

inline const DeviceFit& by_serial(const FitJobResult& r, const std::string& serial) {
  for (const auto& d : r.devices)
    if (d.serial == serial) return d;
  throw std::runtime_error("no device " + serial);
}

inline std::map<std::string, db::RunParameter> params_of(db::Database& db, db::RowId run, db::RowId dev) {
  std::map<std::string, db::RunParameter> out;
  const auto all = db::run_parameters_for_run(db, run);
  for (const auto& p : all.value())
    if (p.device_id == dev) out[p.name] = p;
  return out;
}

}  // namespace ats::station::fit_job_fixture
