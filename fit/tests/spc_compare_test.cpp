// spc_compare_test.cpp — MR flags, per-device centring, the blocked (paired) station
// comparison, the t quantile and the detectable offset, against hand-worked values,
// closed forms and t tables.
#include "ats/fit/spc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace spc = ats::fit::spc;

namespace spc_compare_test {

// Sums of a few decimal numbers: agreement to rounding only.
constexpr double kArithmeticTol = 1e-12;
// t quantiles against 4-decimal tables and closed forms: the bisection stops at
// |Δp| ≤ 1e-12, which moves t by < 1e-10 here; tables are given to 1e-6.
constexpr double kTableTol = 1e-6;
constexpr double kClosedFormTol = 1e-9;

TEST(MrFlags, FlagsOnlyMovingRangesAboveTheUcl) {
  const std::vector<double> x = {0, 1, 0, 5, 4, 4};
  const auto mr = spc::moving_ranges(x);  // -, 1, 1, 5, 1, 0
  EXPECT_EQ(spc::mr_flags(mr, 2.0), (std::vector<std::size_t>{3}));
  EXPECT_TRUE(spc::mr_flags(mr, 5.0).empty());  // equal to the UCL is not above it
}

TEST(CentreByGroup, SubtractsEachGroupsOwnMean) {
  // GIVEN two devices 1 mg apart, interleaved
  const std::vector<double> x = {1000.0, 1.0, 1002.0, 3.0, 1001.0};
  const std::vector<long long> dev = {7, 8, 7, 8, 7};
  const auto c = spc::centre_by_group(x, dev);
  // THEN each value is about its own device's mean (1001 and 2): the saw-tooth is gone
  const std::vector<double> expected = {-1.0, -1.0, 1.0, 1.0, 0.0};
  ASSERT_EQ(c.size(), expected.size());
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(c[i], expected[i], kArithmeticTol) << i;
  const std::vector<long long> short_groups = {7, 8};
  EXPECT_THROW(spc::centre_by_group(x, short_groups), std::invalid_argument);
}

TEST(BlockAnova, AHandWorkedThreeByThreeTable) {
  // GIVEN 3 devices (rows) on 3 stations (columns): station means 5, 7, 8; grand 20/3
  //   SS_T = 3·Σ(col − grand)² = 14, SS_E = Σ(y − row − col + grand)² = 8
  //   F = (14/2)/(8/4) = 3.5, df (2, 4); P(F > f) = (1 + f·2/4)^−2 = 2.75^−2 (d1 = 2 closed form)
  const std::vector<std::vector<double>> y = {{4, 6, 8}, {5, 9, 7}, {6, 6, 9}};
  const auto r = spc::block_anova(y);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r.value().test.method, "block_anova");
  EXPECT_NEAR(r.value().test.statistic, 3.5, kArithmeticTol);
  EXPECT_EQ(r.value().test.df1, 2.0);
  EXPECT_EQ(r.value().test.df2, 4.0);
  EXPECT_NEAR(r.value().mse, 2.0, kArithmeticTol);
  EXPECT_NEAR(r.value().test.p_value, std::pow(2.75, -2.0), kClosedFormTol);
  ASSERT_EQ(r.value().treatment_means.size(), 3u);
  EXPECT_NEAR(r.value().treatment_means[2], 8.0, kArithmeticTol);
}

TEST(BlockAnova, TwoStationsIsThePairedTTest) {
  // GIVEN differences 2, 3, 1 between the stations: d̄ = 2, s_d = 1, t = 2/(1/√3) = √12
  const std::vector<std::vector<double>> y = {{10, 12}, {20, 23}, {30, 31}};
  const auto r = spc::block_anova(y);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r.value().test.statistic, 12.0, kArithmeticTol);  // F = t²
  // two-sided p of t with 2 df: 1 − t/√(t² + 2)
  EXPECT_NEAR(r.value().test.p_value, 1.0 - std::sqrt(12.0) / std::sqrt(14.0), kClosedFormTol);
}

TEST(BlockAnova, RemovesADeviceSpreadThatHidesAStationOffset) {
  // GIVEN 6 devices 2 mg apart, each read 10 µg higher on station B (± 1 µg noise)
  std::vector<std::vector<double>> y;
  const double noise[6] = {0.5, -0.7, 0.2, 1.0, -0.4, -0.6};
  std::vector<double> a, b;
  for (int i = 0; i < 6; ++i) {
    const double device = 2000.0 * i;
    y.push_back({device, device + 10.0 + noise[i]});
    a.push_back(y.back()[0]);
    b.push_back(y.back()[1]);
  }
  // WHEN tested blocked and as independent groups
  const auto blocked = spc::block_anova(y);
  const auto independent = spc::welch_t_test(a, b);
  ASSERT_TRUE(blocked && independent);
  // THEN the pairing finds the offset and the unpaired test cannot
  EXPECT_LT(blocked.value().test.p_value, 1e-6);
  EXPECT_GT(independent.value().p_value, 0.9);
}

TEST(BlockAnova, RefusesIncompleteOrTooSmallTables) {
  EXPECT_FALSE(spc::block_anova({{1.0, 2.0}}));
  EXPECT_FALSE(spc::block_anova({{1.0}, {2.0}}));
  EXPECT_FALSE(spc::block_anova({{1.0, 2.0}, {3.0}}));
  EXPECT_FALSE(spc::block_anova({{1.0, 2.0}, {3.0, 4.0}}));  // SS_E = 0: no error left
}

TEST(StudentTQuantile, MatchesTablesAndTheCauchyClosedForm) {
  EXPECT_NEAR(spc::student_t_quantile(0.975, 10), 2.228139, kTableTol);
  EXPECT_NEAR(spc::student_t_quantile(0.8, 10), 0.879058, kTableTol);
  EXPECT_NEAR(spc::student_t_quantile(0.975, 2), 4.302653, kTableTol);
  EXPECT_NEAR(spc::student_t_quantile(0.995, 30), 2.749996, kTableTol);
  EXPECT_NEAR(spc::student_t_quantile(0.025, 10), -2.228139, kTableTol);
  // ν = 1 (Cauchy): t_p = tan(π(p − ½))
  EXPECT_NEAR(spc::student_t_quantile(0.9, 1), std::tan(3.14159265358979323846 * 0.4), kClosedFormTol);
  EXPECT_TRUE(std::isnan(spc::student_t_quantile(1.0, 5)));
  EXPECT_TRUE(std::isnan(spc::student_t_quantile(0.5, 0)));
}

TEST(DetectableOffset, IsTheSumOfTheTwoQuantilesTimesTheStandardError) {
  // δ = (t_{0.975,10} + t_{0.8,10}) · se = (2.228139 + 0.879058) · 2
  EXPECT_NEAR(spc::detectable_offset(2.0, 10, 0.05, 0.8), (2.228139 + 0.879058) * 2.0, 2 * kTableTol * 2.0);
  EXPECT_TRUE(std::isnan(spc::detectable_offset(0.0, 10, 0.05)));
  EXPECT_TRUE(std::isnan(spc::detectable_offset(1.0, 10, 1.5)));
}

}  // namespace spc_compare_test
