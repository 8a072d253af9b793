// plan_check_test.cpp — `ats plan check` from plan files: timeline, device groups, noise
// precedence, undetermined terms and the verdict.
#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/jobs/plan_check_format.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace ats::station {
namespace plan_check_test {

const std::string kPlans = std::string(ATS_SOURCE_DIR) + "/fixtures/plans/";

Plan load(const std::string& name) {
  auto r = load_plan(kPlans + name);
  if (!r.ok()) throw std::runtime_error(format_plan_error(r.errors.front()));
  return *r.plan;
}

const fit::PredictedTerm& term(const PlanCheckReport& r, const std::string& name) {
  const fit::PredictedTerm* t = r.groups.front().covariance.find(name);
  if (!t) throw std::runtime_error("no term " + name);
  return *t;
}

TEST(PlanCheck, DemoPlanTimelineCoversTheProfileAndEveryTemperatureCoefficientHasASigma) {
  // GIVEN the demo plan (−40 … +70 °C, two positions, internal sensors)
  const Plan plan = load("demo.toml");
  // WHEN checked
  auto r = check_plan_covariance(plan);
  ASSERT_TRUE(r) << r.error().message;
  const PlanCheckReport& rep = r.value();
  // THEN the four devices of one model share one prediction, the predicted device
  // temperatures reach the targets within the soak tolerance, and b0..b3, K1_ref, s1, s2, h
  // all have a positive σ
  constexpr double kTargetReachC = 1.0;  // soaks end within a fraction of a degree; ramps overshoot little
  ASSERT_EQ(rep.groups.size(), 1u);
  EXPECT_EQ(rep.groups.front().serials.size(), 4u);
  const auto& c = rep.groups.front().covariance;
  EXPECT_NEAR(c.temp_max_c, 70.0, kTargetReachC);
  EXPECT_NEAR(c.temp_min_c, -40.0, kTargetReachC);
  for (const char* name : {"b0", "b1", "b2", "b3", "K1_ref", "s1", "s2", "h"}) {
    const auto& t = term(rep, name);
    ASSERT_TRUE(t.sigma.has_value()) << name << ": " << t.reason;
    EXPECT_GT(*t.sigma, 0.0) << name;
  }
  // AND the two-position plan cannot determine K2 (no tumble) nor δo (a_p = sin θ = 0)
  EXPECT_EQ(term(rep, "K2").status, fit::TermStatus::undetermined);
  EXPECT_NE(term(rep, "K2").reason.find("tumble"), std::string::npos);
  EXPECT_EQ(term(rep, "delta_o").status, fit::TermStatus::undetermined);
  // AND τ is not modelled because the internal sensor is read
  EXPECT_EQ(term(rep, "tau").status, fit::TermStatus::not_modelled);
  EXPECT_TRUE(rep.compensation_determined);
}

TEST(PlanCheck, SixteenDevicesOfOneModelShareOnePrediction) {
  auto r = check_plan_covariance(load("demo-16.toml"));
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r.value().groups.size(), 1u);
  EXPECT_EQ(r.value().groups.front().serials.size(), 16u);
  EXPECT_EQ(r.value().n_devices, 16);
}

TEST(PlanCheck, CommandLineNoiseOverridesThePlanAndScalesEverySigma) {
  // GIVEN the agreement plan with temperature noise off (σ then scales exactly with noise)
  const Plan plan = load("check-agreement.toml");
  PlanCheckOptions a, b;
  a.temp_noise_c = b.temp_noise_c = 0.0;
  a.noise_ug = 5.0;
  b.noise_ug = 10.0;
  // WHEN checked at 5 µg and at 10 µg
  auto ra = check_plan_covariance(plan, a);
  auto rb = check_plan_covariance(plan, b);
  ASSERT_TRUE(ra && rb);
  // THEN every σ and the residual double, and the source is named
  constexpr double kLinearRelTol = 1e-9;  // the same linear algebra scaled by 2
  EXPECT_EQ(rb.value().groups.front().noise_source, "command line");
  for (const auto& t : ra.value().groups.front().covariance.terms) {
    if (!t.sigma) continue;
    const double other = *term(rb.value(), t.name).sigma;
    EXPECT_NEAR(other, 2.0 * *t.sigma, kLinearRelTol * other) << t.name;
  }
  EXPECT_NEAR(rb.value().residual_max_ug, 2.0 * ra.value().residual_max_ug, kLinearRelTol * rb.value().residual_max_ug);
}

