// Terms the data cannot determine are reported as such (with a reason), never as numbers;
// terms a tumble does determine are recovered.
#include <gtest/gtest.h>

#include <cmath>

#include "ats/fit/fit_json.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace fit_observability_test {

constexpr double kSigmas = 4.0;  // see fit_recovery_test.cpp

TEST(ThermalFit, OneOrientationGivesBiasOnlyAndSaysScaleFactorWasNotDetermined) {
  // GIVEN a device measured horizontal only (a_i = 0) and a nominal K1
  test::Truth tr;
  tr.s = {};  // constant K1 so the nominal is the truth
  test::Profile p;
  p.orientations_g = {0.0};
  FitOptions o;
  o.nominal_k1_per_g = tr.k1_ref;
  const auto r = fit_thermal_model(test::simulate(tr, p, 31), o);
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  // THEN the bias is fitted, SF is undetermined with the reason, and never a number.
  EXPECT_FALSE(f.scale_factor_determined);
  EXPECT_EQ(f.k1_ref.status, TermStatus::undetermined);
  EXPECT_FALSE(f.k1_ref.value.has_value());
  EXPECT_NE(f.k1_ref.reason.find("one orientation"), std::string::npos) << f.k1_ref.reason;
  EXPECT_TRUE(f.sf.empty());
  ASSERT_TRUE(f.nominal_k1_used.has_value());
  EXPECT_DOUBLE_EQ(*f.nominal_k1_used, tr.k1_ref);
  ASSERT_GE(f.bias.size(), 2u);
  EXPECT_LE(std::abs(*f.bias[0].value - tr.b[0]), kSigmas * *f.bias[0].sigma);
  EXPECT_LE(std::abs(*f.bias[1].value - tr.b[1]), kSigmas * *f.bias[1].sigma);
  const auto j = to_json(f);
  EXPECT_TRUE(j["scale_factor"]["k1_ref"]["value"].is_null());
  EXPECT_TRUE(j["scale_factor"]["k1_ref"]["sigma"].is_null());
  bool listed = false;
  for (const auto& u : j["undetermined"]) listed = listed || u["name"] == "K1_ref";
  EXPECT_TRUE(listed);
}

TEST(ThermalFit, OneOrientationWithoutNominalScaleFactorIsAnError) {
  test::Profile p;
  p.orientations_g = {1.0};
  const auto r = fit_thermal_model(test::simulate(test::Truth{}, p, 32), FitOptions{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("nominal_k1_per_g"), std::string::npos) << r.error().message;
}

TEST(ThermalFit, K2AndMisalignmentFromTwoOrientationsAreUndetermined) {
  const auto r = fit_thermal_model(test::simulate(test::Truth{}, test::Profile{}, 33), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  EXPECT_EQ(f.k2.status, TermStatus::undetermined);
  EXPECT_NE(f.k2.reason.find("tumble"), std::string::npos) << f.k2.reason;
  EXPECT_EQ(f.delta_o.status, TermStatus::undetermined);
  EXPECT_EQ(f.delta_p.status, TermStatus::undetermined);
}

TEST(ThermalFit, TermCollinearWithAnotherIsFoundUndeterminedByTheInformationMatrix) {
  // GIVEN a_p = 0.5·a_i exactly: δo·a_p only rescales K1 — the data check (a_p varies) passes,
  // the rank-revealing check must catch it.
  FitDataset d = test::simulate(test::Truth{}, test::Profile{}, 34);
  for (auto& s : d.samples) s.pendulous_g = 0.5 * s.input_g;
  const auto r = fit_thermal_model(d, FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  EXPECT_EQ(f.delta_o.status, TermStatus::undetermined);
  EXPECT_FALSE(f.delta_o.value.has_value());
  EXPECT_NE(f.delta_o.reason.find("not separable from"), std::string::npos) << f.delta_o.reason;
  EXPECT_NE(f.delta_o.reason.find("K1_ref"), std::string::npos) << f.delta_o.reason;
  EXPECT_EQ(f.k1_ref.status, TermStatus::estimated);
}

TEST(ThermalFit, TumbleDeterminesK2AndBothMisalignments) {
  test::Truth tr;
  tr.k2 = 10e-6;       // DOMAIN: K2 ≈ 10 µg/g²
  tr.delta_o = 50e-6;  // rad
  tr.delta_p = -30e-6;
  test::Profile p;
  p.tumble = true;
  p.interval_s = 15.0;
  FitOptions o = with_fixed_orders({}, 1, 1);
  const auto r = fit_thermal_model(test::simulate(tr, p, 35), o);
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  for (const auto& [c, truth] : {std::pair{&f.k2, tr.k2}, {&f.delta_o, tr.delta_o}, {&f.delta_p, tr.delta_p}}) {
    ASSERT_EQ(c->status, TermStatus::estimated) << c->name << ": " << c->reason;
    EXPECT_LE(std::abs(*c->value - truth), kSigmas * *c->sigma) << c->name;
  }
  EXPECT_LE(std::abs(*f.k1_ref.value - tr.k1_ref), kSigmas * *f.k1_ref.sigma);
}

}  // namespace fit_observability_test
}  // namespace ats::fit
