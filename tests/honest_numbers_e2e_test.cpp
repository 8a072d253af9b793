// honest_numbers_e2e_test.cpp — issue #15's "done when", end to end with the `ats` binary and
// the virtual rig: the firmware residual the verdict and the report show is what the exported
// blob gives through the C99 reference, and [acceptance] fails a device on it; fits use only
// completed runs, never twice, and export and reports use the same current fit; an imported
// case-temperature CSV gets its lag.
#include "ats/db/database.hpp"
#include "ats/db/fit_samples.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats_coeff.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

namespace fs = std::filesystem;
using namespace ats;

namespace honest_numbers_e2e {

constexpr int kRunTimeoutS = 240;

fs::path write_plan(const fs::path& dir, const std::function<void(std::string&)>& edit) {
  return test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", edit);
}

test::Child spawn_run(const fs::path& plan, const fs::path& db, const station::VirtualRig& rig, const fs::path& out) {
  test::SpawnOptions o;
  o.stdout_path = out;
  o.merge_stderr = true;
  return test::Child::spawn_ats({"run", plan.string(), "--db", db.string(), "--chamber", rig.endpoints().chamber}, o);
}

/// The detail_json of the run's acceptance event of `serial`.
nlohmann::json acceptance_detail(db::Database& db, db::RowId run, const std::string& serial) {
  const auto events = db::events_for_run(db, run).value();
  for (const auto& e : events) {
    if (e.message.rfind("acceptance ", 0) != 0) continue;
    const auto d = nlohmann::json::parse(e.detail_json);
    if (d["serial"] == serial) return d;
  }
  return nullptr;
}

/// rms of (a_i,firmware − a_i) in µg over the device's samples of `run`, compensated by the C99
/// reference from `blob` — written here from the blob and the stored samples, not through ATS's
/// own firmware-residual code: one power-on, readings in the order stored, the unit reading its
/// own sensor (the fits of these runs use it: "device_sensor").
double residual_from_blob(db::Database& db, db::RowId run, db::RowId device, const std::string& blob) {
  ats_coeff_set set;
  EXPECT_EQ(ats_coeff_parse(reinterpret_cast<const std::uint8_t*>(blob.data()), blob.size(), nullptr, &set),
            ATS_COEFF_OK);
  const auto samples = db::read_device_fit_samples(db, run, device).value();
  ats_comp_state state;
  ats_comp_state_init(&state);
  double ss = 0.0;
  for (const auto& s : samples.samples) {
    ats_comp_result r;
    EXPECT_EQ(ats_coeff_compensate_step(&set, &state, s.time_s, s.output, s.dut_temp_c.value(), &r), ATS_COEFF_OK);
    const double e_ug = (r.accel_g - s.input_g) * 1e6;
    ss += e_ug * e_ug;
  }
  return std::sqrt(ss / static_cast<double>(samples.samples.size()));
}

/// How the report prints a number (reports' format_number with 4 significant digits).
/// A residual as the run report shows it: three significant digits (docs/reports.md).
std::string as_shown(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

TEST(HonestNumbers, TheVerdictTheReportAndTheExportedBlobGiveOneFirmwareResidualThatAcceptanceJudges) {
  // GIVEN the short e2e plan with an [acceptance] whose residual limit no real unit meets
  test::TempDir dir("ats-honest");
  const fs::path plan = write_plan(dir.path(), [](std::string& t) {
    t += "\n[acceptance]\nmax_abs_bias_mg = 5\nmax_bias_tc_ug_per_c = 500\nmax_sf_tc_ppm_per_c = 3000\n"
         "max_residual_ug = 0.01\nmax_noise_ug = 20\n";
  });
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  const fs::path db_path = dir / "ats.db";
  // WHEN it runs: the station fits every device at the end and judges the fit
  const int code = spawn_run(plan, db_path, *rig, dir / "run.txt").wait(std::chrono::seconds(kRunTimeoutS));
  const std::string run_out = test::read_file(dir / "run.txt");
  // THEN the run fails on the residual (the firmware residual holds at least the reading noise)
  ASSERT_EQ(code, 1) << run_out;
  EXPECT_NE(run_out.find("residual fail (firmware residual"), std::string::npos) << run_out;
  auto db = db::Database::open(db_path).value();
  const db::RowId run = 1;
  const db::RowId device = db::find_device(db, "E2E-0001").value().id;
  const auto verdict = acceptance_detail(db, run, "E2E-0001");
  ASSERT_TRUE(verdict.is_object()) << "no acceptance event";
  EXPECT_EQ(verdict["overall"], "fail");
  const auto& residual = verdict["checks"][3];
  ASSERT_EQ(residual["name"], "residual");
  EXPECT_EQ(residual["status"], "fail");
  for (const auto& c : verdict["checks"])
    if (c["name"] != "residual") EXPECT_NE(c["status"], "fail") << c.dump();
  const double verdict_ug = residual["value"].get<double>();

  // the exported blob through the C99 reference gives the same number
  const fs::path blob_path = dir / "unit.bin";
  const auto exported = test::run_ats({"export", "--device", "E2E-0001", "--format", "bin", "-o", blob_path.string(),
                                       "--db", db_path.string()});
  ASSERT_EQ(exported.code, 0) << exported.err;
  const double blob_ug = residual_from_blob(db, run, device, test::read_file(blob_path));
  // Same bytes, same readings, same arithmetic: equal to round-off of a sum of squares.
  constexpr double kSameNumberRel = 1e-12;
  EXPECT_NEAR(blob_ug, verdict_ug, kSameNumberRel * verdict_ug);
  EXPECT_GT(blob_ug, 1.0) << "the reading noise is 5 µg";

  // and the run report shows it, first among the fit's residuals and in the acceptance table
  const fs::path report = dir / "run.html";
  const auto rep = test::run_ats({"report", "--run", "1", "-o", report.string(), "--db", db_path.string()});
  ASSERT_EQ(rep.code, 0) << rep.err;
  const std::string html = test::read_file(report);
  const auto fits = db::fits_for_device(db, device).value();
  ASSERT_EQ(fits.size(), 1u) << "one fit, made by the run";
  const std::string fit_id = std::to_string(fits[0].id);
  const auto fw_row = html.find("<td>firmware residual rms / max</td><td class=\"num\">" + as_shown(verdict_ug) + " / ");
  EXPECT_NE(fw_row, std::string::npos) << as_shown(verdict_ug);
  EXPECT_LT(fw_row, html.find("<td>full-model residual rms / max</td>"));
  // the acceptance table: one row per device, the residual cell the stored number, failed
  const auto acc_row = html.find("<tr><td>E2E-0001 (fit " + fit_id + ")</td>");
  ASSERT_NE(acc_row, std::string::npos);
  EXPECT_NE(html.substr(acc_row, html.find("</tr>", acc_row) - acc_row)
                .find("<td class=\"num fail\">" + as_shown(verdict_ug) + " µg"),
            std::string::npos)
      << html.substr(acc_row, 600);
  // `ats fit --run 1` afterwards returns that same stored fit
  const auto refit = test::run_ats({"fit", "--run", "1", "--db", db_path.string()});
  EXPECT_EQ(refit.code, 0) << refit.err;
  EXPECT_NE(refit.out.find("the stored fit, nothing new stored"), std::string::npos) << refit.out;
  EXPECT_EQ(db::fits_for_device(db, device).value().size(), 1u);
}

/// Waits until run `run` has at least `readings` stored readings; false after the time limit.
bool wait_for_readings(const fs::path& db_path, db::RowId run, std::int64_t readings) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(kRunTimeoutS);
  while (std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!fs::exists(db_path)) continue;
    auto watch = db::Database::open(db_path, db::OpenOptions{.migrate = false, .read_only = true});
    if (!watch) continue;
    auto n = db::count_samples(watch.value(), run);
    if (n && n.value() >= readings) return true;
  }
  return false;
}

