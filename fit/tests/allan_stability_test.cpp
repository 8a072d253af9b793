// Allan deviation, bias instability, run-to-run statistics, drift, training settled.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ats/fit/allan.hpp"
#include "ats/fit/stability.hpp"

namespace ats::fit {
namespace {

TEST(AllanDeviation, AlternatingSequenceHasTheHandComputedValues) {
  // y = +1, −1, …, τ0 = 1 s: m = 1 → differences of neighbours ±2 → σ² = 4/2; m = 2 → pair means 0.
  std::vector<double> y(64);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = i % 2 ? -1.0 : 1.0;
  const auto a = allan_deviation(y, 1.0);
  ASSERT_GE(a.adev.size(), 2u);
  EXPECT_DOUBLE_EQ(a.tau_s[0], 1.0);
  EXPECT_NEAR(a.adev[0], std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(a.tau_s[1], 2.0);
  EXPECT_NEAR(a.adev[1], 0.0, 1e-12);
}

TEST(AllanDeviation, WhiteNoiseFallsWithSlopeMinusOneHalf) {
  constexpr double kSigmaG = 5e-6;
  std::mt19937_64 rng(61);
  std::normal_distribution<double> n(0.0, kSigmaG);
  std::vector<double> y(20000);
  for (auto& v : y) v = n(rng);
  const auto a = allan_deviation(y, 1.0);
  // σ(τ0) = σ for white noise; 20000 samples estimate it to ~1 % (3 % named margin).
  EXPECT_NEAR(a.adev[0], kSigmaG, 0.03 * kSigmaG);
  // Between τ = 1 s and 64 s the log-log slope is −½ (±0.1: fewer clusters at 64 s).
  const double slope = std::log(a.adev[6] / a.adev[0]) / std::log(a.tau_s[6] / a.tau_s[0]);
  EXPECT_NEAR(slope, -0.5, 0.1);
  EXPECT_TRUE(allan_deviation({1.0, 2.0}, 1.0).adev.empty());
  EXPECT_TRUE(allan_deviation(y, 0.0).adev.empty());
}

TEST(AllanDeviation, BiasInstabilityIsTheMinimumOverPoint664) {
  // White noise plus a ramp: ADEV falls then rises, with a minimum in between.
  std::mt19937_64 rng(62);
  std::normal_distribution<double> n(0.0, 5e-6);
  std::vector<double> y(8192);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = n(rng) + 2e-9 * static_cast<double>(i);
  const auto a = allan_deviation(y, 1.0);
  const auto bi = bias_instability(a);
  ASSERT_TRUE(bi.valid);
  double mn = 1e300, tmin = 0;
  for (std::size_t i = 0; i < a.adev.size(); ++i)
    if (a.adev[i] < mn) {
      mn = a.adev[i];
      tmin = a.tau_s[i];
    }
  EXPECT_DOUBLE_EQ(bi.min_adev, mn);
  EXPECT_DOUBLE_EQ(bi.tau_at_min_s, tmin);
  EXPECT_DOUBLE_EQ(bi.value, mn / 0.664);
  EXPECT_GT(tmin, 1.0);                  // not at the first point (noise dominates there)
  EXPECT_LT(tmin, a.tau_s.back());       // not at the last (ramp dominates there)
  EXPECT_FALSE(bias_instability(AllanDeviation{}).valid);
}

TEST(SoakSegments, FindsTheFlatPartsLongerThanTheMinimum) {
  std::vector<double> t, temp;
  for (int i = 0; i < 300; ++i) {
    t.push_back(i * 10.0);
    temp.push_back(i < 100 ? 20.0 : (i < 200 ? 20.0 + (i - 100) * 0.2 : 40.0));  // 1.2 °C/min ramp
  }
  const auto segs = soak_segments(t, temp, 0.05, 600.0);
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[0].begin, 0u);
  EXPECT_EQ(segs[0].end, 101u);  // the first ramp step is 100 → 101
  EXPECT_EQ(segs[1].begin, 200u);  // step 199 → 200 is still on the ramp
  EXPECT_EQ(segs[1].end, 300u);
}

TEST(Stability, RunToRunIsTheSampleStandardDeviation) {
  const auto r = run_to_run({1.0, 2.0, 3.0, 4.0}, {0.1, 0.1, 0.3, 0.3});
  EXPECT_EQ(r.n, 4);
  EXPECT_DOUBLE_EQ(r.mean, 2.5);
  EXPECT_NEAR(r.std_dev, std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_DOUBLE_EQ(r.mean_sigma, 0.2);
  EXPECT_DOUBLE_EQ(run_to_run({7.0}).std_dev, 0.0);
}

TEST(Stability, DriftRecoversASimulatedSlopeWithinItsSigma) {
  constexpr double kSlopeUgPerDay = 1.5, kNoiseUg = 2.0;
  std::mt19937_64 rng(63);
  std::normal_distribution<double> n(0.0, kNoiseUg);
  std::vector<double> x, y;
  for (int d = 0; d < 40; ++d) {
    x.push_back(d);
    y.push_back(1000.0 + kSlopeUgPerDay * d + n(rng));
  }
  const auto dr = drift(x, y);
  ASSERT_TRUE(dr.valid);
  EXPECT_LE(std::abs(dr.slope - kSlopeUgPerDay), 4.0 * dr.slope_sigma);
  // σ of the OLS slope: σ/√Sxx = 2/√5330 ≈ 0.027 (50 % margin for the estimated σ).
  EXPECT_NEAR(dr.slope_sigma, kNoiseUg / std::sqrt(5330.0), 0.5 * kNoiseUg / std::sqrt(5330.0));
  EXPECT_FALSE(drift({1.0, 1.0, 1.0}, {1.0, 2.0, 3.0}).valid);
}

TEST(Stability, TrainingHasSettledWhenTheLastRunsSpreadLessThanTheLimit) {
  // Run-to-run bias (µg) converging from ±20 to ±2.
  const std::vector<double> b = {30, -10, 15, 5, 1002 - 1000, -1, 1, 0, 2, -2};
  const auto s = training_settled(b, 5, 3.0);
  EXPECT_TRUE(s.settled);
  EXPECT_EQ(s.n_used, 5);
  EXPECT_LE(s.spread, 3.0);
  EXPECT_FALSE(training_settled(b, 10, 3.0).settled);
  EXPECT_FALSE(training_settled({1.0, 1.0}, 5, 3.0).settled);  // not enough runs
}

}  // namespace
}  // namespace ats::fit
