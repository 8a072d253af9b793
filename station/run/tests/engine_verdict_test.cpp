#include "ats/station/run/verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ats::station {
namespace {

// Known instrument (DOMAIN.md illustrative values).
constexpr double kK1_ma_per_g = 1.3;
constexpr double kB0_g = 1.2e-3;
constexpr double kB1_g_per_c = 20e-6;
constexpr double kB2_g_per_c2 = 0.05e-6;
constexpr double kS1_per_c = 150e-6;
constexpr double kS2_per_c2 = 0.2e-6;
constexpr double kNoise_ug = 5.0;
constexpr double kTref_c = 25.0;

/// Readings over a −40..+70 °C sweep, alternating a_i = +1 and −1 (0° and 180°).
DeviceData synthetic_device(double noise_ug, bool two_positions = true, std::size_t samples = 1200) {
  DeviceData d;
  d.serial = "SN-1";
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = -40.0 + 110.0 * static_cast<double>(k) / static_cast<double>(samples - 1);
    for (double a : two_positions ? std::vector<double>{1.0, -1.0} : std::vector<double>{1.0}) {
      const double dt = t - kTref_c;
      const double k0 = kB0_g + kB1_g_per_c * dt + kB2_g_per_c2 * dt * dt;
      const double k1 = kK1_ma_per_g * (1.0 + kS1_per_c * dt + kS2_per_c2 * dt * dt);
      const double out = k1 * (k0 + a + noise_ug * 1e-6 * n01(rng));
      d.readings.push_back({t, a, out, true});
    }
  }
  d.expected_readings = d.readings.size();
  return d;
}

VerdictOptions options_with_acceptance() {
  VerdictOptions o;
  o.min_dut_temp_c = -42.0;
  o.max_dut_temp_c = 72.0;
  o.t_ref_c = kTref_c;
  o.bias_order = 2;
  o.sf_order = 2;
  o.acceptance = AcceptanceLimits{};  // defaults: 5 mg, 50 µg/°C, 300 ppm/°C, 20 µg, 20 µg
  return o;
}

TEST(EstimateLinearModel, RecoversKnownCoefficientsFromNoiseFreeData) {
  const auto e = estimate_linear_model(synthetic_device(0.0).readings, kTref_c, 2, 2);
  ASSERT_TRUE(e.has_value());
  // Noise-free and the model contains the truth: only rounding remains.
  constexpr double kRelTol = 1e-6;
  EXPECT_NEAR(e->k1_ref_ma_per_g, kK1_ma_per_g, kK1_ma_per_g * kRelTol);
  EXPECT_NEAR(e->bias_g, kB0_g, kB0_g * kRelTol);
  EXPECT_NEAR(e->bias_tc_g_per_c, kB1_g_per_c, kB1_g_per_c * kRelTol);
  EXPECT_NEAR(e->sf_tc_per_c, kS1_per_c, kS1_per_c * kRelTol);
  EXPECT_LT(e->residual_ug, 1e-3);
}

TEST(EstimateLinearModel, MeasuresTheInjectedNoiseFromSuccessiveDifferences) {
  const auto e = estimate_linear_model(synthetic_device(kNoise_ug).readings, kTref_c, 2, 2);
  ASSERT_TRUE(e.has_value());
  // 2400 readings: the rms estimate's relative standard error is ~1/sqrt(2N) ≈ 1.5 %;
  // 10 % leaves room for the seed while catching a factor sqrt(2) error.
  constexpr double kNoiseRelTol = 0.10;
  EXPECT_NEAR(e->noise_ug, kNoise_ug, kNoise_ug * kNoiseRelTol);
  EXPECT_NEAR(e->residual_ug, kNoise_ug, kNoise_ug * kNoiseRelTol);
  // b1 standard error ≈ σ/(sqrt(N)·sd(ΔT)) ≈ 5 µg/(49·32 °C) ≈ 0.003 µg/°C; allow 30×.
  constexpr double kBiasTcTol_g_per_c = 0.1e-6;
  EXPECT_NEAR(e->bias_tc_g_per_c, kB1_g_per_c, kBiasTcTol_g_per_c);
}

