// plan_check_agreement_test.cpp — the plan check's prediction against reality: many
// simulated runs of one plan, each fitted, and the undetermined terms of a crafted plan.
//
// The runs are generated in-process with the classes the virtual rig uses — the chamber
// model driven by the ProfileRunner (simulate_plan_trajectory, as plan check itself does)
// and one SimAccelerometer per run with its own noise seed — instead of 100 runs of the
// whole rig over Modbus (minutes). Run-to-run offsets of the simulated device are switched
// off: the prediction is the in-run estimation error from white noise, not the device's
// turn-on repeatability.
#include "ats/fit/thermal_fit.hpp"
#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/thermal/chamber_params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>

namespace ats::station {
namespace {

const std::string kSource = ATS_SOURCE_DIR;

// Number of simulated runs of the plan.
constexpr int kRuns = 100;
// The sample std-dev s of n = 100 normal values has relative standard error
// 1/√(2(n−1)) ≈ 7.1 %, so ±14 % is its 2σ band; 20 % (≈ 2.8σ) leaves room for the
// prediction's own approximations (errors-in-variables of the temperature sensor, rate
// and branch of the noisy sensor) while still failing a prediction off by a quarter.
constexpr double kSpreadRelTol = 0.20;
constexpr std::uint64_t kSeedBase = 20261213;

Plan load(const std::string& name) {
  auto r = load_plan(kSource + "/fixtures/plans/" + name);
  if (!r.ok()) throw std::runtime_error(format_plan_error(r.errors.front()));
  return *r.plan;
}

double interpolate(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at <= t.front()) return v.front();
  if (at >= t.back()) return v.back();
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  return v[k - 1] + (at - t[k - 1]) / (t[k] - t[k - 1]) * (v[k] - v[k - 1]);
}

struct PlanRuns {
  Plan plan;
  PlanTrajectory trajectory;
  SimAccelerometerParams device;
  double fixture_noise_c = 0.0;
  std::vector<fit::FitSample> readings;  // times, positions and temperatures the plan predicts
};

PlanRuns setup_runs(const std::string& plan_name) {
  PlanRuns s{load(plan_name), {}, {}, 0.0, {}};
  auto chamber = thermal::load_chamber_params(kSource + "/fixtures/rig/chamber.toml");
  auto devices = load_devices_toml(kSource + "/fixtures/rig/devices.toml");
  if (!chamber || !devices) throw std::runtime_error("rig parameter files");
  s.fixture_noise_c = chamber.value().fixture_sensor_noise_c;
  s.trajectory = simulate_plan_trajectory(s.plan, chamber.value()).value();
  s.device = devices.value().devices.front();  // plan device 0 → entry 0, as the rig wires it
  s.device.run_to_run = RunToRunParams{0, 0, 0, 0, 1, 0, 0};
  s.readings = predicted_samples(s.plan, s.trajectory, 0, s.device).value();
  return s;
}

// One run: the simulated accelerometer read at the plan's reading times and positions.
fit::FitDataset simulate_run(const PlanRuns& s, std::uint64_t seed) {
  SimAccelerometerParams p = s.device;
  p.seed = seed;
  SimAccelerometer acc(p);
  acc.start_run(0);
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> fixture_noise(0.0, s.fixture_noise_c);
  const bool sensor = s.plan.devices.front().temp_channel.has_value();
  fit::FitDataset d;
  d.device_serial = s.plan.devices.front().serial;
  for (const auto& r : s.readings) {
    fit::FitSample x = r;
    const double case_c = interpolate(s.trajectory.time_s, s.trajectory.case_temp_c, r.time_s);
    x.output = acc.output_ma(r.time_s, case_c, r.input_g, r.pendulous_g, r.output_axis_g);
    if (sensor) x.device_temp_c = acc.internal_temp_c(r.time_s, case_c);
    else x.case_temp_c = r.case_temp_c + fixture_noise(rng);  // the fixture channel as read
    d.samples.push_back(x);
  }
  return d;
}

std::map<std::string, fit::Coefficient> by_name(const fit::FitResult& f) {
  std::map<std::string, fit::Coefficient> m;
  for (const auto& c : f.bias) m[c.name] = c;
  for (const auto& c : f.sf) m[c.name] = c;
  for (const auto* c : {&f.k1_ref, &f.k2, &f.delta_o, &f.delta_p, &f.tau_s, &f.hysteresis_g,
                        &f.rate_coeff_g_per_c_per_min})
    m[c->name] = *c;
  return m;
}

// The reason without its figures: cut at " (" and drop digits, so "max rate 0.003" and
// "max rate 0.004" read the same.
std::string gist(const std::string& reason) {
  std::string s = reason.substr(0, reason.find(" ("));
  s.erase(std::remove_if(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) || c == '.' || c == '-'; }),
          s.end());
  return s;
}

