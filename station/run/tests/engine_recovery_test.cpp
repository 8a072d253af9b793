// engine_recovery_test.cpp — RunEngine: runs that heal (lost instrument links
// reopened with back-off), suspensions that settle (clear-for time, too many,
// too long), the state after a cleared suspension, partial scans, resuming
// paused, and a summary over the whole run. On engine_bench.hpp.
#include "engine_bench.hpp"

#include "ats/station/run/link_supervisor.hpp"
#include "ats/station/run/suspension_policy.hpp"
#include "ats/test/files.hpp"

#include <gtest/gtest.h>

namespace ats::station {
namespace engine_recovery_test {

using namespace engine_bench;

std::string with_recovery(const std::string& keys) { return std::string(kPlanText) + "[recovery]\n" + keys + "\n"; }

constexpr double kInterval_s = 2.0;  // the bench plan's sampling interval

TEST(RunEngineRecovery, ASuspendedRunResumesOnlyAfterTheConditionHeldClearForThePlannedTime) {
  constexpr double kClearFor_s = 30.0;
  Bench b(with_recovery("clear_for_s = 30"), outage(60.0, 90.0));
  const RunSummary sum = b.run({});
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason << "\n" << b.recorder.dump();
  const std::size_t suspended = b.recorder.find("suspended:");
  const std::size_t cleared = b.recorder.find("running: condition cleared", suspended);
  ASSERT_LT(cleared, b.recorder.events.size()) << b.recorder.dump();
  // The link is back at 90 s; resuming before 90 + clear_for_s would not have
  // waited for it to hold. One interval of slack: the check runs per sample.
  EXPECT_GE(b.recorder.event_times_s[cleared], 90.0 + kClearFor_s - kInterval_s) << b.recorder.dump();
  EXPECT_LE(b.recorder.event_times_s[cleared], 90.0 + kClearFor_s + 2 * kInterval_s) << b.recorder.dump();
}

TEST(RunEngineRecovery, MoreSuspensionsInAnHourThanThePlanAllowsAbortTheRunToTheSafeStateSayingWhy) {
  Bench b(with_recovery("clear_for_s = 4\nmax_suspensions_per_hour = 3\nreconnect_min_s = 1"));
  // The scanner link drops four times, 30 s apart: the chamber stays reachable, so the abort's safe setpoint arrives.
  for (int i = 0; i < 4; ++i) b.scanner->down_s.push_back({40.0 + 30.0 * i, 50.0 + 30.0 * i});
  const RunSummary sum = b.run({});
  EXPECT_EQ(sum.final_state, RunState::aborted) << b.recorder.dump();
  EXPECT_NE(sum.reason.find("max_suspensions_per_hour = 3"), std::string::npos) << sum.reason;
  EXPECT_EQ(sum.suspensions, 4u);
  ASSERT_FALSE(b.chamber->written_setpoints_c().empty());
  EXPECT_DOUBLE_EQ(b.chamber->written_setpoints_c().back(), b.plan.safe_state.safe_temp_c);
}

TEST(RunEngineRecovery, ASuspensionThatDoesNotClearWithinThePlannedTimeAbortsTheRun) {
  Bench b(with_recovery("recover_within_s = 40"), outage(60.0, 1e9));
  const RunSummary sum = b.run({});
  EXPECT_EQ(sum.final_state, RunState::aborted) << b.recorder.dump();
  EXPECT_NE(sum.reason.find("not recovered within 40 s"), std::string::npos) << sum.reason;
  EXPECT_NE(sum.reason.find("chamber link lost"), std::string::npos) << sum.reason;
  // The abort is decided within a sample of the limit after the suspension began (60 s +
  // outage_to_safe_s); the exit hold that follows (chamber_policy.cpp) ends the run later.
  const std::size_t aborting = b.recorder.find("aborting: not recovered within 40 s");
  ASSERT_LT(aborting, b.recorder.events.size()) << b.recorder.dump();
  EXPECT_LE(b.recorder.event_times_s[aborting], 60.0 + 6.0 + 40.0 + 2 * kInterval_s) << b.recorder.dump();
  EXPECT_GE(b.recorder.event_times_s[aborting], 60.0 + 40.0) << b.recorder.dump();
  EXPECT_GE(sum.run_time_s, b.recorder.event_times_s[aborting]);
}

TEST(RunEngineRecovery, ASuspensionThatClearsReturnsToTheStateTheRunWasInAndNamesNoOther) {
  // The devices start at +24 °C, the profile at +20 °C: the run is
  // preconditioning when the scanner link drops; suspended, the chamber goes
  // to its safe temperature (+20 °C, the start temperature) and the devices
  // get there meanwhile.
  std::string text = with_recovery("clear_for_s = 4\nrecover_within_s = 20000");
  test::replace_all(text, "safe_hold_s = 600", "safe_hold_s = 20000");
  Bench b(text, {}, 24.0);
  b.scanner->down_s = {{10.0, 4000.0}};
  const RunSummary sum = b.run({});
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason << "\n" << b.recorder.dump();
  const std::size_t suspended = b.recorder.find("suspended:");
  ASSERT_LT(suspended, b.recorder.events.size()) << b.recorder.dump();
  ASSERT_LT(b.recorder.find("preconditioning:"), suspended) << "suspended while preconditioning";
  const std::size_t back = b.recorder.find("preconditioning: condition cleared after", suspended);
  ASSERT_LT(back, b.recorder.events.size()) << "back to the state it was in\n" << b.recorder.dump();
  // The reason says how long the suspension lasted, not the runner's phase
  // (which may differ from the run's state: "preconditioning: condition cleared: running").
  EXPECT_EQ(b.recorder.events[back].second.find("condition cleared: "), std::string::npos) << b.recorder.events[back].second;
  EXPECT_NE(b.recorder.events[back].second.find("(suspended at 10.0 s)"), std::string::npos) << b.recorder.events[back].second;
  // The next state change is the run's own: the devices reached the start temperature.
  std::size_t next = back + 1;
  while (next < b.recorder.events.size() && b.recorder.events[next].first != db::EventKind::state) ++next;
  ASSERT_LT(next, b.recorder.events.size());
  EXPECT_EQ(b.recorder.events[next].second, "running: devices at the start temperature") << b.recorder.dump();
}

TEST(RunEngineRecovery, ALostScannerSuspendsTheRunIsReopenedWithBoundedBackOffAndTheRunCompletes) {
  Bench b(with_recovery("clear_for_s = 10\nreconnect_min_s = 2\nreconnect_max_s = 8"));
  constexpr double kDownFrom_s = 60.0, kDownTo_s = 100.0;
  b.scanner->down_s = {{kDownFrom_s, kDownTo_s}};
  const RunSummary sum = b.run({});
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason << "\n" << b.recorder.dump();
  EXPECT_TRUE(b.recorder.has("scanner link lost at 60.0 s")) << b.recorder.dump();
  EXPECT_TRUE(b.recorder.has("suspended: scanner link lost")) << b.recorder.dump();
  EXPECT_TRUE(b.recorder.has("scanner link restored after")) << b.recorder.dump();
  EXPECT_TRUE(b.recorder.has("running: condition cleared")) << b.recorder.dump();
  // Attempts: at the loss (62 s: the sample after the failed one), then +2, +4, +8, +8 … s.
  const auto& t = b.scanner->reconnect_times_s;
  ASSERT_GE(t.size(), 3u);
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double gap = t[i] - t[i - 1];
    const double planned = backoff_delay_s(static_cast<int>(i), {2.0, 8.0});
    // The engine tries at sample times: up to one interval after the planned moment.
    EXPECT_GE(gap, planned - 1e-9) << "attempt " << i;
    EXPECT_LE(gap, planned + kInterval_s + 1e-9) << "attempt " << i;
  }
  EXPECT_GE(t.back(), kDownTo_s);
  EXPECT_LE(t.back(), kDownTo_s + 8.0 + kInterval_s) << "the last wait is bounded by reconnect_max_s";
}

TEST(RunEngineRecovery, AChannelThatStaysFaultedIsRetriedOnceRecordedAsMissingAndOnlyItsDeviceIsInconclusive) {
  Bench b;
  b.scanner->faulted_channel = 102;  // U-2's output
  const RunSummary sum = b.run({});
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  ASSERT_EQ(sum.verdicts.size(), 2u);
  EXPECT_EQ(sum.verdicts[0].overall, OverallVerdict::pass) << format_verdict_line(sum.verdicts[0]);
  EXPECT_EQ(sum.verdicts[1].overall, OverallVerdict::inconclusive) << format_verdict_line(sum.verdicts[1]);
  EXPECT_EQ(sum.verdicts[1].checks[0].name, "completeness");
  EXPECT_EQ(sum.verdicts[1].checks[0].status, CheckStatus::not_evaluated);
  // Retried once per sample (channel_retries = 1), one event for the whole streak.
  EXPECT_EQ(static_cast<std::size_t>(b.scanner->channel_reads), b.recorder.samples.size());
  EXPECT_EQ(b.recorder.count("channel 102 (U-2 output) faulted at sample 0"), 1u) << b.recorder.dump();
  for (const auto& s : b.recorder.samples) {
    ASSERT_EQ(s.readings.size(), 2u);
    EXPECT_TRUE(s.readings[0].volts.has_value()) << "U-1 kept at sample " << s.seq;
    EXPECT_FALSE(s.readings[1].volts.has_value()) << "U-2 missing at sample " << s.seq;
  }
}

TEST(RunEngineRecovery, ARunStoppedWhilePausedResumesPausedAndWritesNoSetpointUntilTheOperatorResumes) {
  Bench b;
  EngineOptions o;
  ResumePoint r;
  r.next_sample = 30;
  r.samples_before = 30;
  r.paused = true;
  o.resume = r;
  o.epoch_s = b.clock.now_s() - 30 * kInterval_s;
  std::size_t writes_at_resume = 0;
  constexpr std::uint64_t kOperatorResumeAt = 45;
  const RunSummary sum = b.run(o, [&](RunEngine& e, std::uint64_t k) {
    if (k == kOperatorResumeAt) {
      writes_at_resume = b.chamber->written_setpoints_c().size();
      e.request_resume();
    }
  });
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  EXPECT_EQ(writes_at_resume, 0u) << "paused: the chamber keeps its setpoint";
  EXPECT_EQ(b.recorder.samples.front().state, "paused");
  EXPECT_TRUE(b.recorder.has("paused: operator pause in force when the run stopped")) << b.recorder.dump();
  EXPECT_TRUE(b.recorder.has("running: operator resume"));
  // The summary counts the whole run, not this session.
  EXPECT_EQ(sum.session_samples, b.recorder.samples.size());
  EXPECT_EQ(sum.samples, 30u + b.recorder.samples.size());
}

TEST(RunEngineRecovery, EveryStateEventCarriesWhetherAnOperatorPauseIsInForce) {
  Bench b;
  const RunSummary sum = b.run({}, [](RunEngine& e, std::uint64_t k) {
    if (k == 10) e.request_pause();
    if (k == 20) e.request_interrupt();
  });
  ASSERT_EQ(sum.final_state, RunState::interrupted);
  const std::size_t last = b.recorder.find("interrupted:");
  ASSERT_LT(last, b.recorder.events.size());
  EXPECT_NE(b.recorder.event_details[last].find("\"operator_pause\":true"), std::string::npos)
      << b.recorder.event_details[last];
  const std::size_t first = b.recorder.find("preparing:");
  EXPECT_NE(b.recorder.event_details[first].find("\"operator_pause\":false"), std::string::npos);
}

TEST(SuspensionPolicy, CountsSuspensionsInASlidingHourAndJudgesTheirLength) {
  SuspensionPolicy p({2, 100.0});
  EXPECT_FALSE(p.on_suspended(0.0));
  p.on_cleared(10.0);
  EXPECT_FALSE(p.on_suspended(1000.0));
  p.on_cleared(1010.0);
  EXPECT_TRUE(p.on_suspended(3599.0)) << "three within 3600 s";
  p.on_cleared(3600.0);
  SuspensionPolicy q({2, 100.0});
  EXPECT_FALSE(q.on_suspended(0.0));
  q.on_cleared(1.0);
  EXPECT_FALSE(q.on_suspended(1000.0));
  q.on_cleared(1001.0);
  EXPECT_FALSE(q.on_suspended(3600.0)) << "the first has left the window";
  EXPECT_FALSE(q.check(3700.0));
  EXPECT_TRUE(q.check(3700.5));
}

TEST(LinkBackoff, StartsAtOnceThenDoublesFromTheMinimumAndNeverExceedsTheMaximum) {
  const BackoffPolicy p{2.0, 60.0};
  EXPECT_EQ(backoff_delay_s(0, p), 0.0);
  EXPECT_EQ(backoff_delay_s(1, p), 2.0);
  EXPECT_EQ(backoff_delay_s(2, p), 4.0);
  EXPECT_EQ(backoff_delay_s(5, p), 32.0);
  EXPECT_EQ(backoff_delay_s(6, p), 60.0);
  EXPECT_EQ(backoff_delay_s(1000, p), 60.0);
}

}  // namespace engine_recovery_test
}  // namespace ats::station
