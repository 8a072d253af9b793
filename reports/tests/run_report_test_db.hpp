// run_report_test_db.hpp — a small store with known content for the report tests.
//
// One run of device SN-T1 (and SN-T2 without fit) on station ST-T: the DUT sensor ramps
// −40 → +70 °C over 2 h; the positioner alternates θ = 0° / 180° (a_i = ±1 g); readings
// are volts across a 500 Ω load made exactly from the model below (no noise), so a fit
// with these coefficients leaves zero residual:
//
//     output_ma = K1(T)·(K0(T) + a_i),  K0 = b0 + b1·d,  K1 = K1_ref·(1 + s1·d),  d = T − 25 °C
//     b0 = 1 mg, b1 = 20 µg/°C, K1_ref = 1.3 mA/g, s1 = 150 ppm/°C
//
// The fit row (optional) is to_json() of a FitResult holding exactly those numbers.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/fit/fit_json.hpp"
#include "ats/test/temp_dir.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace ats::reports::testing {

inline constexpr double kTRef_c = 25.0, kB0_g = 1e-3, kB1_g_per_c = 2e-5, kK1_ma_per_g = 1.3, kS1_per_c = 1.5e-4;
inline constexpr double kLoad_ohm = 500.0;
inline constexpr int kSamplesPerDevice = 240;  // 2 h at 30 s
inline constexpr double kInterval_s = 30.0;

inline double model_output_ma(double temp_c, double a_i_g) {
  const double d = temp_c - kTRef_c;
  return kK1_ma_per_g * (1.0 + kS1_per_c * d) * (kB0_g + kB1_g_per_c * d + a_i_g);
}

inline double dut_temp_at(int k) { return -40.0 + 110.0 * k / (kSamplesPerDevice - 1); }

inline fit::FitResult known_fit(const std::string& serial) {
  fit::FitResult f;
  f.device_serial = serial;
  f.output_unit = "mA";
  f.t_ref_c = kTRef_c;
  f.temp_min_c = -40.0;
  f.temp_max_c = 70.0;
  f.temperature_source = "device_sensor";
  f.n_samples = kSamplesPerDevice;
  f.n_runs = 1;
  auto est = [](std::string name, std::string unit, double v, double s) {
    return fit::Coefficient{std::move(name), std::move(unit), fit::TermStatus::estimated, v, s, ""};
  };
  f.bias = {est("b0", "g", kB0_g, 2e-7), est("b1", "g/degC", kB1_g_per_c, 6e-9)};
  f.k1_ref = est("K1_ref", "mA/g", kK1_ma_per_g, 3e-7);
  f.sf = {est("s1", "1/degC", kS1_per_c, 6e-9)};
  f.scale_factor_determined = true;
  f.k2 = {"K2", "g/g^2", fit::TermStatus::undetermined, std::nullopt, std::nullopt, "2 orientation(s)"};
  f.tau_s = {"tau", "s", fit::TermStatus::not_modelled, std::nullopt, std::nullopt, "device sensor read"};
  f.hysteresis_g = {"h", "g", fit::TermStatus::not_modelled, std::nullopt, std::nullopt, "switched off"};
  f.order_method = "fixed";
  f.bias_order = 1;
  f.sf_order = 1;
  f.residual_rms_ug = 4.5;
  f.residual_max_ug = 12.0;
  f.converged = true;
  return f;
}

/// A temporary folder (removed with it) and the path of the store in it.
class TempStore {
 public:
  std::filesystem::path db_path() const { return dir_ / "ats.db"; }

 private:
  test::TempDir dir_{"ats-report-test"};
};

struct TestRun {
  db::RowId run_id = 0;
  db::RowId device1 = 0, device2 = 0;
  std::string guid;
};

inline const char* kPlanToml = R"(# test plan
name = "report test"
[limits]
min_air_temp_c = -45.0
max_air_temp_c = 75.0
max_rate_c_per_min = 2.0
min_dut_temp_c = -42.0
max_dut_temp_c = 72.0
[acceptance]
max_abs_bias_mg = 5.0
max_bias_tc_ug_per_c = 10.0
max_residual_ug = 20.0
)";

