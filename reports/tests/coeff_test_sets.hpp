// coeff_test_sets.hpp — coefficient sets shared by the reports tests (known answers).
#pragma once

#include "ats/reports/coefficient_set.hpp"

#include <random>

namespace ats::reports::testing {

// Illustrative navigation-grade values (DOMAIN.md): bias 1.2 mg, 18 µg/°C, SF 1.3 mA/g,
// 150 ppm/°C, small curvature terms; calibrated −40..+70 °C around T_ref = 20 °C.
inline CoefficientSet example_set() {
  CoefficientSet s;
  s.device_serial = "QA-2026-00417";
  s.model = "QPA-14 pendulous quartz";
  s.output_unit = "mA";
  s.t_ref_c = 20.0;
  s.cal_min_c = -40.0;
  s.cal_max_c = 70.0;
  s.bias_g = {1.2e-3, 18e-6, -4.0e-8, 2.0e-10};
  s.k1_ref = 1.3125;
  s.scale = {150e-6, -3.0e-7, 1.5e-9};
  s.fit_id = 4242;
  s.fit_guid = "5f0c9a7e-3b1d-4c2a-9e8f-1a2b3c4d5e6f";
  s.created_unix_s = 1797177600;  // 2026-12-13T16:00:00Z
  return s;
}

// Random but plausible set with n_bias b_k and n_scale s_k (deterministic for a seed).
inline CoefficientSet random_set(std::mt19937_64& rng, std::size_t n_bias, std::size_t n_scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CoefficientSet s = example_set();
  s.t_ref_c = 20.0 + 5.0 * u(rng);
  s.cal_min_c = -45.0 + 5.0 * u(rng);
  s.cal_max_c = 75.0 + 5.0 * u(rng);
  s.k1_ref = 1.35 + 0.15 * u(rng);
  s.bias_g.clear();
  s.scale.clear();
  // Magnitudes so each term stays below ~1 mg (bias) or ~1 % (scale) at 60 °C from T_ref.
  double b_mag = 2e-3, s_mag = 2e-4;
  for (std::size_t k = 0; k < n_bias; ++k, b_mag /= 60.0) s.bias_g.push_back(b_mag * u(rng));
  for (std::size_t k = 0; k < n_scale; ++k, s_mag /= 60.0) s.scale.push_back(s_mag * u(rng));
  return s;
}

// example_set() as blob format 2 with what a case-temperature fit finds (illustrative, DOMAIN.md
// magnitudes): the element lags the case by τ = 600 s, h = 12 µg on the heating / cooling
// branch, no rate term; the unit's rate estimate over 120 s with a 0.05 °C/min deadband.
inline CoefficientSet example_v2_set() {
  CoefficientSet s = example_set();
  s.format_version = kFormatV2;
  s.tau_s = 600.0;
  s.hysteresis_g = 12e-6;
  s.rate_coeff_g_per_c_per_min = 0.0;
  s.rate_window_s = 120.0;
  s.rate_deadband_c_per_min = 0.05;
  return s;
}

// random_set() as format 2: τ 0..1200 s (0 half the time: a device-sensor fit), h ±20 µg,
// c ±2 µg/(°C/min), window 60..240 s, deadband 0..0.1 °C/min.
inline CoefficientSet random_v2_set(std::mt19937_64& rng, std::size_t n_bias, std::size_t n_scale) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CoefficientSet s = random_set(rng, n_bias, n_scale);
  s.format_version = kFormatV2;
  s.tau_s = u(rng) < 0.5 ? 0.0 : 1200.0 * u(rng);
  s.hysteresis_g = 20e-6 * (2.0 * u(rng) - 1.0);
  s.rate_coeff_g_per_c_per_min = 2e-6 * (2.0 * u(rng) - 1.0);
  s.rate_window_s = 60.0 + 180.0 * u(rng);
  s.rate_deadband_c_per_min = 0.1 * u(rng);
  return s;
}

// Case temperature of a thermal cycle, °C: 20 min soak at T_ref, 1 °C/min to +70, 20 min
// soak, 1 °C/min to −40, 20 min soak (t in s). Ends at kCycleEndS.
inline constexpr double kCycleSoakS = 1200.0, kCycleRateCPerS = 1.0 / 60.0;
inline double cycle_case_temp_c(double t_ref_c, double t_s) {
  const double up_s = (70.0 - t_ref_c) / kCycleRateCPerS, down_s = 110.0 / kCycleRateCPerS;
  double t0 = 0.0;
  if (t_s < (t0 += kCycleSoakS)) return t_ref_c;
  if (t_s < t0 + up_s) return t_ref_c + kCycleRateCPerS * (t_s - t0);
  t0 += up_s;
  if (t_s < (t0 += kCycleSoakS)) return 70.0;
  if (t_s < t0 + down_s) return 70.0 - kCycleRateCPerS * (t_s - t0);
  return -40.0;
}
inline double cycle_end_s(double t_ref_c) {
  return 3 * kCycleSoakS + (70.0 - t_ref_c) / kCycleRateCPerS + 110.0 / kCycleRateCPerS;
}

}  // namespace ats::reports::testing
