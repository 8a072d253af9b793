// plan_covariance_test.cpp — predicted covariance of a plan against closed forms, and
// the naming of terms a plan cannot determine.
#include "ats/fit/plan_covariance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::fit {
namespace {

// Predicted σ and the closed form are the same algebra in double precision: agreement
// to 1e-9 relative leaves room only for round-off in the eigen-decomposition.
constexpr double kClosedFormRelTol = 1e-9;
constexpr double kNoiseUg = 5.0;
constexpr double kK1 = 1.3;

// Device sensor read; every temperature visited at a_i = +1 g and −1 g (two positions
// read at the same time); a linear ramp from t0 to t1 then back (heating and cooling).
std::vector<FitSample> two_position_ramp(double t0_c, double t1_c, int steps, bool cool_back = true) {
  std::vector<FitSample> out;
  double time = 0.0;
  auto add = [&](double temp) {
    for (double a : {1.0, -1.0}) {
      FitSample s;
      s.time_s = time;
      s.input_g = a;
      s.device_temp_c = temp;
      s.case_temp_c = temp;
      out.push_back(s);
    }
    time += 10.0;
  };
  for (int k = 0; k <= steps; ++k) add(t0_c + (t1_c - t0_c) * k / steps);
  if (cool_back)
    for (int k = 1; k <= steps; ++k) add(t1_c - (t1_c - t0_c) * k / steps);
  return out;
}

FitOptions linear_options() {
  FitOptions o = with_fixed_orders({}, 1, 0);
  o.t_ref_c = 25.0;
  o.hysteresis = false;
  o.k2_and_misalignment = false;
  return o;
}

NominalCoefficients zero_bias() {
  NominalCoefficients n;
  n.t_ref_c = 25.0;
  n.bias_g = {0.0, 0.0};
  n.k1_ref_per_g = kK1;
  return n;
}

TEST(PlanCovariance, LinearBiasAndScaleFactorMatchTheClosedFormOfStraightLineRegression) {
  // GIVEN y = K1_ref·(b0 + b1·d + a_i) + noise, a_i = ±1 at every temperature (so the
  // K1_ref column is orthogonal to the bias columns) and white noise σ (input-referred)
  const auto samples = two_position_ramp(-20.0, 60.0, 80);
  PlanNoise noise;
  noise.output_noise_ug = kNoiseUg;
  // WHEN the plan's covariance is predicted
  auto r = predict_plan_covariance(samples, zero_bias(), noise, linear_options());
  ASSERT_TRUE(r) << r.error().message;
  const PlanCovariance& c = r.value();
  // THEN σ(b1) = σ/√Σ(d−d̄)², σ(b0) = σ·√(1/N + d̄²/Σ(d−d̄)²), σ(K1)/K1 = σ/√N
  const double sg = kNoiseUg * 1e-6;
  double sum_d = 0.0, n = 0.0;
  for (const auto& s : samples) sum_d += *s.device_temp_c - 25.0, n += 1.0;
  const double mean_d = sum_d / n;
  double sxx = 0.0;
  for (const auto& s : samples) sxx += std::pow(*s.device_temp_c - 25.0 - mean_d, 2);
  const double sb1 = sg / std::sqrt(sxx);
  const double sb0 = sg * std::sqrt(1.0 / n + mean_d * mean_d / sxx);
  const double sk1 = kK1 * sg / std::sqrt(n);
  ASSERT_NE(c.find("b0"), nullptr);
  EXPECT_NEAR(*c.find("b0")->sigma, sb0, kClosedFormRelTol * sb0);
  EXPECT_NEAR(*c.find("b1")->sigma, sb1, kClosedFormRelTol * sb1);
  EXPECT_NEAR(*c.find("K1_ref")->sigma, sk1, kClosedFormRelTol * sk1);
  EXPECT_EQ(c.find("b1")->error_unit, "ug");
  EXPECT_NEAR(*c.find("b1")->error_at_max, sb1 * (60.0 - 25.0) * 1e6, kClosedFormRelTol * sb1 * 35e6);
  // AND the compensation residual at 1 g is var(b0 + b1·d) + var(K1)/K1², largest at a range end
  auto res_at = [&](double d) {
    const double cov01 = -sg * sg * mean_d / sxx;
    return std::sqrt(sb0 * sb0 + 2 * d * cov01 + d * d * sb1 * sb1 + sk1 * sk1 / (kK1 * kK1)) * 1e6;
  };
  const double expect_max = std::max(res_at(-45.0), res_at(35.0));
  EXPECT_NEAR(c.residual_max_ug, expect_max, kClosedFormRelTol * expect_max);
  EXPECT_TRUE(c.compensation_determined);
}

TEST(PlanCovariance, TemperatureSensorNoiseWidensTheScaleFactorTemperatureCoefficient) {
  // GIVEN a scale-factor TC of 150 ppm/°C (∂y/∂T ≠ 0 at ±1 g) and a first-order SF model
  auto nom = zero_bias();
  nom.sf_per_c = {150e-6};
  auto opt = linear_options();
  opt.sf_order = 1;
  const auto samples = two_position_ramp(-20.0, 60.0, 80);
  PlanNoise quiet, noisy;
  noisy.temp_noise_c = 0.05;
  // WHEN predicted without and with sensor noise
  auto a = predict_plan_covariance(samples, nom, quiet, opt);
  auto b = predict_plan_covariance(samples, nom, noisy, opt);
  ASSERT_TRUE(a && b);
  // THEN the noisy sensor gives the larger σ (sandwich covariance with v_i > σ²)
  EXPECT_GT(*b.value().find("s1")->sigma, *a.value().find("s1")->sigma);
}

TEST(PlanCovariance, OneOrientationLeavesTheScaleFactorUndeterminedWithTheFitsReason) {
  // GIVEN every reading at a_i = +1 g
  auto samples = two_position_ramp(-20.0, 60.0, 40);
  std::vector<FitSample> up;
  for (const auto& s : samples)
    if (s.input_g > 0) up.push_back(s);
  // WHEN predicted
  auto r = predict_plan_covariance(up, zero_bias(), PlanNoise{}, linear_options());
  ASSERT_TRUE(r) << r.error().message;
  // THEN K1_ref is undetermined, the reason names one orientation, and the compensation
  // is flagged as not determined; the bias terms still have a σ
  const PredictedTerm* k1 = r.value().find("K1_ref");
  ASSERT_NE(k1, nullptr);
  EXPECT_EQ(k1->status, TermStatus::undetermined);
  EXPECT_NE(k1->reason.find("one orientation"), std::string::npos) << k1->reason;
  EXPECT_FALSE(r.value().compensation_determined);
  EXPECT_TRUE(r.value().find("b1")->sigma.has_value());
}

TEST(PlanCovariance, HeatingOnlyLeavesHysteresisUndetermined) {
  // GIVEN a ramp up only, hysteresis switched on
  const auto samples = two_position_ramp(-20.0, 60.0, 80, /*cool_back=*/false);
  auto opt = linear_options();
  opt.hysteresis = true;
  // WHEN predicted
  auto r = predict_plan_covariance(samples, zero_bias(), PlanNoise{}, opt);
  ASSERT_TRUE(r) << r.error().message;
  // THEN h is undetermined because the plan has no cooling
  const PredictedTerm* h = r.value().find("h");
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(h->status, TermStatus::undetermined);
  EXPECT_NE(h->reason.find("both heating and cooling"), std::string::npos) << h->reason;
}

TEST(PlanCovariance, LagWithoutTransientIsUndeterminedAndBiasOffsetAloneIsEstimated) {
  // GIVEN no device sensor, the case held at one temperature, lag fitting on
  auto samples = two_position_ramp(20.0, 20.0, 60);
  for (auto& s : samples) s.device_temp_c.reset();
  auto opt = linear_options();
  opt.lag = LagMode::auto_fit;
  auto nom = zero_bias();
  nom.tau_s = 60.0;
  // WHEN predicted
  auto r = predict_plan_covariance(samples, nom, PlanNoise{}, opt);
  ASSERT_TRUE(r) << r.error().message;
  // THEN τ: no transient; b1: temperature span too small; b0 and K1_ref estimated
  const auto& c = r.value();
  EXPECT_EQ(c.find("tau")->status, TermStatus::undetermined);
  EXPECT_NE(c.find("tau")->reason.find("no transient"), std::string::npos) << c.find("tau")->reason;
  EXPECT_EQ(c.find("b1")->status, TermStatus::undetermined);
  EXPECT_TRUE(c.find("b0")->sigma.has_value());
  EXPECT_TRUE(c.find("K1_ref")->sigma.has_value());
}

TEST(PlanCovariance, ShiftingTheReferenceKeepsTheModelAtEveryTemperature) {
  // GIVEN coefficients about 20 °C
  NominalCoefficients n;
  n.t_ref_c = 20.0;
  n.bias_g = {1e-3, 2e-5, 5e-8};
  n.k1_ref_per_g = 1.3;
  n.sf_per_c = {1.5e-4, -3e-7};
  // WHEN re-expanded about 25 °C
  const NominalCoefficients s = shift_reference(n, 25.0);
  // THEN K0(T) and K1(T) agree to round-off at −40 and +70 °C
  constexpr double kRoundOff = 1e-12;  // relative, a few polynomial evaluations
  for (double t : {-40.0, 70.0}) {
    const double d0 = t - 20.0, d1 = t - 25.0;
    const double k0a = n.bias_g[0] + n.bias_g[1] * d0 + n.bias_g[2] * d0 * d0;
    const double k0b = s.bias_g[0] + s.bias_g[1] * d1 + s.bias_g[2] * d1 * d1;
    const double k1a = n.k1_ref_per_g * (1 + n.sf_per_c[0] * d0 + n.sf_per_c[1] * d0 * d0);
    const double k1b = s.k1_ref_per_g * (1 + s.sf_per_c[0] * d1 + s.sf_per_c[1] * d1 * d1);
    EXPECT_NEAR(k0a, k0b, kRoundOff * std::abs(k0a) + 1e-18);
    EXPECT_NEAR(k1a, k1b, kRoundOff * k1a);
  }
}

TEST(PlanCovariance, RefusesNonPositiveNoise) {
  PlanNoise bad;
  bad.output_noise_ug = 0.0;
  auto r = predict_plan_covariance(two_position_ramp(0, 40, 20), zero_bias(), bad, linear_options());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("noise"), std::string::npos);
}

}  // namespace
}  // namespace ats::fit
