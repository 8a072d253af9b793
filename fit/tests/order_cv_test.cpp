// Leave-one-run-out cross-validation of the polynomial orders.
#include <gtest/gtest.h>

#include <cmath>

#include "../src/order_cv.hpp"
#include "ats/fit/fit_json.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace {

using test::Profile;
using test::Truth;

// GIVEN four heat/cool runs of one device whose bias is a known cubic in T.
// b3 = 2e-9 g/°C³ is 180 µg at 45 °C from T_ref: far above the 5 µg noise, so the
// quadratic model cannot fit the held-out run, while orders 4 and 5 add nothing.
Truth cubic_truth() {
  Truth t;
  t.b = {1.0e-3, 20e-6, 0.05e-6, 2e-9};
  t.s = {150e-6};
  t.noise_ug = 5.0;
  return t;
}

FitDataset four_runs(const Truth& tr) {
  FitDataset d;
  d.device_serial = "SIM-CV";
  std::mt19937_64 rng(7);
  for (int r = 0; r < 4; ++r) {
    Profile p;
    p.interval_s = 60.0;  // 310 samples per run keeps the 36 × 4 fold solves fast
    p.soak_s = 1200.0;
    p.run_index = r;
    test::simulate_run(tr, p, rng, d);
  }
  return d;
}

FitOptions cv_options() {
  FitOptions o;
  o.order_selection = OrderSelection::cross_validation;
  o.t_ref_c = 25.0;
  return o;
}

TEST(OrderCrossValidation, PicksTheTrueCubicBiasOrderNotTheHighestOne) {
  const auto fit = fit_thermal_model(four_runs(cubic_truth()), cv_options());
  ASSERT_TRUE(fit) << fit.error().message;
  const FitResult& r = fit.value();
  EXPECT_EQ(r.order_method, "cv");
  EXPECT_EQ(r.bias_order, 3);
  EXPECT_EQ(r.sf_order, 1);
  EXPECT_EQ(r.n_runs, 4);
}

TEST(OrderCrossValidation, ReportsTheChosenScoreAndTheScoreOfEveryCandidate) {
  const auto fit = fit_thermal_model(four_runs(cubic_truth()), cv_options());
  ASSERT_TRUE(fit) << fit.error().message;
  const FitResult& r = fit.value();
  ASSERT_TRUE(r.order_score.has_value());
  constexpr std::size_t kCandidates = 36;  // n, m in 0..5
  ASSERT_EQ(r.order_candidates.size(), kCandidates);
  double quadratic = 0.0, chosen = 0.0;
  for (const auto& c : r.order_candidates) {
    ASSERT_TRUE(c.cv_rms_ug.has_value()) << c.bias_order << "," << c.sf_order;
    if (c.bias_order == 3 && c.sf_order == 1) chosen = *c.cv_rms_ug;
    if (c.bias_order == 2 && c.sf_order == 1) quadratic = *c.cv_rms_ug;
  }
  EXPECT_EQ(*r.order_score, chosen);
  // The held-out RMS of the right model is the noise: 5 µg, within 20 % (finite sample, 4 folds).
  constexpr double kNoiseUg = 5.0, kNoiseTolerance = 0.2;
  EXPECT_NEAR(chosen, kNoiseUg, kNoiseUg * kNoiseTolerance);
  // Missing the cubic term leaves tens of µg in the held-out run.
  EXPECT_GT(quadratic, 2.0 * chosen);
  const auto j = to_json(r);
  EXPECT_EQ(j["order"]["method"], "cv");
  EXPECT_EQ(j["order"]["score_kind"], "cv_rms_ug");
  EXPECT_EQ(j["order"]["candidates"][0].count("cv_rms_ug"), 1u);
  EXPECT_EQ(j["order"]["candidates"][0].count("bic"), 1u);  // BIC is still given
}

TEST(OrderCrossValidation, RefusesFewerThanThreeRunsWithAClearMessage) {
  FitDataset d = four_runs(cubic_truth());
  std::erase_if(d.samples, [](const FitSample& s) { return s.run_index >= 2; });
  const auto fit = fit_thermal_model(d, cv_options());
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message.find("at least 3 runs, got 2"), std::string::npos) << fit.error().message;
}

TEST(OrderCrossValidation, TheChoiceIsTheSmallestModelWithinTheToleranceOfTheBest) {
  // GIVEN scores where the 8-parameter model is best by 0.5 % and a 5-parameter one is 5 % worse
  const std::vector<int> k = {5, 6, 8};
  const std::vector<std::optional<double>> scores = {5.25, 5.02, 5.0};
  constexpr double kTolerance = 0.01;
  EXPECT_EQ(detail::choose_by_cv(k, scores, kTolerance), std::optional<std::size_t>(1));
  EXPECT_EQ(detail::choose_by_cv(k, {std::nullopt, std::nullopt, std::nullopt}, kTolerance), std::nullopt);
}

}  // namespace
}  // namespace ats::fit
