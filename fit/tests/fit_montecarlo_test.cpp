// Monte-Carlo check that the reported σ are honest: 95 % intervals cover ~95 % of the truths.
#include <gtest/gtest.h>

#include <cmath>

#include "ats/fit/thermal_fit.hpp"
#include "fit_coverage.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace {

TEST(ThermalFitMonteCarlo, NinetyFivePercentIntervalsCoverBetween92And98Percent) {
  // GIVEN 200 small datasets (310 samples each, fixed seeds) from one linear truth
  constexpr int kDatasets = 200;
  using test::kZ95;
  test::Truth tr;  // b0 1 mg, 20 µg/°C, K1 1.3 mA/g, 150 ppm/°C, 5 µg noise
  test::Profile p;
  p.interval_s = 60.0;
  FitOptions o = with_fixed_orders({}, 1, 1);
  o.hysteresis = false;
  int covered = 0, total = 0;
  for (int k = 0; k < kDatasets; ++k) {
    const auto r = fit_thermal_model(test::simulate(tr, p, 1000 + k), o);
    ASSERT_TRUE(r) << r.error().message;
    const FitResult& f = r.value();
    const std::pair<const Coefficient*, double> checks[] = {
        {&f.bias[0], tr.b[0]}, {&f.bias[1], tr.b[1]}, {&f.k1_ref, tr.k1_ref}, {&f.sf[0], tr.s[0]}};
    for (const auto& [c, truth] : checks) {
      ASSERT_TRUE(c->value && c->sigma) << c->name << ": " << c->reason;
      covered += std::abs(*c->value - truth) <= kZ95 * *c->sigma;
      ++total;
    }
  }
  // THEN coverage over 800 intervals is within [92 %, 98 %] (binomial sd ≈ 0.8 %).
  const double coverage = static_cast<double>(covered) / total;
  EXPECT_GE(coverage, 0.92);
  EXPECT_LE(coverage, 0.98);
  std::printf("coverage of 95 %% intervals: %.4f over %d\n", coverage, total);
}


TEST(ThermalFitMonteCarlo, IntervalsCoverUnderLaggedTemperatureNoise) {
  // GIVEN issue #15's scenario (fit_coverage.hpp: τ = 600 s, 0.01 °C case-reading noise), 100 seeds;
  // the per-coefficient figure on 5000 seeds is coverage_bench (scripts/bench)
  constexpr int kSeeds = 100;
  const auto cov = test::lag_noise_coverage(kSeeds, 3000);
  // THEN pooled over the 7 coefficients (700 intervals) the coverage is 95 % within ±3 %: the
  // binomial sd is 0.8 % for independent intervals; the coefficients of one dataset are
  // correlated, which can widen it up to √7 × in the worst case — ±3 % is about 3 sd of that
  // middle ground. (At this noise the residual-variance σ miss by little — K1_ref std(z) 1.08 on
  // 5000 seeds — so this test alone cannot tell them apart; the next one can.)
  int covered = 0, total = 0;
  for (const auto& c : cov) {
    covered += c.covered;
    total += c.total;
    std::printf("%-7s coverage %.3f  std(z) %.3f\n", c.name.c_str(), c.coverage(), c.z_std());
  }
  const double pooled = static_cast<double>(covered) / total;
  EXPECT_NEAR(pooled, 0.95, 0.03);
  // AND no coefficient's z is inflated: std(z) of 100 draws has a sampling sd of ≈ 7 %, so 1.2 is
  // about 3 sd above 1.
  for (const auto& c : cov) EXPECT_LT(c.z_std(), 1.2) << c.name;
}

TEST(ThermalFitMonteCarlo, TemperatureNoiseIsInTheSigmaOfEveryLaggedCoefficient) {
  // GIVEN the same scenario with 0.05 °C of case-reading noise, where the residual-variance σ
  // (temperature taken as exact) are far too small: on these 100 seeds std(z) 1.52–1.79 and
  // coverage 75–82 % for K1_ref, s1, s2 and τ (this test fails with them)
  constexpr int kSeeds = 100;
  test::CoverageScenario sc;
  sc.case_noise_c = sc.temp_noise_c = 0.05;
  const auto cov = test::lag_noise_coverage(kSeeds, 3000, sc);
  // THEN every coefficient's std(z) is 1 within what 100 draws allow: the sampling sd of std(z) is
  // 1/√(2·100) ≈ 7 %; [0.75, 1.3] is 3.5 sd below and 4 sd above 1, and the residual-variance σ
  // fail it by 3 sd or more.
  constexpr double kZStdLow = 0.75, kZStdHigh = 1.3;
  for (const auto& c : cov) {
    std::printf("%-7s coverage %.3f  std(z) %.3f\n", c.name.c_str(), c.coverage(), c.z_std());
    EXPECT_GT(c.z_std(), kZStdLow) << c.name;
    EXPECT_LT(c.z_std(), kZStdHigh) << c.name;
  }
}

}  // namespace
}  // namespace ats::fit
