// SetpointGuard: the one clipping rule (air limits > rate > air–device difference).
#include "ats/thermal/setpoint_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace ats::thermal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rounding slack for comparisons of sums of doubles near 100 °C.
constexpr double kEpsC = 1e-9;

ThermalLimits limits() {
  ThermalLimits l;  // air −45..+75, DUT −42..+72, 3 °C/min, 15 °C difference
  return l;
}

TEST(SetpointGuard, ClipsToTheAirLimits) {
  SetpointGuard g(limits());
  auto d = g.limit(0.0, 90.0, std::nullopt);
  EXPECT_EQ(d.setpoint_c, 75.0);
  EXPECT_TRUE(d.clipped_air);
  d = g.limit(0.0, -60.0, std::nullopt);
  EXPECT_EQ(d.setpoint_c, -45.0);
}

TEST(SetpointGuard, LimitsTheRateAgainstTheLastCommittedSetpoint) {
  SetpointGuard g(limits());
  g.commit(100.0, 20.0);
  const auto d = g.limit(110.0, 30.0, std::nullopt);  // 10 s at 3 °C/min → 0.5 °C
  EXPECT_NEAR(d.setpoint_c, 20.5, kEpsC);
  EXPECT_TRUE(d.clipped_rate);
  EXPECT_FALSE(d.clipped_air);
}

TEST(SetpointGuard, LimitsTheAirDeviceDifference) {
  SetpointGuard g(limits());
  const auto d = g.limit(0.0, 50.0, 20.0);
  EXPECT_EQ(d.setpoint_c, 35.0);
  EXPECT_TRUE(d.clipped_diff);
}

TEST(SetpointGuard, MovesTowardsTheDifferenceBandAtTheMaximumRateWhenItCannotReachIt) {
  SetpointGuard g(limits());
  g.commit(0.0, 60.0);
  const auto d = g.limit(60.0, 60.0, 20.0);  // band 5..35, only 3 °C reachable in 60 s
  EXPECT_NEAR(d.setpoint_c, 57.0, kEpsC);
  EXPECT_TRUE(d.diff_unreachable);
}

TEST(SetpointGuard, ReplacesANonFiniteRequestByTheLastSetpoint) {
  SetpointGuard g(limits());
  g.commit(0.0, 42.0);
  for (double bad : {std::nan(""), kInf, -kInf}) {
    const auto d = g.limit(5.0, bad, 40.0);
    EXPECT_TRUE(d.request_invalid);
    EXPECT_EQ(d.setpoint_c, 42.0);
  }
}

TEST(SetpointGuard, IgnoresANonFiniteDeviceReadingForTheDifferenceBand) {
  SetpointGuard g(limits());
  EXPECT_EQ(g.limit(0.0, 60.0, NAN).setpoint_c, 60.0);
  EXPECT_EQ(g.limit(0.0, 60.0, kInf).setpoint_c, 60.0);
}

TEST(SetpointGuard, RefusesInconsistentLimitsAtConstruction) {
  ThermalLimits l = limits();
  l.max_rate_c_per_min = 0.0;
  EXPECT_THROW(SetpointGuard{l}, std::invalid_argument);
  l = limits();
  l.min_air_temp_c = NAN;
  EXPECT_FALSE(validate_limits(l));
}

// Property: whatever the requests, device readings and times (NaN, ±inf,
// far out of range), every output is finite, inside the air limits, within
// the rate limit of the last committed value, and inside the difference band
// whenever the band is reachable at that rate (otherwise at the full rate
// towards it).
TEST(SetpointGuardProperty, NoSequenceOfInputsProducesASetpointOutsideTheLimits) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto wild = [&](double lo, double hi) {
    const double p = u(rng);
    if (p < 0.05) return std::nan("");
    if (p < 0.08) return kInf;
    if (p < 0.11) return -kInf;
    if (p < 0.15) return lo - 1000.0 * u(rng);
    if (p < 0.19) return hi + 1000.0 * u(rng);
    return lo + (hi - lo) * u(rng);
  };
  constexpr int kCases = 2000;
  constexpr int kStepsPerCase = 50;
  int checked = 0;
  for (int c = 0; c < kCases; ++c) {
    ThermalLimits l;
    l.min_air_temp_c = -70.0 + 40.0 * u(rng);
    l.max_air_temp_c = 60.0 + 100.0 * u(rng);
    l.min_dut_temp_c = l.min_air_temp_c + 5.0 * u(rng);
    l.max_dut_temp_c = l.max_air_temp_c - 5.0 * u(rng);
    l.max_rate_c_per_min = 0.1 + 10.0 * u(rng);
    l.max_air_dut_diff_c = 1.0 + 30.0 * u(rng);
    SetpointGuard g(l);
    double t = 0.0;
    for (int k = 0; k < kStepsPerCase; ++k) {
      t += 0.5 + 20.0 * u(rng);
      const double req = wild(l.min_air_temp_c, l.max_air_temp_c);
      const double dev = wild(l.min_dut_temp_c, l.max_dut_temp_c);
      const auto prev = g.last_written_c();
      const auto prev_t = g.last_written_at_s();
      const auto d = g.limit(t, req, dev);
      ASSERT_TRUE(std::isfinite(d.setpoint_c));
      ASSERT_GE(d.setpoint_c, l.min_air_temp_c);
      ASSERT_LE(d.setpoint_c, l.max_air_temp_c);
      if (prev) {
        const double step = l.max_rate_c_per_min * (t - *prev_t) / 60.0;
        ASSERT_LE(std::abs(d.setpoint_c - *prev), step + kEpsC);
        if (std::isfinite(dev) && std::abs(*prev - dev) <= l.max_air_dut_diff_c + step &&
            dev - l.max_air_dut_diff_c <= l.max_air_temp_c && dev + l.max_air_dut_diff_c >= l.min_air_temp_c) {
          ASSERT_LE(std::abs(d.setpoint_c - dev), l.max_air_dut_diff_c + kEpsC);
          ++checked;
        } else if (std::isfinite(dev) && std::abs(d.setpoint_c - dev) > l.max_air_dut_diff_c + kEpsC) {
          // Band out of reach: moved the full allowed step towards it, or stopped at an air limit.
          const bool full_step = std::abs(std::abs(d.setpoint_c - *prev) - step) <= kEpsC &&
                                 std::abs(d.setpoint_c - dev) < std::abs(*prev - dev);
          const bool at_air_limit = d.setpoint_c == l.min_air_temp_c || d.setpoint_c == l.max_air_temp_c;
          ASSERT_TRUE(full_step || at_air_limit);
        }
      } else if (std::isfinite(dev) && dev >= l.min_air_temp_c && dev <= l.max_air_temp_c) {
        ASSERT_LE(std::abs(d.setpoint_c - dev), l.max_air_dut_diff_c + kEpsC);
      }
      if (u(rng) < 0.8) g.commit(t, d.setpoint_c);  // some writes fail: not committed
    }
  }
  EXPECT_GT(checked, kCases * kStepsPerCase / 10);  // the difference clause was really exercised
}

}  // namespace
}  // namespace ats::thermal
