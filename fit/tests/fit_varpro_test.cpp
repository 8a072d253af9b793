// τ by variable projection (fit/src/tau_search.hpp) against the one-residual-per-sample Ceres
// solve it replaced: the same minimiser and the same σ.
#include <gtest/gtest.h>

#include <cmath>

#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit::varpro_test {

// Variable projection converges on the Gauss–Newton step (remainder < 1e-7 σ_τ); the
// per-sample trust-region solve is judged by the cost, whose round-off (~1e-12 relative for
// 600 residuals) hides the last ½·(δ/σ)²·s² of decrease: it stalls up to ~1e-5 σ short (the
// 1e-6 σ check against an independent solver polished by Gauss–Newton steps is
// fit_scipy_reference_test). 5e-5 σ bounds the stall.
constexpr double kSameSigmas = 5e-5;
// σ from (J'J)⁻¹ of the compressed and of the per-sample problem: equal to round-off.
constexpr double kSameSigmaRelative = 1e-6;

void expect_same(const Coefficient& a, const Coefficient& b) {
  ASSERT_EQ(a.status, b.status) << a.name;
  if (a.status != TermStatus::estimated) return;
  ASSERT_TRUE(a.value && a.sigma && b.value && b.sigma) << a.name;
  EXPECT_LE(std::abs(*a.value - *b.value), kSameSigmas * *b.sigma)
      << a.name << ": " << *a.value << " vs " << *b.value << " ± " << *b.sigma;
  EXPECT_NEAR(*a.sigma / *b.sigma, 1.0, kSameSigmaRelative) << a.name;
}

void expect_same_fit(const FitResult& a, const FitResult& b) {
  ASSERT_EQ(a.bias.size(), b.bias.size());
  ASSERT_EQ(a.sf.size(), b.sf.size());
  for (std::size_t k = 0; k < a.bias.size(); ++k) expect_same(a.bias[k], b.bias[k]);
  expect_same(a.k1_ref, b.k1_ref);
  for (std::size_t k = 0; k < a.sf.size(); ++k) expect_same(a.sf[k], b.sf[k]);
  expect_same(a.tau_s, b.tau_s);
  expect_same(a.hysteresis_g, b.hysteresis_g);
  EXPECT_NEAR(a.residual_sigma_ug, b.residual_sigma_ug, kSameSigmaRelative * b.residual_sigma_ug);
}

FitResult fit_or_fail(const FitDataset& d, const FitOptions& o) {
  auto r = fit_thermal_model(d, o);
  EXPECT_TRUE(r) << r.error().message;
  return r ? r.value() : FitResult{};
}

// The per-sample path: a Huber loss whose corner (1e6 g) no residual reaches is the identity.
FitOptions per_sample(FitOptions o) {
  o.robust_loss = RobustLoss::huber;
  o.robust_scale_ug = 1e12;
  return o;
}

test::Truth lagged_truth() {
  test::Truth tr;
  tr.b = {1.0e-3, 20e-6, 0.08e-6};
  tr.s = {150e-6, 0.4e-6};
  tr.tau_s = 600.0;
  tr.h_g = 10e-6;
  return tr;
}

TEST(ThermalFitVariableProjection, GivesThePerSampleMinimiserAndSigmaWithTauFitted) {
  // GIVEN a device without its own sensor lagging the case by 600 s, with hysteresis
  test::Profile p;
  p.device_sensor = false;
  const FitDataset d = test::simulate(lagged_truth(), p, 71);
  FitOptions o = with_fixed_orders({}, 2, 2);
  // WHEN fitted by variable projection and by the per-sample solve
  const FitResult vp = fit_or_fail(d, o), ps = fit_or_fail(d, per_sample(o));
  // THEN the coefficients agree to a millionth of their σ
  ASSERT_EQ(vp.tau_s.status, TermStatus::estimated) << vp.tau_s.reason;
  expect_same_fit(vp, ps);
}

TEST(ThermalFitVariableProjection, GivesThePerSampleMinimiserWithBicAndPositionsSharingTheirTime) {
  // GIVEN two positions read at every sample time (one case reading each), orders by BIC
  test::Profile p;
  p.device_sensor = false;
  p.positions_share_time = true;
  const FitDataset d = test::simulate(lagged_truth(), p, 72);
  const FitResult vp = fit_or_fail(d, FitOptions{}), ps = fit_or_fail(d, per_sample(FitOptions{}));
  EXPECT_EQ(vp.bias_order, ps.bias_order);
  EXPECT_EQ(vp.sf_order, ps.sf_order);
  expect_same_fit(vp, ps);
}

}  // namespace ats::fit::varpro_test