TEST(EstimateLinearModel, CannotSeparateBiasFromScaleFactorAtOneAngle) {
  EXPECT_FALSE(estimate_linear_model(synthetic_device(kNoise_ug, false).readings, kTref_c, 2, 2).has_value());
}

TEST(EvaluateDevice, PassesAGoodDeviceOnEveryCheck) {
  const DeviceVerdict v = evaluate_device(synthetic_device(kNoise_ug), options_with_acceptance());
  EXPECT_EQ(v.overall, OverallVerdict::pass) << format_verdict_line(v);
  EXPECT_EQ(v.checks.size(), 7u);
}

TEST(EvaluateDevice, FailsTheBiasTcCheckWhenTheLimitIsBelowTheDevice) {
  VerdictOptions o = options_with_acceptance();
  o.acceptance->max_bias_tc_ug_per_c = 15.0;  // device has 20 µg/°C
  const DeviceVerdict v = evaluate_device(synthetic_device(kNoise_ug), o);
  EXPECT_EQ(v.overall, OverallVerdict::fail);
  for (const auto& c : v.checks)
    EXPECT_EQ(c.status, c.name == "bias_tc" ? CheckStatus::fail : CheckStatus::pass) << c.name;
}

TEST(EvaluateDevice, ADeviceWithTooManyMissingReadingsIsInconclusiveNotFailed) {
  DeviceData d = synthetic_device(kNoise_ug);
  for (std::size_t i = 0; i < d.readings.size(); i += 50) d.readings[i].valid = false;  // 2 % lost
  const DeviceVerdict v = evaluate_device(d, options_with_acceptance());
  EXPECT_EQ(v.checks[0].name, "completeness");
  EXPECT_EQ(v.checks[0].status, CheckStatus::not_evaluated);
  EXPECT_NEAR(v.checks[0].value, 0.98, 1e-3);
  EXPECT_NE(v.checks[0].detail.find("too many missing"), std::string::npos) << v.checks[0].detail;
  EXPECT_EQ(v.overall, OverallVerdict::inconclusive);
}

TEST(EvaluateDevice, FailsTheTemperatureBandWhenADeviceLeftTheLimits) {
  DeviceData d = synthetic_device(kNoise_ug);
  d.readings[10].temp_c = 80.0;
  const DeviceVerdict v = evaluate_device(d, options_with_acceptance());
  EXPECT_EQ(v.checks[1].name, "temp_band");
  EXPECT_EQ(v.checks[1].status, CheckStatus::fail);
  EXPECT_DOUBLE_EQ(v.checks[1].value, 1.0);
}

TEST(EvaluateDevice, IsInconclusiveWhenAcceptanceNeedsTwoAnglesAndHasOne) {
  const DeviceVerdict v = evaluate_device(synthetic_device(kNoise_ug, false), options_with_acceptance());
  EXPECT_EQ(v.overall, OverallVerdict::inconclusive);
}

TEST(EvaluateDevice, WithoutAcceptanceChecksOnlyCompletenessAndBand) {
  VerdictOptions o = options_with_acceptance();
  o.acceptance.reset();
  const DeviceVerdict v = evaluate_device(synthetic_device(kNoise_ug, false), o);
  EXPECT_EQ(v.checks.size(), 2u);
  EXPECT_EQ(v.overall, OverallVerdict::pass);
}

TEST(EvaluateDevice, ADeviceWithoutReadingsCannotBeJudged) {
  DeviceData d;
  d.serial = "SN-0";
  d.expected_readings = 10;
  const DeviceVerdict v = evaluate_device(d, VerdictOptions{});
  EXPECT_EQ(v.checks[0].status, CheckStatus::not_evaluated);
  EXPECT_EQ(v.overall, OverallVerdict::inconclusive);
}

}  // namespace
}  // namespace ats::station
