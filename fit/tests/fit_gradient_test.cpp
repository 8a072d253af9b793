// ceres::GradientChecker on every cost functor (the only test TU that includes Ceres).
#include <gtest/gtest.h>

#include "../src/cost_functors.hpp"
#include "fit_sim.hpp"

namespace ats::fit::detail {
namespace {

// Autodiff vs central differences with relative step 1e-6: agreement to 1e-6 relative.
constexpr double kGradientRelTol = 1e-6;

ParamVector probe_point() {
  ParamVector th{};
  for (int k = 0; k <= kMaxOrder; ++k) th[b_id(k)] = 1e-3 / (k + 1);
  th[kK1] = 1.01;
  for (int k = 1; k <= kMaxOrder; ++k) th[s_id(k)] = 5e-3 / k;
  th[kK2] = 1e-5;
  th[kDeltaO] = 4e-5;
  th[kDeltaP] = -3e-5;
  th[kH] = 1e-5;
  th[kC] = 2e-6;
  th[kTau] = 450.0;
  return th;
}

Prepared tumble_data(bool device_sensor) {
  test::Truth tr;
  tr.tau_s = 300.0;
  test::Profile p;
  p.tumble = true;
  p.device_sensor = device_sensor;
  p.interval_s = 60.0;
  DataChecks chk;
  auto r = prepare(test::simulate(tr, p, 51), FitOptions{}, &chk);
  EXPECT_TRUE(r);
  return r.value();
}

void check(const ceres::CostFunction& f) {
  const ParamVector th = probe_point();
  std::vector<const double*> q;
  for (const auto& v : th) q.push_back(&v);
  ceres::NumericDiffOptions nd;
  const std::vector<const ceres::Manifold*>* euclidean = nullptr;  // all blocks Euclidean
  ceres::GradientChecker checker(&f, euclidean, nd);
  ceres::GradientChecker::ProbeResults res;
  EXPECT_TRUE(checker.Probe(q.data(), kGradientRelTol, &res)) << res.error_log;
}

TEST(CostFunctors, SampleResidualWithKnownTemperaturePassesTheGradientChecker) {
  const Prepared p = tumble_data(true);
  // Tumble angles cycle with period 8: 45° and 135° give a_o = ±0.3 g (no ~1e-17 derivatives,
  // whose relative error against finite differences is meaningless).
  for (std::size_t i : {std::size_t{1}, std::size_t{8 * 20 + 3}, std::size_t{8 * 30 + 1}}) {
    std::unique_ptr<ceres::CostFunction> f(SampleResidual::Create(p, i, nullptr));
    check(*f);
  }
}

TEST(CostFunctors, SampleResidualWithLagPassesTheGradientCheckerIncludingTau) {
  const Prepared p = tumble_data(false);
  LagCache lag(p);
  // Samples during transients (∂T/∂τ ≠ 0) and far from T_ref (|u| not tiny, so u^5 derivatives
  // are not at round-off level): hot ramp, hot soak after the ramp, cold ramp.
  for (std::size_t i : {std::size_t{8 * 9 + 3}, std::size_t{8 * 12 + 1}, std::size_t{8 * 25 + 1}}) {
    std::unique_ptr<ceres::CostFunction> f(SampleResidual::Create(p, i, &lag));
    check(*f);
  }
}

TEST(CostFunctors, CompressedResidualPassesTheGradientChecker) {
  const Prepared p = tumble_data(true);
  FeatureSet fs;
  fs.j_max = 7;
  fs.m_max = 3;
  fs.k2 = fs.delta_o = fs.delta_p = fs.branch = fs.rate = true;
  auto c = std::make_shared<const Compressed>(compress(p, fs));
  std::unique_ptr<ceres::CostFunction> f(CompressedResidual::Create(c));
  check(*f);
}

TEST(CostFunctors, CompressedResidualReproducesTheSumOfSquaredSampleResiduals) {
  // ||R c(θ) − z||² + ssr_const = Σ r_i² for any θ whose orders fit the feature set.
  const Prepared p = tumble_data(true);
  FeatureSet fs;
  fs.j_max = kMaxOrder + kMaxOrder;
  fs.m_max = kMaxOrder;
  fs.k2 = fs.delta_o = fs.delta_p = fs.branch = fs.rate = true;
  auto c = std::make_shared<const Compressed>(compress(p, fs));
  const ParamVector th = probe_point();
  double direct = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.y[i] - model_scaled(p, i, th, p.temp_c[i], nullptr);
    direct += r * r;
  }
  std::vector<double> coef(fs.size());
  expand_coefficients<double>(fs, [&](int id) { return th[id]; }, coef.data());
  const Eigen::Map<const Eigen::VectorXd> cv(coef.data(), static_cast<int>(coef.size()));
  const double compressed = (c->r * cv - c->z).squaredNorm() + c->ssr_const;
  // Round-off of a Gram matrix accumulated over ~300 rows with ~1 output: 1e-9 relative.
  EXPECT_NEAR(compressed, direct, 1e-9 * direct);
}

}  // namespace
}  // namespace ats::fit::detail