TEST(PlanCheck, PlanWithoutTransientNamesTauAndTheTemperatureTermsAndIsNotGoodEnough) {
  // GIVEN a 30 min hold at +20 °C, fixture temperature only, lag fitting on
  auto r = check_plan_covariance(load("check-no-transient.toml"));
  ASSERT_TRUE(r) << r.error().message;
  const PlanCheckReport& rep = r.value();
  // THEN τ: no transient; b1: temperature span too small; h: needs heating and cooling
  EXPECT_EQ(term(rep, "tau").status, fit::TermStatus::undetermined);
  EXPECT_NE(term(rep, "tau").reason.find("no transient"), std::string::npos) << term(rep, "tau").reason;
  EXPECT_NE(term(rep, "b1").reason.find("temperature span"), std::string::npos) << term(rep, "b1").reason;
  EXPECT_NE(term(rep, "h").reason.find("heating and cooling"), std::string::npos) << term(rep, "h").reason;
  // AND the verdict refuses the plan: the compensation polynomials are not determined
  EXPECT_FALSE(rep.good_enough);
  EXPECT_NE(rep.verdict.find("not good enough"), std::string::npos);
  // AND the text names them under "undetermined"
  const std::string text = format_plan_check(rep);
  EXPECT_NE(text.find("undetermined by this plan"), std::string::npos);
  EXPECT_NE(text.find("tau: no transient"), std::string::npos) << text;
}

TEST(PlanCheck, ResidualAboveThePlansLimitGivesTheNotGoodEnoughVerdict) {
  // GIVEN the agreement plan at a noise level 100× the plan's assumption
  PlanCheckOptions o;
  o.noise_ug = 500.0;
  auto r = check_plan_covariance(load("check-agreement.toml"), o);
  ASSERT_TRUE(r);
  // THEN the predicted residual exceeds the 5 µg limit and the verdict says so
  EXPECT_GT(r.value().residual_max_ug, *r.value().residual_limit_ug);
  EXPECT_FALSE(r.value().good_enough);
  EXPECT_NE(r.value().verdict.find("> limit"), std::string::npos) << r.value().verdict;
}

TEST(PlanCheck, ShorterPlanHasLargerSigmasInTheComparison) {
  // GIVEN the demo plan and the short agreement plan (narrower range, fewer samples)
  auto demo = check_plan_covariance(load("demo.toml"));
  auto short_plan = check_plan_covariance(load("check-agreement.toml"));
  ASSERT_TRUE(demo && short_plan);
  // THEN the short plan is shorter, its σ(s1) larger, and the comparison prints both
  EXPECT_LT(short_plan.value().duration_s, demo.value().duration_s);
  EXPECT_GT(*term(short_plan.value(), "s1").sigma, *term(demo.value(), "s1").sigma);
  const std::string text = format_plan_comparison(demo.value(), short_plan.value());
  EXPECT_NE(text.find("σ s1"), std::string::npos) << text;
  EXPECT_NE(text.find("duration"), std::string::npos);
}

TEST(PlanCheck, JsonCarriesEveryCoefficientWithStatusAndSigma) {
  auto r = check_plan_covariance(load("check-agreement.toml"));
  ASSERT_TRUE(r);
  const auto j = plan_check_to_json(r.value());
  ASSERT_EQ(j["groups"].size(), 1u);
  const auto& coefs = j["groups"][0]["coefficients"];
  bool saw_b0 = false, saw_k2 = false;
  for (const auto& c : coefs) {
    if (c["name"] == "b0") saw_b0 = c["status"] == "estimated" && c["sigma"].is_number();
    if (c["name"] == "K2") saw_k2 = c["status"] == "undetermined" && c["sigma"].is_null() && c["reason"].is_string();
  }
  EXPECT_TRUE(saw_b0);
  EXPECT_TRUE(saw_k2);
  EXPECT_EQ(j["good_enough"], r.value().good_enough);
}

}  // namespace plan_check_test
}  // namespace ats::station