TEST(HonestNumbers, FitsTakeCompletedRunsOnlyNeverTwiceAndExportAndReportsUseOneCurrentFit) {
  test::TempDir dir("ats-lineage");
  // run 1: the short plan, completed
  const fs::path plan = write_plan(dir.path(), {});
  // run 2: the same with a long hold, paused (still running), then aborted
  const fs::path long_dir = dir / "long";
  fs::create_directories(long_dir);
  const fs::path long_plan = write_plan(long_dir, [](std::string& t) {
    test::replace_all(t, "duration_s = 60", "duration_s = 7200");
  });
  const fs::path db_path = dir / "ats.db";
  {
    auto rig = test::start_rig(plan);
    ASSERT_TRUE(rig);
    ASSERT_EQ(spawn_run(plan, db_path, *rig, dir / "run1.txt").wait(std::chrono::seconds(kRunTimeoutS)), 0)
        << test::read_file(dir / "run1.txt");
  }
  auto rig = test::start_rig(long_plan);
  ASSERT_TRUE(rig);
  test::Child station = spawn_run(long_plan, db_path, *rig, dir / "run2.txt");
  ASSERT_TRUE(wait_for_readings(db_path, 2, 400)) << test::read_file(dir / "run2.txt");
  station.signal(SIGUSR1);  // pause: the run stays `running`
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto ats = [&](std::vector<std::string> args) {
    args.push_back("--db");
    args.push_back(db_path.string());
    return test::run_ats(args);
  };

  // a running run is refused
  const auto running = ats({"fit", "--run", "2"});
  EXPECT_EQ(running.code, 1);
  EXPECT_NE(running.err.find("run 2 is running: a fit uses completed or imported runs only"), std::string::npos)
      << running.err;
  station.signal(SIGINT);  // abort
  EXPECT_EQ(station.wait(std::chrono::seconds(kRunTimeoutS)), 3) << test::read_file(dir / "run2.txt");
  // an aborted run is refused; with --allow-incomplete it is fitted and marked
  const auto aborted = ats({"fit", "--run", "2"});
  EXPECT_EQ(aborted.code, 1);
  EXPECT_NE(aborted.err.find("run 2 is aborted"), std::string::npos) << aborted.err;
  const auto forced = ats({"fit", "--run", "2", "--allow-incomplete"});
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_NE(forced.out.find("INCOMPLETE"), std::string::npos) << forced.out;

  // the completed run fitted twice: one fit, the second call returns it
  ASSERT_EQ(ats({"fit", "--run", "1"}).code, 0);
  const auto again = ats({"fit", "--run", "1", "--json"});
  ASSERT_EQ(again.code, 0) << again.err;
  auto db = db::Database::open(db_path).value();
  const db::RowId device = db::find_device(db, "E2E-0001").value().id;
  const auto fits = db::fits_for_device(db, device).value();
  ASSERT_EQ(fits.size(), 2u) << "the incomplete fit of run 2 and ONE fit of run 1";
  const db::RowId incomplete_id = fits[0].id, complete_id = fits[1].id;
  EXPECT_TRUE(fits[0].incomplete);
  EXPECT_FALSE(fits[1].incomplete);
  const std::string model = fits[1].model;
  EXPECT_EQ(nlohmann::json::parse(again.out)[0]["fit_id"], complete_id);

  // export takes the current fit (run 1's), not the newer-by-run incomplete one of run 2
  const fs::path blob = dir / "e.bin";
  const auto exported = ats({"export", "--device", "E2E-0001", "--format", "bin", "-o", blob.string()});
  ASSERT_EQ(exported.code, 0) << exported.err;
  EXPECT_NE(exported.out.find("E2E-0001 fit " + std::to_string(complete_id) + " "), std::string::npos)
      << exported.out;
  const auto incomplete_export = ats({"export", "--device", "E2E-0001", "--fit", std::to_string(incomplete_id),
                                      "--format", "bin", "-o", (dir / "i.bin").string()});
  EXPECT_EQ(incomplete_export.code, 1);
  EXPECT_NE(incomplete_export.err.find("--force"), std::string::npos);
  // the reports show that same fit as current
  for (const auto& [args, expected] :
       {std::pair{std::vector<std::string>{"report", "--run", "1"},
                  "<td>fit " + std::to_string(complete_id) + " (" + model + ", current)</td>"},
        std::pair{std::vector<std::string>{"report", "--device", "E2E-0001"},
                  "Fit " + std::to_string(complete_id) + " (" + model + "), the device&#39;s current fit"},
        std::pair{std::vector<std::string>{"report", "--run", "2"},
                  "not the current fit " + std::to_string(complete_id) + ", incomplete"}}) {
    auto a = args;
    a.insert(a.end(), {"-o", (dir / "r.html").string()});
    const auto r = ats(a);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(test::read_file(dir / "r.html").find(expected), std::string::npos) << args[2] << ": " << expected;
  }
  // and the trend's parameters come from it: run 1's, none from the incomplete fit
  const auto params = db::parameter_history(db, device, "bias_tref_g").value();
  ASSERT_EQ(params.size(), 1u);
  EXPECT_EQ(params[0].run_id, 1);
  EXPECT_EQ(params[0].fit_id, std::optional<db::RowId>(complete_id));
}

