// Lag τ and hysteresis h recovered from data that carry them; the exact lag discretisation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ats/fit/lag.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace {

// |estimate − truth| ≤ 4σ: a correct σ fails with probability 6e-5.
constexpr double kSigmas = 4.0;

TEST(LagTemperature, MatchesAnalyticSolutionOfALinearRampWithIrregularSteps) {
  // GIVEN T_case = 20 + r·t (°C), τ = 400 s, T(0) = T_case(0): T(t) = T_case(t) − r·τ·(1 − e^{−t/τ})
  constexpr double kRateCPerS = 0.02, kTauS = 400.0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> step(0.5, 90.0);
  std::vector<double> t{0.0}, c{20.0};
  while (t.back() < 5000.0) {
    t.push_back(t.back() + step(rng));
    c.push_back(20.0 + kRateCPerS * t.back());
  }
  const auto lag = lag_temperature(t, c, kTauS);
  // THEN the recursion is exact up to round-off (1e-9 °C over ~110 steps).
  constexpr double kExactToleranceC = 1e-9;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double exact = c[i] - kRateCPerS * kTauS * (1.0 - std::exp(-t[i] / kTauS));
    ASSERT_NEAR(lag.temp_c[i], exact, kExactToleranceC) << "step " << i;
    // ∂T/∂τ = −r·(1 − e^{−t/τ}) + r·(t/τ)·e^{−t/τ}
    const double dexact = -kRateCPerS * (1.0 - std::exp(-t[i] / kTauS)) +
                          kRateCPerS * (t[i] / kTauS) * std::exp(-t[i] / kTauS);
    ASSERT_NEAR(lag.dtemp_dtau_c_per_s[i], dexact, 1e-12) << "step " << i;
  }
}

TEST(LagTemperature, AgreesWithFineRk4IntegrationOfTheChamberProfile) {
  test::Profile p;
  std::vector<double> t, c;
  for (double x = 0; x <= test::profile_length_s(p); x += p.interval_s) {
    t.push_back(x);
    c.push_back(test::case_temp(p, x));
  }
  const auto rk4 = test::element_temps(p, 900.0, t);
  const auto lag = lag_temperature(t, c, 900.0);
  // Profile breakpoints fall on sample times, so first-order hold is exact; RK4 at 0.5 s
  // has a local error ~(h/τ)^5 — 1e-7 °C bounds both.
  constexpr double kRk4ToleranceC = 1e-7;
  for (std::size_t i = 0; i < t.size(); ++i) ASSERT_NEAR(lag.temp_c[i], rk4[i], kRk4ToleranceC) << i;
}

TEST(LagTemperature, HoldsTheElementForReadingsTakenAtTheSameTime) {
  // GIVEN a ramp read twice at every time (two positions of one sample), τ = 300 s
  const std::vector<double> t = {0, 0, 60, 60, 120, 120}, c = {20, 20, 21, 21, 22, 22};
  const std::vector<double> once_t = {0, 60, 120}, once_c = {20, 21, 22};
  const auto twice = lag_temperature(t, c, 300.0), once = lag_temperature(once_t, once_c, 300.0);
  // THEN both readings of a time see the element where the single series has it (no reset to
  // the case temperature): equal to round-off.
  constexpr double kRoundOffC = 1e-12;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(twice.temp_c[i], once.temp_c[i / 2], kRoundOffC) << i;
    EXPECT_NEAR(twice.dtemp_dtau_c_per_s[i], once.dtemp_dtau_c_per_s[i / 2], kRoundOffC) << i;
  }
  EXPECT_LT(twice.temp_c[5], 22.0 - 0.1);  // still lagging: 22 − r·τ·(1 − e^{−t/τ}) ≈ 21.7 °C
}