/// Training events of a 4-cycle run of SN-T1 (station training.cpp detail documents): bias
/// at T_ref 1000, 1030, 1012, 1010 µg; SF 1.3·(1 + {40, −20, 5, 0} ppm) mA/g; settled at
/// cycle 4 with limits 11 µg / 16 ppm over the last 3 cycles.
inline void add_training_events(const std::filesystem::path& path, db::RowId run_id) {
  auto db = db::Database::open(path).value();
  const double bias_ug[] = {1000.0, 1030.0, 1012.0, 1010.0};
  const double sf_ppm[] = {40.0, -20.0, 5.0, 0.0};
  for (int k = 1; k <= 4; ++k) {
    nlohmann::json d{{"type", "training_unit"}, {"serial", "SN-T1"}, {"cycle", k},
                     {"status", k == 4 ? "settled" : "training"},
                     {"settled_at_cycle", k == 4 ? nlohmann::json(4) : nlohmann::json(nullptr)},
                     {"bias_tref_ug", bias_ug[k - 1]}, {"sf_tref_ma_per_g", kK1_ma_per_g * (1.0 + sf_ppm[k - 1] * 1e-6)},
                     {"bias_spread_ug", k >= 3 ? nlohmann::json(9.0) : nlohmann::json(nullptr)}, {"bias_limit_ug", 11.0},
                     {"sf_spread_ppm", k >= 3 ? nlohmann::json(12.6) : nlohmann::json(nullptr)}, {"sf_limit_ppm", 16.0},
                     {"last_n", 3}, {"reason", k == 4 ? "last 3 cycles within 11 µg and 16 ppm" : "window not full"}};
    db::NewEvent e;
    e.run_id = run_id;
    e.time_s = 1800.0 * k;
    e.kind = db::EventKind::training;
    e.message = "training: SN-T1 cycle " + std::to_string(k);
    e.detail_json = d.dump();
    if (!db::add_event(db, e)) throw std::runtime_error("add_event");
  }
}

