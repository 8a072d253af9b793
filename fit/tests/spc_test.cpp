// spc_test.cpp — I-MR limits, Nelson rules, capability, group tests and the t/F
// distributions against hand-computed and tabulated values.
#include "ats/fit/spc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace spc = ats::fit::spc;

namespace {

// Arithmetic on a handful of decimal numbers: agreement to rounding only.
constexpr double kArithmeticTol = 1e-12;
// p-values against tables / closed forms: the brief asks for 1e-4; the continued
// fraction is good to ~1e-13, so 1e-9 would pass too — 1e-4 is the contract.
constexpr double kPTol = 1e-4;
// Closed forms evaluated in double: the incomplete beta is accurate to ~1e-13.
constexpr double kClosedFormTol = 1e-10;

// A series centred on 0 with σ = 1 zones that triggers no Nelson rule: at most 3
// points on one side, 4 monotone, 4 alternating, 6 within 1σ, 2 beyond 1σ (opposite
// sides) per period; ends on 1.2 (beyond 1σ, rising from −1.1).
const std::vector<double> kStablePeriod = {0.2, -0.4, 0.5, 0.8, -0.3, -0.6, -1.1, 1.2};

std::vector<double> stable(int periods) {
  std::vector<double> x;
  for (int p = 0; p < periods; ++p) x.insert(x.end(), kStablePeriod.begin(), kStablePeriod.end());
  return x;
}

// 16 stable points (index 15 = 1.2), the crafted segment from index 16, 16 stable points.
std::vector<double> with_segment(const std::vector<double>& seg) {
  std::vector<double> x = stable(2);
  x.insert(x.end(), seg.begin(), seg.end());
  const auto tail = stable(2);
  x.insert(x.end(), tail.begin(), tail.end());
  return x;
}

// First index flagged by `rule`, or −1.
long first_flag(const std::vector<double>& x, int rule) {
  const int only[] = {rule};
  const auto flags = spc::nelson_rules(x, 0.0, 1.0, only);
  return flags.empty() ? -1 : static_cast<long>(flags.front().index);
}

}  // namespace

// ------------------------------------------------------------------ I-MR chart

TEST(ImrChart, LimitsOfAHandWorkedSeriesAreCentrePlusMinus266TimesMeanMovingRange) {
  // GIVEN x = 10 12 11 13 12: MR = 2 1 2 1, MR̄ = 1.5, x̄ = 11.6
  const std::vector<double> x = {10, 12, 11, 13, 12};
  const auto l = spc::imr_limits(x, 0, x.size());
  ASSERT_TRUE(l) << l.error().message;
  EXPECT_NEAR(l.value().centre, 11.6, kArithmeticTol);
  EXPECT_NEAR(l.value().mr_bar, 1.5, kArithmeticTol);
  EXPECT_NEAR(l.value().ucl, 11.6 + 2.66 * 1.5, kArithmeticTol);   // 15.59
  EXPECT_NEAR(l.value().lcl, 11.6 - 2.66 * 1.5, kArithmeticTol);   // 7.61
  EXPECT_NEAR(l.value().mr_ucl, 3.267 * 1.5, kArithmeticTol);      // 4.9005
  EXPECT_NEAR(l.value().sigma_within, 1.5 / 1.128, kArithmeticTol);
}

TEST(ImrChart, BaselineRangeUsesOnlyTheRunsInsideIt) {
  // Points after the baseline (a big step) must not move the limits.
  const std::vector<double> x = {10, 12, 11, 13, 12, 50, 60};
  const auto l = spc::imr_limits(x, 0, 5);
  ASSERT_TRUE(l);
  EXPECT_NEAR(l.value().centre, 11.6, kArithmeticTol);
  EXPECT_NEAR(l.value().mr_bar, 1.5, kArithmeticTol);
  // A later baseline [1, 4): 12 11 13 → x̄ = 12, MR = 1 2 → MR̄ = 1.5
  const auto l2 = spc::imr_limits(x, 1, 4);
  ASSERT_TRUE(l2);
  EXPECT_NEAR(l2.value().centre, 12.0, kArithmeticTol);
  EXPECT_NEAR(l2.value().mr_bar, 1.5, kArithmeticTol);
}

TEST(ImrChart, BaselineOutsideTheSeriesOrOfOnePointIsAnError) {
  const std::vector<double> x = {1, 2, 3};
  EXPECT_FALSE(spc::imr_limits(x, 0, 4));
  EXPECT_FALSE(spc::imr_limits(x, 2, 2));
  EXPECT_FALSE(spc::imr_limits(x, 1, 2));
}

