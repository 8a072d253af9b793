// Cascade and air-following laws: reference, feed-forward, PI, anti-windup.
#include "ats/thermal/cascade.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::thermal {
namespace {

constexpr double kEpsC = 1e-9;  // exact arithmetic up to rounding

ThermalLimits wide_limits() {
  ThermalLimits l;
  l.min_air_temp_c = -80;
  l.max_air_temp_c = 150;
  l.min_dut_temp_c = -70;
  l.max_dut_temp_c = 140;
  l.max_rate_c_per_min = 1000;  // effectively no rate limit for the law tests
  l.max_air_dut_diff_c = 100;
  return l;
}

TEST(RampReference, MovesAtTheCommandedRateAndStopsAtTheTarget) {
  RampReference r;
  r.reset(20.0);
  r.set_target(25.0, 1.0);
  r.advance(0.0);
  EXPECT_NEAR(r.advance(60.0), 21.0, kEpsC);
  EXPECT_NEAR(r.slope_c_per_s(), 1.0 / 60.0, kEpsC);
  EXPECT_NEAR(r.advance(240.0), 24.0, kEpsC);
  EXPECT_EQ(r.advance(600.0), 25.0);
  EXPECT_TRUE(r.at_target());
  EXPECT_EQ(r.slope_c_per_s(), 0.0);
  r.set_target(10.0, 3.0);
  EXPECT_NEAR(r.advance(620.0), 24.0, kEpsC);  // downwards too
}

TEST(CascadeController, CommandsReferencePlusFeedForwardPlusPI) {
  SetpointGuard guard(wide_limits());
  CascadeParams p;
  p.lag_tau_s = 600.0;
  p.kp = 2.0;
  p.ti_s = 100.0;
  p.reference_governor = false;
  CascadeController c(p, guard);
  c.reset(20.0);
  c.set_target(70.0, 1.0);
  // First call: r has not moved yet, but the ramp is commanded, so the
  // feed-forward τ̂·ṙ = 600 · (1/60) = 10 °C applies at once; e = 0.
  EXPECT_NEAR(c.update(0.0, 20.0, 20.0), 30.0, kEpsC);
  // At t = 60 s: r = 21, ṙ = 1/60 °C/s, device 20.5 → e = 0.5.
  // u = 21 + 600/60 + 2·0.5 + I; I after the first (dt = 0) step is 0.
  const double u = c.update(60.0, 20.5, 25.0);
  EXPECT_NEAR(c.terms().feedforward_c, 10.0, kEpsC);
  EXPECT_NEAR(c.terms().proportional_c, 1.0, kEpsC);
  EXPECT_NEAR(u, 21.0 + 10.0 + 1.0, kEpsC);
  // The integral then holds Kp/Ti·e·dt = 2/100 · 0.5 · 60 = 0.6 °C.
  EXPECT_NEAR(c.terms().integral_c, 0.6, kEpsC);
}

TEST(CascadeController, AirFollowingCommandsTheReferenceItself) {
  SetpointGuard guard(wide_limits());
  CascadeParams p;
  p.mode = ControlMode::air_following;
  CascadeController c(p, guard);
  c.reset(20.0);
  c.set_target(70.0, 2.0);
  c.update(0.0, 20.0, 20.0);
  EXPECT_NEAR(c.update(300.0, 12.0, 30.0), 30.0, kEpsC);  // device ignored
}

TEST(CascadeController, DoesNotWindUpWhileTheGuardSaturatesTheSetpoint) {
  ThermalLimits l = wide_limits();
  l.max_air_dut_diff_c = 5.0;  // tight: the law wants more than 5 °C lead
  SetpointGuard guard(l);
  CascadeParams p;
  p.reference_governor = false;
  CascadeController c(p, guard);
  c.reset(20.0);
  c.set_target(70.0, 1.0);
  for (double t = 0.0; t <= 1800.0; t += 5.0) {
    const double sp = c.update(t, 20.0, 20.0);  // the device never moves: large error
    guard.commit(t, sp);
    EXPECT_LE(sp, 25.0 + kEpsC);
  }
  EXPECT_EQ(c.terms().integral_c, 0.0);  // conditional integration never integrated
  EXPECT_TRUE(c.terms().saturated);
}

TEST(CascadeController, IntegratesAgainWhenTheErrorPullsOutOfSaturation) {
  ThermalLimits l = wide_limits();
  l.max_air_dut_diff_c = 5.0;
  SetpointGuard guard(l);
  CascadeParams p;
  p.reference_governor = false;
  CascadeController c(p, guard);
  c.reset(40.0);
  c.update(0.0, 40.0, 40.0);
  // Device above the reference: e < 0 pushes the setpoint down, away from the upper clip.
  c.update(60.0, 41.0, 40.0);
  EXPECT_LT(c.terms().integral_c, 0.0);
}

TEST(CascadeController, ReferenceGovernorHoldsTheReferenceWhileTheDeviceCannotFollow) {
  ThermalLimits l = wide_limits();
  l.max_air_dut_diff_c = 5.0;
  SetpointGuard guard(l);
  CascadeParams p;  // governor on by default
  CascadeController c(p, guard);
  c.reset(20.0);
  c.set_target(70.0, 1.0);
  // Budget: 5 % of the 3000 s nominal ramp = 150 s of holding r.
  const double budget_s = p.governor_budget_fraction * 3000.0;
  double r_at_budget_c = NAN;
  for (double t = 0.0; t <= 1200.0; t += 5.0) {
    guard.commit(t, c.update(t, 20.0, 20.0));
    if (t <= budget_s) r_at_budget_c = c.reference().value_c();
  }
  // While the budget lasts r stops about governor_lag_c ahead of the device that cannot follow...
  EXPECT_LT(r_at_budget_c - 20.0, p.governor_lag_c + 2.0 / 12.0 + kEpsC);
  // ... and then moves on at the commanded rate: the ramp is late by at most the budget
  // (one 5 s step of slack for where the governor released).
  EXPECT_GT(c.reference().value_c(), 20.0 + (1200.0 - budget_s - 5.0) / 60.0 - kEpsC);
}

TEST(CascadeController, AReferenceAFewMillikelvinFromItsTargetAsksForNoFeedForwardKick) {
  // The start: devices within 0.001 °C of the start temperature asked for +53 °C.
  SetpointGuard guard(wide_limits());
  CascadeParams p;
  p.ff_horizon_s = 10.0;  // one control period
  CascadeController c(p, guard);
  c.reset(20.001);
  c.set_target(20.0, 3.0);
  guard.commit(0.0, 20.0);
  c.update(0.0, 20.001, 20.0);
  // Mean slope over the period: 0.001 °C / 10 s; lead = τ̂ · that = 0.066 °C, far below a kick.
  constexpr double kNoKickC = 0.1;
  EXPECT_LT(std::abs(c.terms().feedforward_c), kNoKickC);
  EXPECT_LT(std::abs(c.terms().requested_c - 20.0), kNoKickC);
}

TEST(CascadeController, TheFeedForwardLeadComesDownBeforeTheEndOfARamp) {
  // Landing: F ≤ B · t_end / 60 + L, B = max_rate_c_per_min of the guard.
  ThermalLimits l = wide_limits();
  l.max_rate_c_per_min = 3.0;
  SetpointGuard guard(l);
  CascadeParams p;
  p.ff_horizon_s = 5.0;
  CascadeController c(p, guard);
  c.reset(20.0);
  c.set_target(21.0, 1.0);  // one minute of ramp left
  c.update(0.0, 20.0, 20.0);
  const double cap_c = l.max_rate_c_per_min / 60.0 * 60.0 + p.landing_lead_c;
  EXPECT_LE(c.terms().feedforward_c, cap_c + kEpsC);
  EXPECT_LT(c.terms().feedforward_c, p.lag_tau_s / 60.0);  // below the steady lead τ̂ · R
  EXPECT_GT(c.terms().feedforward_c, 0.0);
}

TEST(CascadeController, ANaNDeviceReadingGivesAFiniteGuardedSetpoint) {
  SetpointGuard guard(wide_limits());
  CascadeController c(CascadeParams{}, guard);
  c.reset(20.0);
  c.set_target(70.0, 1.0);
  guard.commit(0.0, c.update(0.0, 20.0, 20.0));
  const double integral_before = c.terms().integral_c;
  const double sp = c.update(5.0, NAN, 20.0);
  EXPECT_TRUE(std::isfinite(sp));
  EXPECT_EQ(c.terms().integral_c, integral_before);
}

}  // namespace
}  // namespace ats::thermal