TEST(HonestNumbers, AnImportedCaseTemperatureCsvWithA600sLagGetsTauAndANoiseResidual) {
  // GIVEN a run measured elsewhere with the case temperature only: an instrument whose element
  // lags its case by τ = 600 s, 5 µg of noise, ±1 g every reading, 20 → 60 → −20 → 20 °C at
  // 1 °C/min with 30 min soaks, a reading every 20 s
  constexpr double kTauS = 600.0, kNoiseUg = 5.0, kIntervalS = 20.0;
  station::SimAccelerometerParams p;
  p.serial = "IMP-LAG-1";
  p.seed = 600;
  p.t_ref_c = 25.0;
  p.bias_g = {1.0e-3, 20e-6};
  p.k1_ref_ma_per_g = 1.3;
  p.sf_tc = {150e-6};
  p.tau_s = kTauS;
  p.noise_ug = kNoiseUg;
  p.run_to_run = station::RunToRunParams{0, 0, 0, 0, 4, 0, 0};
  station::SimAccelerometer unit(p);
  auto case_c = [](double t) {
    const double legs[] = {1800, 2400, 1800, 4800, 1800, 2400};  // soak, +40, soak, −80, soak, +40
    const double at[] = {20, 60, 60, -20, -20, 20};
    double t0 = 0.0, from = 20.0;
    for (int k = 0; k < 6; ++k) {
      if (t < t0 + legs[k]) return from + (at[k] - from) * (t - t0) / legs[k];
      t0 += legs[k];
      from = at[k];
    }
    return 20.0;
  };
  test::TempDir dir("ats-import-lag");
  const fs::path csv = dir / "lag.csv";
  {
    std::ofstream f(csv);
    f << "# model: QA-SIM\n# started_at: 2026-11-30T08:00:00Z\ndevice,time_s,case_temp_c,input_g,output[mA]\n";
    f.precision(17);
    int k = 0;
    for (double t = 0.0; t <= 15000.0; t += kIntervalS, ++k) {
      const double a = k % 2 == 0 ? 1.0 : -1.0;
      f << p.serial << ',' << t << ',' << case_c(t) << ',' << a << ',' << unit.output_ma(t, case_c(t), a, 0, 0) << '\n';
    }
  }
  const fs::path db = dir / "ats.db";
  const auto imported = test::run_ats({"import", csv.string(), "--db", db.string()});
  ASSERT_EQ(imported.code, 0) << imported.err;
  EXPECT_NE(imported.out.find("case temperature only"), std::string::npos) << imported.out;
  // WHEN fitted with the lag model THEN τ is estimated within 3σ of 600 s and what is left is the noise
  const auto fitted = test::run_ats({"fit", "--device", p.serial, "--model", "bias_sf_lag", "--json", "--db", db.string()});
  ASSERT_EQ(fitted.code, 0) << fitted.err;
  const auto f = nlohmann::json::parse(fitted.out)[0];
  EXPECT_EQ(f["temperature_source"], "case_lagged");
  ASSERT_EQ(f["tau_s"]["status"], "estimated") << f["tau_s"].dump();
  const double tau = f["tau_s"]["value"].get<double>(), sigma = f["tau_s"]["sigma"].get<double>();
  EXPECT_LE(std::abs(tau - kTauS), 3.0 * sigma) << tau << " ± " << sigma;
  // ~750 readings: the rms of white noise is within ~3 % (1/sqrt(2N)); 15 % allows the fit's
  // own free parameters and a seed's luck, and catches a lag left in (hundreds of µg).
  constexpr double kNoiseRelTol = 0.15;
  EXPECT_NEAR(f["residual"]["rms_ug"].get<double>(), kNoiseUg, kNoiseUg * kNoiseRelTol);
  // and firmware, with the lag in its format-2 blob, delivers the same
  EXPECT_EQ(f["firmware_residual"]["format_version"], 2);
  EXPECT_NEAR(f["firmware_residual"]["rms_ug"].get<double>(), kNoiseUg, kNoiseUg * kNoiseRelTol);
  EXPECT_GT(f["firmware_residual"]["v1"]["rms_ug"].get<double>(), 100.0) << "without the lag: ~10 °C · 20 µg/°C";
}

}  // namespace honest_numbers_e2e