TEST(ImrChart, MovingRangesAreAbsoluteDifferencesWithNoneForTheFirstPoint) {
  const std::vector<double> x = {1.0, 4.0, 2.0};
  const auto mr = spc::moving_ranges(x);
  ASSERT_EQ(mr.size(), 3u);
  EXPECT_FALSE(mr[0].has_value());
  EXPECT_NEAR(*mr[1], 3.0, kArithmeticTol);
  EXPECT_NEAR(*mr[2], 2.0, kArithmeticTol);
}

// ------------------------------------------------------------------ Nelson rules

TEST(NelsonRules, AStableSeriesTriggersNoRule) {
  EXPECT_TRUE(spc::nelson_rules(stable(6), 0.0, 1.0).empty());
}

TEST(NelsonRules, Rule1FlagsAPointBeyondThreeSigma) {
  EXPECT_EQ(first_flag(with_segment({3.5}), 1), 16);
  EXPECT_EQ(first_flag(with_segment({-3.5}), 1), 16);
}

TEST(NelsonRules, Rule2FlagsTheNinthPointInARowOnOneSide) {
  EXPECT_EQ(first_flag(with_segment({-0.3, -0.6, -0.2, -0.7, -0.4, -0.5, -0.3, -0.8, -0.6}), 2),
            24);
  // eight in a row are not enough
  EXPECT_EQ(first_flag(with_segment({-0.3, -0.6, -0.2, -0.7, -0.4, -0.5, -0.3, -0.8}), 2), -1);
}

TEST(NelsonRules, Rule3FlagsTheSixthPointOfASteadyRise) {
  EXPECT_EQ(first_flag(with_segment({-0.9, -0.5, -0.1, 0.3, 0.6, 0.9}), 3), 21);
  EXPECT_EQ(first_flag(with_segment({-0.9, -0.5, -0.1, 0.3, 0.6}), 3), -1);
}

TEST(NelsonRules, Rule4FlagsTheFourteenthPointAlternatingUpAndDown) {
  // 16→17 down (after 15→16 also down: the pattern starts at 16), then alternating.
  const std::vector<double> seg = {0.9, 0.1, 0.6, -0.2, 0.5, -0.3, 0.4,
                                   -0.1, 0.6, -0.2, 0.5, -0.3, 0.4, -0.4};
  EXPECT_EQ(first_flag(with_segment(seg), 4), 29);
}

TEST(NelsonRules, Rule5FlagsTwoOfThreeBeyondTwoSigmaOnOneSide) {
  EXPECT_EQ(first_flag(with_segment({2.5, 2.4}), 5), 17);
  EXPECT_EQ(first_flag(with_segment({2.5, -2.4}), 5), -1);  // opposite sides
}

TEST(NelsonRules, Rule6FlagsFourOfFiveBeyondOneSigmaOnOneSide) {
  // index 15 of the base is 1.2 (beyond 1σ): window 15..19 holds four.
  EXPECT_EQ(first_flag(with_segment({1.5, 1.3, 0.2, 1.6}), 6), 19);
}

TEST(NelsonRules, Rule7FlagsFifteenPointsInARowWithinOneSigma) {
  const std::vector<double> seg = {0.3, 0.5,  -0.2, -0.6, -0.1, 0.4, 0.6, -0.3,
                                   -0.5, 0.2, 0.1,  -0.4, -0.2, 0.5, 0.3};
  EXPECT_EQ(first_flag(with_segment(seg), 7), 30);
}

TEST(NelsonRules, Rule8FlagsEightPointsInARowBeyondOneSigmaOnEitherSide) {
  // indices 14, 15 of the base (−1.1, 1.2) are beyond 1σ too: the run is 14..21.
  EXPECT_EQ(first_flag(with_segment({-1.5, 1.4, -1.3, 1.6, -1.2, 1.5}), 8), 21);
  EXPECT_EQ(first_flag(with_segment({-1.5, 1.4, -1.3, 1.6, -1.2}), 8), -1);
}

TEST(NelsonRules, FlagsPerPointGroupsRuleNumbersByRun) {
  const std::vector<spc::NelsonFlag> flags = {{2, 5}, {2, 1}, {4, 2}};
  const auto per = spc::flags_per_point(5, flags);
  EXPECT_EQ(per[2], (std::vector<int>{1, 5}));
  EXPECT_EQ(per[4], (std::vector<int>{2}));
  EXPECT_TRUE(per[0].empty());
}

