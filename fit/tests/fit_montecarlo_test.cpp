// Monte-Carlo check that the reported σ are honest: 95 % intervals cover ~95 % of the truths.
#include <gtest/gtest.h>

#include <cmath>

#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace {

TEST(ThermalFitMonteCarlo, NinetyFivePercentIntervalsCoverBetween92And98Percent) {
  // GIVEN 200 small datasets (310 samples each, fixed seeds) from one linear truth
  constexpr int kDatasets = 200;
  constexpr double kZ95 = 1.959964;  // two-sided 95 % normal quantile
  test::Truth tr;                    // b0 1 mg, 20 µg/°C, K1 1.3 mA/g, 150 ppm/°C, 5 µg noise
  test::Profile p;
  p.interval_s = 60.0;
  FitOptions o;
  o.order_selection = OrderSelection::fixed;
  o.bias_order = 1;
  o.sf_order = 1;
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

}  // namespace
}  // namespace ats::fit
