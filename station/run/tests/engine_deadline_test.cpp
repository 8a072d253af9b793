#include "ats/station/run/deadline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace ats::station {
namespace {

/// A clock that jumps to each deadline plus a lateness chosen by the test, and
/// lets the test add "work" time between waits.
class FakeClock final : public thermal::Clock {
 public:
  double now_s() const override { return now_; }
  void wait_until_s(double deadline_s) override {
    ++waits;
    if (deadline_s > now_) now_ = deadline_s;
    now_ += lateness ? lateness(waits) : 0.0;
  }
  void work(double dt_s) { now_ += dt_s; }
  double now_ = 0.0;
  int waits = 0;
  std::function<double(int)> lateness;
};

// Exact-binary spacing would hide accumulation error; 0.1 s is not
// representable, so accumulating it a million times drifts by ~1e-6 s.
constexpr double kInterval_s = 0.1;

TEST(DeadlineScheduler, DeadlinesStayOnTheAbsoluteGridWhateverTheLateness) {
  FakeClock clock;
  clock.lateness = [](int n) { return (n % 7) * 0.013; };  // up to 0.078 s late, < one interval
  DeadlineScheduler s(clock, 5.0, kInterval_s);
  constexpr int kTicks = 100000;
  Tick last;
  for (int k = 0; k < kTicks; ++k) {
    last = s.wait_next();
    ASSERT_EQ(last.index, static_cast<std::uint64_t>(k));
    ASSERT_EQ(last.deadline_s, 5.0 + k * kInterval_s);  // exact: same formula, no accumulation
  }
  EXPECT_EQ(s.missed_count(), 0u);
  EXPECT_NEAR(last.deadline_s, 5.0 + (kTicks - 1) * kInterval_s, 0.0);
  EXPECT_NEAR(s.max_lateness_s(), 6 * 0.013, 1e-9);
}

TEST(DeadlineScheduler, AccumulatedSleepsWouldDriftButTheSchedulerDoesNot) {
  // Baseline: what a naive "t += interval" loop would compute.
  double accumulated = 0.0;
  for (int k = 0; k < 1000000; ++k) accumulated += kInterval_s;
  FakeClock clock;
  DeadlineScheduler s(clock, 0.0, kInterval_s, 1000000);
  const Tick t = s.wait_next();
  EXPECT_EQ(t.deadline_s, 1000000 * kInterval_s);
  EXPECT_NE(accumulated, t.deadline_s);  // the naive loop has drifted
}

TEST(DeadlineScheduler, SkipsToTheLatestPassedDeadlineAndCountsTheMissedOnes) {
  FakeClock clock;
  DeadlineScheduler s(clock, 0.0, 1.0);
  EXPECT_EQ(s.wait_next().index, 0u);
  clock.work(3.5);  // a scan that took 3.5 intervals: deadlines 1, 2 missed, 3 passed
  const Tick t = s.wait_next();
  EXPECT_EQ(t.index, 3u);
  EXPECT_EQ(t.skipped, 2u);
  EXPECT_DOUBLE_EQ(t.lateness_s, 0.5);
  EXPECT_EQ(s.missed_count(), 2u);
  EXPECT_EQ(s.wait_next().index, 4u);
  EXPECT_EQ(s.missed_count(), 2u);
}

TEST(DeadlineScheduler, LateButBeforeTheNextDeadlineIsNotMissed) {
  FakeClock clock;
  DeadlineScheduler s(clock, 0.0, 1.0);
  s.wait_next();
  clock.work(1.9);  // deadline 1 passed, deadline 2 not yet
  const Tick t = s.wait_next();
  EXPECT_EQ(t.index, 1u);
  EXPECT_EQ(t.skipped, 0u);
  EXPECT_NEAR(t.lateness_s, 0.9, 1e-12);
}

TEST(DeadlineScheduler, ResumedGridContinuesAtTheFirstIndex) {
  FakeClock clock;
  clock.now_ = 100.0;
  DeadlineScheduler s(clock, 100.0 - 42 * 2.0, 2.0, 42);
  const Tick t = s.wait_next();
  EXPECT_EQ(t.index, 42u);
  EXPECT_DOUBLE_EQ(t.deadline_s, 100.0);
  EXPECT_EQ(clock.waits, 0);  // already due: no wait
}

TEST(DeadlineScheduler, RefusesANonPositiveInterval) {
  FakeClock clock;
  EXPECT_THROW(DeadlineScheduler(clock, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(DeadlineScheduler(clock, 0.0, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace ats::station

namespace ats::station {
namespace {

TEST(DeadlineSchedulerInterruptible, ReturnsEarlyOnARequestAndThenAimsAtTheSameDeadline) {
  FakeClock clock;
  DeadlineScheduler s(clock, 0.0, 10.0);
  s.wait_next();  // k = 0 at t = 0
  int slices = 0;
  auto interrupted = [&] { return ++slices > 3; };  // request arrives after three slices
  const auto none = s.wait_next(interrupted, 1.0);
  EXPECT_FALSE(none.has_value());
  EXPECT_DOUBLE_EQ(clock.now_s(), 3.0);  // waited three 1 s slices
  const auto tick = s.wait_next([] { return false; }, 1.0);
  ASSERT_TRUE(tick.has_value());
  EXPECT_EQ(tick->index, 1u);
  EXPECT_DOUBLE_EQ(tick->deadline_s, 10.0);
  EXPECT_EQ(s.missed_count(), 0u);
}

TEST(DeadlineSchedulerInterruptible, CountsSkippedDeadlinesOnceAcrossAnInterruptedWait) {
  FakeClock clock;
  DeadlineScheduler s(clock, 0.0, 1.0);
  s.wait_next();
  clock.work(2.5);  // deadlines 1 missed, 2 passed → aims at 2 (already due)
  const auto tick = s.wait_next([] { return true; }, 0.1);  // due at once: no wait to interrupt
  ASSERT_TRUE(tick.has_value());
  EXPECT_EQ(tick->index, 2u);
  EXPECT_EQ(tick->skipped, 1u);
  EXPECT_EQ(s.missed_count(), 1u);
}

}  // namespace
}  // namespace ats::station