// ------------------------------------------------------------------ capability

TEST(Capability, CpAndCpkFollowTheTextbookFormulas) {
  // μ = 1, σ_w = 0.5, σ_overall = 1, limits [−2, 3]:
  // Cp = 5/3, Cpu = 2/1.5, Cpl = 3/1.5 → Cpk = 4/3; Pp = 5/6, Ppk = 2/3.
  const auto c = spc::capability(1.0, 0.5, 1.0, {-2.0, 3.0});
  ASSERT_TRUE(c);
  EXPECT_NEAR(*c.value().cp, 5.0 / 3.0, kArithmeticTol);
  EXPECT_NEAR(*c.value().cpk, 4.0 / 3.0, kArithmeticTol);
  EXPECT_NEAR(*c.value().pp, 5.0 / 6.0, kArithmeticTol);
  EXPECT_NEAR(*c.value().ppk, 2.0 / 3.0, kArithmeticTol);
}

TEST(Capability, OneSidedLimitGivesCpkButNoCp) {
  const auto c = spc::capability(1.0, 0.5, 0.5, {std::nullopt, 2.5});
  ASSERT_TRUE(c);
  EXPECT_FALSE(c.value().cp.has_value());
  EXPECT_NEAR(*c.value().cpk, 1.0, kArithmeticTol);
}

TEST(Capability, InvertedLimitsOrZeroSigmaAreErrors) {
  EXPECT_FALSE(spc::capability(0.0, 1.0, 1.0, {1.0, -1.0}));
  EXPECT_FALSE(spc::capability(0.0, 0.0, 1.0, {-1.0, 1.0}));
  EXPECT_FALSE(spc::capability(0.0, 1.0, 1.0, {}));
}

// ------------------------------------------------------------------ repeatability

TEST(Repeatability, StdDevOfAllAndOfTheLastRuns) {
  // 1 2 3 4 10: mean 4, Σ(x−x̄)² = 9+4+1+0+36 = 50 → s = √12.5;
  // last 3: 3 4 10, mean 17/3, Σ(x−x̄)² = 86/3 → s = √(43/3)
  const std::vector<double> x = {1, 2, 3, 4, 10};
  const auto r = spc::repeatability(x, 3);
  EXPECT_EQ(r.n, 5u);
  EXPECT_NEAR(r.mean, 4.0, kArithmeticTol);
  EXPECT_NEAR(r.stddev, std::sqrt(12.5), kArithmeticTol);
  EXPECT_EQ(r.last_n, 3u);
  EXPECT_NEAR(r.stddev_last, std::sqrt(43.0 / 3.0), kArithmeticTol);
}

TEST(Repeatability, NoCancellationForAScaleFactorWithPpmSpread) {
  // 1.3 mA/g ± 1e-6: the one-pass Σx² form loses all digits here.
  const std::vector<double> x = {1.3 - 1e-6, 1.3, 1.3 + 1e-6};
  constexpr double kRelTol = 1e-6;  // double carries ~1e-16·1.3 absolute: 1e-6 relative of 1e-6
  EXPECT_NEAR(spc::repeatability(x, 3).stddev, 1e-6, 1e-6 * kRelTol);
}

// ------------------------------------------------------------------ distributions

TEST(Distributions, IncompleteBetaEqualsTheBinomialSumForIntegerArguments) {
  // I_x(a, b) = Σ_{j=a}^{a+b−1} C(a+b−1, j) x^j (1−x)^{a+b−1−j}
  for (int a : {1, 2, 5}) {
    for (int b : {1, 3, 7}) {
      for (double x : {0.05, 0.3, 0.5, 0.77, 0.99}) {
        const int n = a + b - 1;
        double sum = 0.0;
        for (int j = a; j <= n; ++j) {
          const double c = std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) -
                                    std::lgamma(n - j + 1.0));
          sum += c * std::pow(x, j) * std::pow(1.0 - x, n - j);
        }
        EXPECT_NEAR(spc::incomplete_beta(a, b, x), sum, kClosedFormTol)
            << "a=" << a << " b=" << b << " x=" << x;
      }
    }
  }
}

TEST(Distributions, StudentTMatchesClosedFormsForOneAndTwoDegreesOfFreedom) {
  const double pi = std::acos(-1.0);
  for (double t : {-5.0, -1.0, 0.0, 0.3, 2.0, 12.0}) {
    EXPECT_NEAR(spc::student_t_cdf(t, 1.0), 0.5 + std::atan(t) / pi, kClosedFormTol);
    EXPECT_NEAR(spc::student_t_cdf(t, 2.0), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)),
                kClosedFormTol);
  }
}

