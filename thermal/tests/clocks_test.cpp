// Clocks: stepped time moves only on wait and reports dt; scaled and real
// clocks wait to absolute deadlines.
#include "ats/thermal/clocks.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

namespace ats::thermal {
namespace {

TEST(SteppedClock, JumpsToTheDeadlineAndReportsTheStep) {
  std::vector<double> steps;
  SteppedClock clock(10.0, [&](double dt_s) { steps.push_back(dt_s); });
  EXPECT_EQ(clock.now_s(), 10.0);
  clock.wait_until_s(15.0);
  clock.wait_until_s(22.5);
  EXPECT_EQ(clock.now_s(), 22.5);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0], 5.0);
  EXPECT_EQ(steps[1], 7.5);
}

TEST(SteppedClock, IgnoresDeadlinesInThePastAndNaN) {
  int calls = 0;
  SteppedClock clock(5.0, [&](double) { ++calls; });
  clock.wait_until_s(4.0);
  clock.wait_until_s(5.0);
  clock.wait_until_s(std::nan(""));
  EXPECT_EQ(clock.now_s(), 5.0);
  EXPECT_EQ(calls, 0);
}

TEST(ScaledClock, RunsScaleTimesFasterThanWallTime) {
  constexpr double kScale = 600.0;
  // 30 simulated s at 600× = 50 ms of wall time.
  constexpr double kDeadlineS = 30.0;
  // Wall-clock jitter on a loaded 2-core machine: up to 40 ms late = 24 s simulated.
  constexpr double kLateToleranceS = 24.0;
  ScaledClock clock(kScale);
  const auto wall0 = std::chrono::steady_clock::now();
  clock.wait_until_s(kDeadlineS);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  EXPECT_GE(clock.now_s(), kDeadlineS);
  EXPECT_LT(clock.now_s(), kDeadlineS + kLateToleranceS);
  EXPECT_LT(wall_s, (kDeadlineS + kLateToleranceS) / kScale);
}

TEST(ScaledClock, RejectsANonPositiveScale) {
  EXPECT_THROW(ScaledClock(0.0), std::invalid_argument);
  EXPECT_THROW(ScaledClock(-2.0), std::invalid_argument);
}

TEST(RealClock, AbsoluteDeadlinesDoNotAccumulateDrift) {
  // Ten waits to t_k = k · 10 ms: the end lands at 100 ms however long each
  // iteration's own work took (here: the wait itself).
  constexpr double kIntervalS = 0.010;
  constexpr int kWaits = 10;
  // Scheduler wake-up latency on a loaded machine, paid once (not ×10).
  constexpr double kLateToleranceS = 0.030;
  RealClock clock;
  for (int k = 1; k <= kWaits; ++k) clock.wait_until_s(k * kIntervalS);
  EXPECT_GE(clock.now_s(), kWaits * kIntervalS);
  EXPECT_LT(clock.now_s(), kWaits * kIntervalS + kLateToleranceS);
}

}  // namespace
}  // namespace ats::thermal