TEST(PlanCheckAgreement, SpreadOfFittedCoefficientsOverManySimulatedRunsMatchesThePredictedSigma) {
  // GIVEN the short agreement plan, its prediction, and 100 simulated runs (fixed seeds)
  const PlanRuns s = setup_runs("check-agreement.toml");
  auto check = check_plan_covariance(s.plan);
  ASSERT_TRUE(check) << check.error().message;
  const fit::PlanCovariance& pred = check.value().groups.front().covariance;
  const fit::FitOptions options = plan_check_fit_options(s.plan);
  std::map<std::string, std::vector<double>> fitted;
  std::map<std::string, fit::Coefficient> last;
  // WHEN each run is fitted with the fit options the check analysed
  for (int r = 0; r < kRuns; ++r) {
    auto f = fit::fit_thermal_model(simulate_run(s, kSeedBase + static_cast<std::uint64_t>(r)), options);
    ASSERT_TRUE(f) << f.error().message;
    last = by_name(f.value());
    for (const auto& [name, c] : last)
      if (c.value) fitted[name].push_back(*c.value);
  }
  // THEN every predicted σ matches the spread of the fitted values within kSpreadRelTol
  int compared = 0;
  for (const auto& t : pred.terms) {
    if (!t.sigma) continue;
    const auto& v = fitted[t.name];
    ASSERT_EQ(v.size(), static_cast<std::size_t>(kRuns)) << t.name << " was not estimated in every run";
    double mean = 0.0, ss = 0.0;
    for (double x : v) mean += x / kRuns;
    for (double x : v) ss += (x - mean) * (x - mean);
    const double spread = std::sqrt(ss / (kRuns - 1));
    std::printf("  %-7s predicted σ %.4g %s, spread of %d fits %.4g (ratio %.3f)\n", t.name.c_str(), *t.sigma,
                t.unit.c_str(), kRuns, spread, spread / *t.sigma);
    EXPECT_NEAR(spread / *t.sigma, 1.0, kSpreadRelTol)
        << t.name << ": spread " << spread << " vs predicted σ " << *t.sigma << " " << t.unit;
    ++compared;
  }
  EXPECT_GE(compared, 7);  // b0, b1, b2, K1_ref, s1, s2, h
  // AND the terms the check calls undetermined are undetermined in the fit too
  for (const auto& t : pred.terms) {
    if (t.status != fit::TermStatus::undetermined) continue;
    ASSERT_TRUE(last.count(t.name)) << t.name;
    EXPECT_EQ(last[t.name].status, fit::TermStatus::undetermined) << t.name;
  }
}

TEST(PlanCheckAgreement, TermsTheCraftedPlanCannotDetermineAreUndeterminedInItsFitForTheSameReason) {
  // GIVEN the no-transient plan (30 min hold, fixture temperature only, lag fitting on)
  const PlanRuns s = setup_runs("check-no-transient.toml");
  auto check = check_plan_covariance(s.plan);
  ASSERT_TRUE(check) << check.error().message;
  const fit::PlanCovariance& pred = check.value().groups.front().covariance;
  ASSERT_NE(pred.find("tau"), nullptr);
  ASSERT_EQ(pred.find("tau")->status, fit::TermStatus::undetermined);
  // WHEN one simulated run of it is fitted
  // (BIC order selection over the same maxima: with fixed orders > 0 the fit refuses data
  // without a temperature span altogether — "the solver failed for every order".)
  fit::FitOptions fo = plan_check_fit_options(s.plan);
  fo.order_selection = fit::OrderSelection::bic;
  auto f = fit::fit_thermal_model(simulate_run(s, kSeedBase), fo);
  ASSERT_TRUE(f) << f.error().message;
  auto fitted = by_name(f.value());
  // THEN every term the check names undetermined is undetermined in the fit, for the same
  // reason (figures aside), and the terms the check estimates are estimated by the fit
  int undetermined = 0;
  for (const auto& t : pred.terms) {
    if (!fitted.count(t.name)) continue;
    const fit::Coefficient& c = fitted[t.name];
    EXPECT_EQ(c.status, t.status) << t.name << ": check says '" << t.reason << "', fit says '" << c.reason << "'";
    if (t.status == fit::TermStatus::undetermined) {
      ++undetermined;
      EXPECT_EQ(gist(c.reason), gist(t.reason)) << t.name;
    }
  }
  EXPECT_GE(undetermined, 3);  // tau, b1, b2, h (and K2, delta_o, delta_p)
}

}  // namespace
}  // namespace ats::station