TEST(ThermalFit, RecoversTheLagTimeConstantWhenPositionsShareTheirSampleTime) {
  // GIVEN ±1 g read at every sample time with one case reading (as the station stores them)
  test::Truth tr;
  tr.tau_s = 600.0;
  test::Profile p;
  p.device_sensor = false;
  p.positions_share_time = true;
  FitOptions o = with_fixed_orders({}, 1, 1);
  const auto r = fit_thermal_model(test::simulate(tr, p, 26), o);
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  ASSERT_EQ(f.tau_s.status, TermStatus::estimated) << f.tau_s.reason;
  EXPECT_LE(std::abs(*f.tau_s.value - tr.tau_s), kSigmas * *f.tau_s.sigma)
      << *f.tau_s.value << " ± " << *f.tau_s.sigma;
  // Residual at the noise level (15 %: RMS estimate of 1240 samples, and a misfit of the lag
  // would leave tens of µg).
  EXPECT_NEAR(f.residual_rms_ug, tr.noise_ug, 0.15 * tr.noise_ug);
}

TEST(ThermalFit, RecoversTheLagTimeConstantFromCaseTemperatureOnly) {
  // GIVEN a device without its own sensor, lagging the case by τ = 600 s
  test::Truth tr;
  tr.tau_s = 600.0;
  test::Profile p;
  p.device_sensor = false;
  FitOptions o = with_fixed_orders({}, 1, 1);
  const auto r = fit_thermal_model(test::simulate(tr, p, 21), o);
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  EXPECT_EQ(f.temperature_source, "case_lagged");
  ASSERT_EQ(f.tau_s.status, TermStatus::estimated) << f.tau_s.reason;
  EXPECT_LE(std::abs(*f.tau_s.value - tr.tau_s), kSigmas * *f.tau_s.sigma)
      << *f.tau_s.value << " ± " << *f.tau_s.sigma;
  // And the bias TC is still right once the lag is modelled.
  EXPECT_LE(std::abs(*f.bias[1].value - tr.b[1]), kSigmas * *f.bias[1].sigma);
  // Residual at the noise level (15 %: RMS estimate of 620 samples).
  EXPECT_NEAR(f.residual_rms_ug, tr.noise_ug, 0.15 * tr.noise_ug);
}