/// Creates the run described at the top. ASSERTs on every store call.
inline TestRun make_test_run(const std::filesystem::path& path, bool with_fit) {
  TestRun t;
  auto db_r = db::Database::open(path);
  if (!db_r) throw std::runtime_error(db_r.error().message);
  db::Database& db = db_r.value();
  t.device1 = db::upsert_device(db, {"SN-T1", "QA-3000", "LOT-7"}).value();
  t.device2 = db::upsert_device(db, {"SN-T2", "QA-3000", "LOT-7"}).value();
  db::NewRun nr;
  nr.station = "ST-T";
  nr.operator_name = "<Ann & Bob>";
  nr.plan_path = "plans/test.toml";
  nr.plan_toml = kPlanToml;
  const db::RunRef ref = db::create_run(db, nr).value();
  t.run_id = ref.id;
  t.guid = ref.guid;
  for (auto [dev, slot] : {std::pair{t.device1, 1}, std::pair{t.device2, 2}}) {
    db::RunDevice rd;
    rd.run_id = t.run_id;
    rd.device_id = dev;
    rd.slot = slot;
    rd.channel = 100 + slot;
    rd.load_ohm = kLoad_ohm;
    if (!db::add_run_device(db, rd)) throw std::runtime_error("add_run_device");
  }
  {
    auto w = db::SampleWriter::open(path).value();
    std::int64_t seq = 0;
    for (int k = 0; k < kSamplesPerDevice; ++k) {
      const double t_s = k * kInterval_s;
      const double temp = dut_temp_at(k);
      const double theta = (k % 2 == 0) ? 0.0 : 180.0;
      const double a_i = std::cos(theta * 3.14159265358979323846 / 180.0);
      for (db::RowId dev : {t.device1, t.device2}) {
        db::Sample s;
        s.run_id = t.run_id;
        s.device_id = dev;
        s.seq = ++seq;
        s.time_s = t_s + (dev == t.device2 ? 1.0 : 0.0);
        s.setpoint_c = temp + 2.0;
        s.air_temp_c = temp + 1.0;
        s.fixture_temp_c = temp + 0.5;
        s.dut_temp_c = temp;
        s.position_deg = theta;
        s.raw_value = model_output_ma(temp, a_i) * kLoad_ohm / 1000.0;  // volts across the load
        s.raw_unit = "V";
        w->push(s);
      }
      db::ChamberLogEntry e;
      e.run_id = t.run_id;
      e.time_s = t_s;
      e.setpoint_c = temp + 2.0;
      e.air_temp_c = temp + 1.0;
      e.product_temp_c = temp + 0.5;
      w->push(e);
    }
    if (!w->close()) throw std::runtime_error("writer close");
  }
  auto ev = [&](double time_s, db::EventKind kind, std::string msg, std::string detail = {}) {
    db::NewEvent e;
    e.run_id = t.run_id;
    e.time_s = time_s;
    e.kind = kind;
    e.message = std::move(msg);
    e.detail_json = std::move(detail);
    if (!db::add_event(db, e)) throw std::runtime_error("add_event");
  };
  const std::string runner = R"({"runner_event":"segment_start"})";
  ev(0.0, db::EventKind::state, "idle → running: run started");
  ev(0.0, db::EventKind::info, "cycle 1 of 1", R"({"runner_event":"cycle_start"})");
  ev(0.0, db::EventKind::info, "segment 1/2: ramp to +70.0 °C at 0.92 °C/min ('heat')", runner);
  ev(1800.0, db::EventKind::fault, "sample 60: scanner timeout <ch 101>");
  ev(1830.0, db::EventKind::state, "running → suspended: instruments not answering");
  ev(2000.0, db::EventKind::state, "suspended → running: instruments answering again");
  ev(2400.0, db::EventKind::operator_action, "pause requested");
  ev(2400.0, db::EventKind::state, "paused: operator request");
  ev(3000.0, db::EventKind::state, "running: operator resume");
  ev(3600.0, db::EventKind::warning, "setpoint +75.3 °C limited to +75.0 °C (air limit)", R"({"runner_event":"limit_clip"})");
  ev(3610.0, db::EventKind::warning, "setpoint +75.2 °C limited to +75.0 °C (air limit)", R"({"runner_event":"limit_clip"})");
  ev(6000.0, db::EventKind::info, "segment 2/2: soak at +70.0 °C until |rate| < 0.050 °C/min for 10m00s", runner);
  // SN-T1's verdict carries its measured values (station to_json(DeviceVerdict)); SN-T2's is the older line only.
  ev(7200.0, db::EventKind::info, "verdict PASS  SN-T1  completeness pass  temp_band pass  abs_bias pass",
     R"({"serial":"SN-T1","overall":"pass","checks":[)"
     R"({"name":"completeness","status":"pass","value":0.996,"limit":0.99,"unit":"fraction","detail":"239 of 240 readings valid"},)"
     R"({"name":"temp_band","status":"pass","value":0,"limit":0,"unit":"readings","detail":"all readings inside"},)"
     R"({"name":"abs_bias","status":"pass","value":1.02,"limit":5,"unit":"mg","detail":"|bias| 1.02 mg"}]})");
  ev(7200.0, db::EventKind::warning,
     "verdict FAIL  SN-T2  completeness pass  temp_band pass  abs_bias fail (|b0| 6.1 mg > 5 mg)");
  if (with_fit) {
    db::NewFit nf;
    nf.model = "poly_bias_sf";
    nf.result_json = fit::to_json(known_fit("SN-T1")).dump();
    nf.device_id = t.device1;
    const db::RowId runs[] = {t.run_id};
    if (!db::insert_fit(db, nf, runs)) throw std::runtime_error("insert_fit");
  }
  if (!db::set_run_status(db, t.run_id, db::RunStatus::completed)) throw std::runtime_error("status");
  return t;
}

}  // namespace ats::reports::testing
