// Robust loss down-weights and reports outliers; the linear case agrees with a direct Eigen solve.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <set>

#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace fit_robust_linear_test {

constexpr double kSigmas = 4.0;  // see fit_recovery_test.cpp

TEST(ThermalFit, HuberLossDownWeightsInjectedOutliersAndReportsThem) {
  // GIVEN 10 readings disturbed by +500 µg (input-referred)
  test::Truth tr;
  FitDataset d = test::simulate(tr, test::Profile{}, 41);
  std::set<std::size_t> injected;
  for (std::size_t i = 25; i < d.samples.size() && injected.size() < 10; i += 57) {
    d.samples[i].output += tr.k1_ref * 500e-6;
    injected.insert(i);
  }
  FitOptions o = with_fixed_orders({}, 1, 1);
  o.robust_loss = RobustLoss::huber;
  o.robust_scale_ug = 15.0;  // 3σ of the 5 µg noise
  const auto r = fit_thermal_model(d, o);
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  // THEN exactly the injected samples are reported (weight < 0.5 ⇔ |r| > 30 µg = 6σ of the noise)
  std::set<std::size_t> reported;
  for (const auto& x : f.outliers) {
    reported.insert(x.sample_index);
    EXPECT_LT(x.weight, 0.5);
    EXPECT_GT(x.residual_ug, 400.0);
  }
  EXPECT_EQ(reported, injected);
  EXPECT_EQ(f.robust_loss, "huber");
  EXPECT_LE(std::abs(*f.bias[0].value - tr.b[0]), kSigmas * *f.bias[0].sigma);
  // AND without the robust loss the same data pull b0 away by far more than the robust σ
  // (10 × 500 µg / 620 samples ≈ 8 µg against σ ≈ 0.3 µg): the outliers matter.
  o.robust_loss = RobustLoss::none;
  const auto plain = fit_thermal_model(d, o);
  ASSERT_TRUE(plain);
  EXPECT_GT(std::abs(*plain.value().bias[0].value - tr.b[0]), 10.0 * *f.bias[0].sigma);
  EXPECT_TRUE(plain.value().outliers.empty());
}

TEST(ThermalFit, LinearBiasOnlyFitAgreesWithADirectEigenLeastSquaresSolve) {
  // GIVEN one orientation, nominal K1, device sensor: output/K1 − a_i = Σ b_k d^k is linear in b
  test::Truth tr;
  tr.b = {1e-3, 20e-6, 0.08e-6, 1e-9};
  tr.s = {};
  test::Profile p;
  p.orientations_g = {0.0};
  const FitDataset d = test::simulate(tr, p, 42);
  FitOptions o;
  o.nominal_k1_per_g = tr.k1_ref;
  o.order_selection = OrderSelection::fixed;
  o.bias_order = 3;
  o.hysteresis = false;
  const auto r = fit_thermal_model(d, o);
  ASSERT_TRUE(r) << r.error().message;
  // WHEN the same problem is solved by Householder QR on the monomial design matrix
  const int n = static_cast<int>(d.samples.size());
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double dt = *d.samples[i].device_temp_c - o.t_ref_c;
    for (int k = 0; k < 4; ++k) a(i, k) = std::pow(dt, k);
    y[i] = d.samples[i].output / tr.k1_ref - d.samples[i].input_g;
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(y);
  const double s2 = (a * x - y).squaredNorm() / (n - 4);
  const Eigen::MatrixXd cov = (a.transpose() * a).inverse() * s2;
  // THEN coefficients agree to 1e-9 relative, σ to 1e-6 relative (SVD vs normal-equation inverse)
  constexpr double kCoefRelTol = 1e-9, kSigmaRelTol = 1e-6;
  const FitResult& f = r.value();
  ASSERT_EQ(f.bias.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(*f.bias[k].value, x[k], kCoefRelTol * std::abs(x[k])) << "b" << k;
    EXPECT_NEAR(*f.bias[k].sigma, std::sqrt(cov(k, k)), kSigmaRelTol * std::sqrt(cov(k, k))) << "b" << k;
  }
}

}  // namespace fit_robust_linear_test
}  // namespace ats::fit