TEST(ThermalFit, LagFromAProfileWithoutTransientIsReportedUndetermined) {
  test::Truth tr;
  tr.b = {1e-3};
  tr.s = {};
  test::Profile p;
  p.ramps = false;
  p.device_sensor = false;
  const auto r = fit_thermal_model(test::simulate(tr, p, 22), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const FitResult& f = r.value();
  EXPECT_EQ(f.tau_s.status, TermStatus::undetermined);
  EXPECT_FALSE(f.tau_s.value.has_value());
  EXPECT_NE(f.tau_s.reason.find("no transient"), std::string::npos) << f.tau_s.reason;
  EXPECT_EQ(f.hysteresis_g.status, TermStatus::undetermined);
}

TEST(ThermalFit, RecoversHysteresisFromHeatingAndCoolingBranches) {
  test::Truth tr;
  tr.h_g = 10e-6;  // DOMAIN: 5–20 µg
  const auto r = fit_thermal_model(test::simulate(tr, test::Profile{}, 23), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const Coefficient& h = r.value().hysteresis_g;
  ASSERT_EQ(h.status, TermStatus::estimated) << h.reason;
  EXPECT_LE(std::abs(*h.value - tr.h_g), kSigmas * *h.sigma) << *h.value << " ± " << *h.sigma;
  // Determined well enough to tell 10 µg from zero (σ below 2 µg with 620 samples of 5 µg).
  EXPECT_LT(*h.sigma, 2e-6);
}

// Issue #15's bar for the branch rule: ĥ within 2 % of h when the hysteresis follows the
// ramps (fit_sim.hpp: the element's own heating/cooling). 0.5 µg noise makes σ_h ≈ 0.1 µg,
// so 2 % of 20 µg is several σ and a branch switching ~100 s early (ĥ ≈ 0.96·h) fails.
constexpr double kBranchRelative = 0.02;

FitResult fit_hysteresis_sharp(const test::Profile& p, double tau_s, unsigned seed) {
  test::Truth tr;
  tr.h_g = 20e-6;
  tr.noise_ug = 0.5;
  tr.tau_s = tau_s;
  FitOptions o = with_fixed_orders({}, 2, 1);
  auto r = fit_thermal_model(test::simulate(tr, p, seed), o);
  EXPECT_TRUE(r) << r.error().message;
  return r ? r.value() : FitResult{};
}

TEST(ThermalFit, HysteresisBranchDoesNotSwitchBeforeTheRampStarts) {
  // GIVEN a device sensor and hysteresis that switches exactly when the element starts moving
  const FitResult f = fit_hysteresis_sharp(test::Profile{}, 0.0, 27);
  ASSERT_EQ(f.hysteresis_g.status, TermStatus::estimated) << f.hysteresis_g.reason;
  // THEN ĥ is within 2 % of h
  EXPECT_NEAR(*f.hysteresis_g.value / 20e-6, 1.0, kBranchRelative) << *f.hysteresis_g.value << " ± " << *f.hysteresis_g.sigma;
}

TEST(ThermalFit, HysteresisBranchFollowsTheLaggedModelTemperature) {
  // GIVEN case temperature only, τ = 600 s: the element keeps heating ~τ·ln(rate/deadband)
  // after the case ramp ends, and the hysteresis follows the element
  test::Profile p;
  p.device_sensor = false;
  const FitResult f = fit_hysteresis_sharp(p, 600.0, 28);
  ASSERT_EQ(f.tau_s.status, TermStatus::estimated) << f.tau_s.reason;
  ASSERT_EQ(f.hysteresis_g.status, TermStatus::estimated) << f.hysteresis_g.reason;
  // THEN the branch of the model temperature gives ĥ within 2 % of h (the case's own rate
  // would end the branch at the end of each ramp, ~30 min early)
  EXPECT_NEAR(*f.hysteresis_g.value / 20e-6, 1.0, kBranchRelative) << *f.hysteresis_g.value << " ± " << *f.hysteresis_g.sigma;
  EXPECT_LE(std::abs(*f.tau_s.value - 600.0), kSigmas * *f.tau_s.sigma) << *f.tau_s.value;
  // AND the residual is the noise: a branch a few samples late at each ramp edge leaves ±20 µg
  // there (σ̂ of 620 samples has a 2.8 % sampling sd: 10 % is 3.5 sd).
  EXPECT_LT(f.residual_sigma_ug, 1.10 * 0.5) << f.residual_sigma_ug;
}

TEST(ThermalFit, RecoversTheRateFormOfHysteresisWhenSwitchedOn) {
  test::Truth tr;
  tr.c_g_per_c_per_min = 8e-6;  // 8 µg per °C/min
  FitOptions o;
  o.hysteresis = false;
  o.hysteresis_rate_term = true;
  const auto r = fit_thermal_model(test::simulate(tr, test::Profile{}, 24), o);
  ASSERT_TRUE(r) << r.error().message;
  const Coefficient& c = r.value().rate_coeff_g_per_c_per_min;
  ASSERT_EQ(c.status, TermStatus::estimated) << c.reason;
  EXPECT_LE(std::abs(*c.value - tr.c_g_per_c_per_min), kSigmas * *c.sigma);
  EXPECT_EQ(r.value().hysteresis_g.status, TermStatus::not_modelled);
}

TEST(ThermalFit, HysteresisFromHeatingOnlyIsReportedUndetermined) {
  test::Truth tr;
  tr.h_g = 10e-6;
  test::Profile p;
  p.cool_leg = false;
  const auto r = fit_thermal_model(test::simulate(tr, p, 25), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const Coefficient& h = r.value().hysteresis_g;
  EXPECT_EQ(h.status, TermStatus::undetermined);
  EXPECT_FALSE(h.value.has_value());
  EXPECT_FALSE(h.sigma.has_value());
  EXPECT_NE(h.reason.find("heating and cooling"), std::string::npos) << h.reason;
}

}  // namespace
}  // namespace ats::fit
