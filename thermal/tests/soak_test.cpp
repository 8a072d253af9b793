// Rate estimation and the soak "stable" criterion.
#include "ats/thermal/soak.hpp"
#include "ats/thermal/soak_rate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ats::thermal {
namespace {

TEST(SlopeCPerMin, RecoversTheSlopeOfAStraightLine) {
  std::vector<TimedTemp> s;
  for (int i = 0; i < 20; ++i) s.push_back({i * 5.0, 20.0 + 0.75 * (i * 5.0) / 60.0});
  const auto slope = slope_c_per_min(s);
  ASSERT_TRUE(slope);
  EXPECT_NEAR(*slope, 0.75, 1e-12);  // exact data: only rounding
}

TEST(SlopeCPerMin, IsUndefinedForTooFewOrNonFiniteSamples) {
  EXPECT_FALSE(slope_c_per_min({}));
  EXPECT_FALSE(slope_c_per_min({{0.0, 1.0}}));
  EXPECT_FALSE(slope_c_per_min({{0.0, 1.0}, {0.0, 2.0}}));
  EXPECT_FALSE(slope_c_per_min({{0.0, 1.0}, {5.0, NAN}}));
}

TEST(SlidingRate, ForgetsSamplesOlderThanTheWindow) {
  SlidingRate rate(60.0);
  // A fast ramp, then flat: after a full flat window the slope is 0.
  for (int i = 0; i <= 12; ++i) rate.add(i * 5.0, i * 1.0);
  for (int i = 13; i <= 40; ++i) rate.add(i * 5.0, 12.0);
  ASSERT_TRUE(rate.rate_c_per_min());
  EXPECT_NEAR(*rate.rate_c_per_min(), 0.0, 1e-12);
}

TEST(SoakDetector, BecomesStableOnlyAfterTheRateStaysLowForStableFor) {
  constexpr double kStableRate = 0.05, kStableForS = 300.0, kWindowS = 120.0, kPeriodS = 5.0;
  SoakDetector soak(kStableRate, kStableForS, kWindowS);
  // Exponential settling with τ = 300 s from 2 °C above target: rate 0.4 °C/min at start.
  double first_stable_s = -1.0, first_below_s = -1.0;
  for (double t = 0.0; t < 4000.0; t += kPeriodS) {
    const double temp = 70.0 + 2.0 * std::exp(-t / 300.0);
    const bool stable = soak.update(t, temp);
    if (first_below_s < 0 && soak.rate_c_per_min() && std::abs(*soak.rate_c_per_min()) < kStableRate)
      first_below_s = t;
    if (stable && first_stable_s < 0) first_stable_s = t;
  }
  ASSERT_GT(first_below_s, 0.0);
  // True |rate| = 0.4·e^{−t/300} < 0.05 from t = 624 s; the window-averaged
  // slope lags by about half a window (60 s).
  constexpr double kLagToleranceS = kWindowS;
  EXPECT_NEAR(first_below_s, 624.0, kLagToleranceS);
  EXPECT_NEAR(first_stable_s - first_below_s, kStableForS, kPeriodS);
}

TEST(SoakDetector, NeverCallsARampStable) {
  SoakDetector soak(0.05, 60.0, 120.0);
  for (double t = 0.0; t < 3600.0; t += 5.0) EXPECT_FALSE(soak.update(t, 20.0 + 0.1 * t / 60.0));
}

TEST(SoakDetector, ANaNReadingRestartsTheCriterion) {
  SoakDetector soak(0.05, 60.0, 60.0);
  double t = 0.0;
  for (; t < 200.0; t += 5.0) soak.update(t, 50.0);
  ASSERT_TRUE(soak.is_stable());
  EXPECT_FALSE(soak.update(t, NAN));
  EXPECT_FALSE(soak.update(t + 5.0, 50.0));  // history gone: window must refill
}

TEST(RateUniformity, IsZeroForAPerfectRampAndSeesAKink) {
  std::vector<TimedTemp> trace;
  for (double t = 0.0; t <= 3600.0; t += 5.0) trace.push_back({t, 20.0 + t / 60.0});
  auto u = rate_uniformity(trace, 1.0, 600.0, 3600.0, 300.0, 30.0);
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->max_error_fraction, 0.0, 1e-9);
  // Now 10 % slower after 1800 s: windows past the kink see −10 %.
  for (auto& s : trace)
    if (s.t_s > 1800.0) s.temp_c = 50.0 + 0.9 * (s.t_s - 1800.0) / 60.0;
  u = rate_uniformity(trace, 1.0, 600.0, 3600.0, 300.0, 30.0);
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->max_error_fraction, 0.10, 1e-9);
  EXPECT_FALSE(rate_uniformity(trace, 1.0, 0.0, 100.0, 300.0, 30.0));  // no window fits
}

TEST(SlidingRate, NoiseOnTheSlopeIsAsSmallAsTheLeastSquaresFormulaSays) {
  // σ_slope = σ / √Σ(t−t̄)², Σ(t−t̄)² = N(N²−1)/12·h² = 25·624/12·25 s² = 32500 s²
  // → 0.02 / 180.3 °C/s = 0.00666 °C/min.
  constexpr double kSigmaC = 0.02;
  const double kExpectedSlopeSigma = 0.02 / std::sqrt(32500.0) * 60.0;  // std::sqrt is not constexpr in clang
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, kSigmaC);
  double sum_sq = 0.0;
  constexpr int kTrials = 400;
  for (int k = 0; k < kTrials; ++k) {
    SlidingRate rate(120.0);
    for (int i = 0; i <= 24; ++i) rate.add(i * 5.0, 30.0 + noise(rng));
    sum_sq += std::pow(*rate.rate_c_per_min(), 2);
  }
  const double sigma = std::sqrt(sum_sq / kTrials);
  // 400 trials: the rms estimate itself scatters by ~1/√(2·400) ≈ 3.5 %; allow 15 %.
  EXPECT_NEAR(sigma, kExpectedSlopeSigma, 0.15 * kExpectedSlopeSigma);
}

}  // namespace
}  // namespace ats::thermal
