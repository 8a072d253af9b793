// trend_gen.hpp — a synthetic store of many runs with per-run parameters drawn
// from a known model, for the trend benchmark, the SPC tests and demos
// (`ats trend-gen`, docs/spc.md "Generator").
//
// Model (device d in lot l, run j = 1..runs_per_device on station s = (d + j) mod S),
// each draw independent normal N(μ, σ) from one std::mt19937_64 seeded with `seed`:
//   bias_tref_g         = b0_d + lot_bias_l + s·station_bias_step_g + e,
//                                                        b0_d ~ N(0, 2 mg), lot_bias_l ~ N(0, lot_bias_sigma_g),
//                                                        e ~ N(0, bias_r2r_sigma_g), + step_g for j ≥ k_d
//   sf_tref (mA/g)      = K1_d · (1 + N(0, 20 ppm)),     K1_d ~ U(1.2, 1.5)
//   bias_b1_g_per_c     = b1_d + N(0, 0.2 µg/°C),        b1_d ~ N(20, 5) µg/°C
//   sf_s1_per_c         = s1_d + N(0, 2 ppm/°C),         s1_d ~ N(150, 25) ppm/°C
//   tau_s               = τ_d + N(0, 2 s),               τ_d ~ U(30, 120) s
//   hysteresis_g        = h_d + N(0, 1 µg),              h_d ~ U(5, 20) µg
//   residual_rms_ug     = 5 + station_rms_s + N(0, 0.3), station_rms_s = 0.5·s µg
//   bias_instability_ug = 1.5 + N(0, 0.1)
// sigma column: a fixed 1σ per parameter (bias 2 µg, sf 5 ppm·K1, …).
// A fraction of the devices (every round(1/step_fraction)-th) gets a bias step of
// step_sigmas · bias_r2r_sigma_g (sign alternating) from run k_d on, k_d drawn
// uniformly in [step_run_min, step_run_max] (0 = from the runs: half and four fifths of
// runs_per_device, i.e. 25..40 for 50 runs); those runs carry a note.
// One run per device per run index (so devices × runs_per_device runs), started
// 10 minutes apart in round-robin device order from start_utc.
#pragma once

#include "ats/db/database.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ats::db {

struct TrendGenOptions {
  int devices = 200;
  int runs_per_device = 50;
  int lots = 10;
  int stations = 3;
  std::uint64_t seed = 20261213;
  double bias_r2r_sigma_g = 15e-6;   ///< run-to-run bias σ of a stable unit, g
  double lot_bias_sigma_g = 0.5e-3;  ///< spread of lot bias offsets, g
  double step_fraction = 0.1;        ///< share of devices with an injected bias step
  double step_sigmas = 6.0;          ///< step size in units of bias_r2r_sigma_g
  int step_run_min = 0;              ///< earliest 1-based run index of a step; 0 = runs_per_device / 2
  int step_run_max = 0;              ///< latest; 0 = 4/5 of runs_per_device (at least step_run_min)
  double station_bias_step_g = 0.0;  ///< bias offset of station s (0-based) = s · this, g (0 = none)
  std::string model = "QA-3000";     ///< devices.model (fixtures/models/<model>.toml)
  std::string start_utc = "2026-01-05T08:00:00.000Z";  ///< first run (must be this exact form)
};

struct InjectedStep {
  std::string serial;
  int run_index = 0;    ///< 1-based run of the device where the step starts
  double step_g = 0.0;  ///< added to bias_tref_g from that run on
};

struct TrendGenSummary {
  int devices = 0;
  int runs = 0;
  int parameter_rows = 0;
  std::vector<InjectedStep> steps;
  double seconds = 0.0;  ///< wall time spent writing
};

/// Serial of device number d (0-based): "TG-0001" … ; lots "TLOT-01" …; stations "TST-1" ….
std::string trend_gen_serial(int device_index);

/// Fill `db` (which must hold no runs yet) in ONE transaction. Fails with
/// invalid_argument (options out of range, or the store already has runs —
/// the message says how many) or the SQLite error; on failure nothing is written.
[[nodiscard]] Result<TrendGenSummary> generate_trend_store(Database& db, const TrendGenOptions& options);

}  // namespace ats::db
