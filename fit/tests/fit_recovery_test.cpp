// Recovery of known coefficients from simulated runs (GIVEN truth, WHEN fitted, THEN within σ).
#include <gtest/gtest.h>

#include <cmath>

#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace fit_recovery_test {

using test::Profile;
using test::Truth;

// |estimate − truth| ≤ 4σ: a correct σ fails this with probability 6e-5 per coefficient.
constexpr double kSigmas = 4.0;

void expect_within_sigma(const Coefficient& c, double truth) {
  ASSERT_EQ(c.status, TermStatus::estimated) << c.name << ": " << c.reason;
  ASSERT_TRUE(c.value && c.sigma) << c.name;
  EXPECT_GT(*c.sigma, 0.0) << c.name;
  EXPECT_LE(std::abs(*c.value - truth), kSigmas * *c.sigma)
      << c.name << " = " << *c.value << " ± " << *c.sigma << ", truth " << truth;
}

Truth quadratic_truth() {
  Truth t;
  t.b = {1.0e-3, 20e-6, 0.08e-6};  // 0.08 µg/°C² is 160 µg at 45 °C from T_ref
  t.s = {150e-6, 0.4e-6};
  return t;
}

TEST(ThermalFit, RecoversKnownBiasAndScaleFactorCoefficientsWithinTheirSigma) {
  // GIVEN a heat/cool run at ±1 g with device sensor, quadratic bias and scale factor
  const Truth tr = quadratic_truth();
  const FitDataset d = test::simulate(tr, Profile{}, 11);
  FitOptions o = with_fixed_orders({}, 2, 2);
  // WHEN fitted
  const auto r = fit_thermal_model(d, o);
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  // THEN every coefficient is within kSigmas of the truth
  ASSERT_EQ(f.bias.size(), 3u);
  ASSERT_EQ(f.sf.size(), 2u);
  for (int k = 0; k < 3; ++k) expect_within_sigma(f.bias[k], tr.b[k]);
  expect_within_sigma(f.k1_ref, tr.k1_ref);
  for (int k = 0; k < 2; ++k) expect_within_sigma(f.sf[k], tr.s[k]);
  EXPECT_TRUE(f.scale_factor_determined);
  EXPECT_EQ(f.temperature_source, "device_sensor");
  EXPECT_EQ(f.tau_s.status, TermStatus::not_modelled);
}

TEST(ThermalFit, BicChoosesTheSimulatedOrdersAndReportsItsScore) {
  const Truth tr = quadratic_truth();
  Profile p;
  p.interval_s = 10.0;  // 1860 samples: the quadratic terms are many σ significant
  const auto r = fit_thermal_model(test::simulate(tr, p, 12), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  EXPECT_EQ(f.order_method, "bic");
  ASSERT_TRUE(f.order_score.has_value());
  EXPECT_EQ(f.order_candidates.size(), 36u);  // n, m ∈ 0..5
  // The chosen candidate carries the minimal score.
  for (const auto& c : f.order_candidates) EXPECT_GE(c.bic, *f.order_score);
  // At least the simulated orders; BIC may rarely add one spurious order, never drop a real one.
  EXPECT_GE(f.bias_order, 2);
  EXPECT_GE(f.sf_order, 2);
  EXPECT_LE(f.bias_order, 3);
  EXPECT_LE(f.sf_order, 3);
}

TEST(ThermalFit, CompensationResidualMatchesTheSimulatedNoise) {
  const Truth tr = quadratic_truth();
  const auto r = fit_thermal_model(test::simulate(tr, Profile{}, 13), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  // RMS of 620 residuals of 5 µg white noise: within 15 % (≈ 4σ of the RMS estimate, plus dof loss).
  constexpr double kRmsTolerance = 0.15;
  EXPECT_NEAR(f.residual_rms_ug, tr.noise_ug, kRmsTolerance * tr.noise_ug);
  EXPECT_NEAR(f.residual_sigma_ug, tr.noise_ug, kRmsTolerance * tr.noise_ug);
  // Gaussian max over 620 samples is below 5σ.
  EXPECT_LT(f.residual_max_ug, 5.0 * tr.noise_ug);
  ASSERT_FALSE(f.residual_bins.empty());
  int total = 0;
  for (const auto& b : f.residual_bins) {
    total += b.n;
    EXPECT_LE(b.rms_ug, b.max_abs_ug + 1e-12);
    EXPECT_NEAR(b.temp_hi_c - b.temp_lo_c, FitOptions{}.temp_bin_width_c, 1e-12);
  }
  EXPECT_EQ(total, f.n_samples);
}

TEST(ThermalFit, CompensateInvertsTheModelAndFlagsTemperaturesOutsideTheRange) {
  const Truth tr = quadratic_truth();
  const auto r = fit_thermal_model(test::simulate(tr, Profile{}, 14), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  // GIVEN the true output at 50 °C for a_i = 0.5 g
  const double d = 50.0 - tr.t_ref_c;
  const double k0 = tr.b[0] + tr.b[1] * d + tr.b[2] * d * d;
  const double k1 = tr.k1_ref * (1 + tr.s[0] * d + tr.s[1] * d * d);
  const double out = k1 * (k0 + 0.5);
  const Compensated c = compensate(f, out, 50.0);
  // THEN a_i comes back within the fit's uncertainty (a few µg; 5 µg named margin).
  constexpr double kCompensationToleranceG = 5e-6;
  EXPECT_NEAR(c.accel_g, 0.5, kCompensationToleranceG);
  EXPECT_FALSE(c.clipped);
  // Outside the calibrated range the temperature is clipped and flagged.
  const ModelAtTemperature hot = evaluate_model(f, f.temp_max_c + 30.0);
  EXPECT_TRUE(hot.clipped);
  EXPECT_DOUBLE_EQ(hot.temp_used_c, f.temp_max_c);
  EXPECT_DOUBLE_EQ(hot.k0_g, evaluate_model(f, f.temp_max_c).k0_g);
}

TEST(ThermalFit, BadInputIsAnErrorNamingTheSampleAndField) {
  FitDataset d = test::simulate(Truth{}, Profile{}, 15);
  d.samples[7].output = NAN;
  const auto r = fit_thermal_model(d, FitOptions{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("sample 7"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("output"), std::string::npos) << r.error().message;
  FitOptions o;
  o.order_selection = OrderSelection::fixed;
  o.bias_order = 6;
  EXPECT_FALSE(fit_thermal_model(test::simulate(Truth{}, Profile{}, 15), o));
}

TEST(ThermalFit, PerRunParametersGiveBiasAndScaleFactorOfEachRun) {
  Truth tr = quadratic_truth();
  FitDataset d;
  d.device_serial = "SIM-R";
  std::mt19937_64 rng(16);
  const double run_bias_g[] = {1.00e-3, 1.02e-3, 0.99e-3};
  for (int run = 0; run < 3; ++run) {
    Profile p;
    p.run_index = run;
    p.time_offset_s = run * 86400.0;
    tr.b[0] = run_bias_g[run];
    test::simulate_run(tr, p, rng, d);
  }
  const auto runs = per_run_parameters(d, FitOptions{}, 2, 2);
  ASSERT_EQ(runs.size(), 3u);
  for (int run = 0; run < 3; ++run) {
    EXPECT_EQ(runs[run].run_index, run);
    EXPECT_DOUBLE_EQ(runs[run].start_time_s, run * 86400.0);
    expect_within_sigma(runs[run].bias_g, run_bias_g[run]);
    expect_within_sigma(runs[run].k1_ref, tr.k1_ref);
  }
}

}  // namespace fit_recovery_test
}  // namespace ats::fit