TEST(Distributions, StudentTMatchesTabulatedCriticalValues) {
  // Two-sided 95 % / 99 % critical values (Student's t table, 9 digits).
  EXPECT_NEAR(spc::student_t_cdf(2.228138852, 10.0), 0.975, kPTol);
  EXPECT_NEAR(spc::student_t_cdf(2.845339710, 20.0), 0.995, kPTol);
  EXPECT_NEAR(spc::student_t_cdf(1.697260887, 30.0), 0.95, kPTol);
  EXPECT_NEAR(spc::student_t_cdf(-2.570581836, 5.0), 0.025, kPTol);
}

TEST(Distributions, FMatchesClosedFormAndTabulatedValues) {
  // d1 = 2: P(F ≤ f) = 1 − (1 + 2f/d2)^(−d2/2)
  for (double f : {0.1, 1.0, 3.0, 9.5}) {
    for (double d2 : {3.0, 10.0, 47.0}) {
      EXPECT_NEAR(spc::f_cdf(f, 2.0, d2), 1.0 - std::pow(1.0 + 2.0 * f / d2, -d2 / 2.0),
                  kClosedFormTol);
    }
  }
  EXPECT_NEAR(spc::f_cdf(3.708264819, 3.0, 10.0), 0.95, kPTol);  // F table 5 %
  EXPECT_NEAR(spc::f_cdf(2.710889, 5.0, 20.0), 0.95, kPTol);
  EXPECT_NEAR(spc::f_cdf(4.430690, 4.0, 20.0), 0.99, kPTol);     // F table 1 %
}

// ------------------------------------------------------------------ group tests

TEST(GroupTests, WelchTOnTwoPairsMatchesTheTwoDegreeOfFreedomClosedForm) {
  // a = {1,3}, b = {4,6}: s² = 2 each, t = −3/√2, ν = 2, p = 1 − |t|/√(2 + t²)
  const std::vector<double> a = {1, 3}, b = {4, 6};
  const auto r = spc::welch_t_test(a, b);
  ASSERT_TRUE(r);
  const double t = -3.0 / std::sqrt(2.0);
  EXPECT_NEAR(r.value().statistic, t, kArithmeticTol);
  EXPECT_NEAR(r.value().df1, 2.0, kArithmeticTol);
  EXPECT_NEAR(r.value().p_value, 1.0 - std::fabs(t) / std::sqrt(2.0 + t * t), kPTol);
}

TEST(GroupTests, AnovaOfThreeGroupsMatchesTheHandComputedF) {
  // means 2 3 4, grand 3: SSB = 6 (df 2), SSW = 6 (df 6) → F = 3,
  // p = (1 + 2F/d2)^(−d2/2) = 2^−3 = 0.125
  const std::vector<std::vector<double>> g = {{1, 2, 3}, {2, 3, 4}, {3, 4, 5}};
  const auto r = spc::one_way_anova(g);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r.value().statistic, 3.0, kArithmeticTol);
  EXPECT_NEAR(r.value().df1, 2.0, kArithmeticTol);
  EXPECT_NEAR(r.value().df2, 6.0, kArithmeticTol);
  EXPECT_NEAR(r.value().p_value, 0.125, kPTol);
}

TEST(GroupTests, WelchAnovaOfTwoGroupsIsTheSquareOfWelchT) {
  const std::vector<double> a = {1.1, 2.3, 2.9, 4.2, 5.0}, b = {3.5, 3.9, 4.4, 6.8, 7.2, 8.1};
  const auto t = spc::welch_t_test(a, b);
  const auto f = spc::welch_anova({a, b});
  ASSERT_TRUE(t);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f.value().statistic, t.value().statistic * t.value().statistic, 1e-9);
  EXPECT_NEAR(f.value().df2, t.value().df1, 1e-9);
  EXPECT_NEAR(f.value().p_value, t.value().p_value, kPTol);
}

TEST(GroupTests, TooFewValuesOrGroupsAreErrors) {
  const std::vector<double> one = {1.0}, two = {1.0, 2.0};
  EXPECT_FALSE(spc::welch_t_test(one, two));
  EXPECT_FALSE(spc::one_way_anova({{1.0, 2.0}}));
  EXPECT_FALSE(spc::welch_anova({{1.0, 2.0}, {3.0}}));
}
