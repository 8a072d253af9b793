// ChamberWatch (loop mode and alarm word) and ClipReport (which clipped
// setpoints are worth a warning): pure classes, known answers.
#include "ats/thermal/chamber_watch.hpp"
#include "ats/thermal/clip_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace ats::thermal {
namespace chamber_watch_test {

WatchInput period(double t_s, bool running, std::uint32_t alarm = 0, bool may_restore = true) {
  WatchInput in;
  in.t_s = t_s;
  in.link_ok = true;
  in.running = running;
  in.mode = running ? "10 (run value)" : "62 (stop value)";
  in.alarm_bits = alarm;
  in.loop_expected = true;
  in.may_restore = may_restore;
  return in;
}

bool has(const WatchVerdict& v, const std::string& kind) {
  return std::any_of(v.events.begin(), v.events.end(), [&](const ThermalEvent& e) { return e.kind == kind; });
}

TEST(ChamberWatch, ALoopSwitchedOffIsReportedRestoredOnceAndThenASuspensionCondition) {
  ChamberWatch w;
  EXPECT_TRUE(w.observe(period(0.0, true)).condition.empty());
  // GIVEN the loop switched off at the panel
  const WatchVerdict first = w.observe(period(5.0, false));
  // THEN an event and one restore attempt, no condition yet
  EXPECT_TRUE(has(first, "mode_lost"));
  EXPECT_TRUE(first.restore);
  EXPECT_TRUE(first.condition.empty());
  EXPECT_NE(first.events.front().message.find("62 (stop value)"), std::string::npos);
  // AND when it is still off a period later: the condition, no second attempt
  const WatchVerdict second = w.observe(period(10.0, false));
  EXPECT_FALSE(second.restore);
  EXPECT_NE(second.condition.find("after one restore attempt"), std::string::npos) << second.condition;
  EXPECT_FALSE(w.observe(period(15.0, false)).restore);
  // AND when it runs again: restored, and the off time counted (10 s since it was first seen off... to 20 s)
  const WatchVerdict back = w.observe(period(20.0, true));
  EXPECT_TRUE(has(back, "mode_restored"));
  EXPECT_TRUE(back.condition.empty());
  EXPECT_DOUBLE_EQ(w.loop_off_s(), 15.0);
  // AND a later loss gets its own restore attempt
  EXPECT_TRUE(w.observe(period(25.0, false)).restore);
}

TEST(ChamberWatch, WithoutARemoteRestoreTheConditionHoldsAtOnce) {
  ChamberWatch w;
  const WatchVerdict v = w.observe(period(0.0, false, 0, /*may_restore=*/false));
  EXPECT_FALSE(v.restore);
  EXPECT_NE(v.condition.find("no remote restore"), std::string::npos) << v.condition;
}

TEST(ChamberWatch, AnAlarmWordIsAConditionWhileSetAndReportedWhenCleared) {
  ChamberWatch w;
  const WatchVerdict v = w.observe(period(0.0, true, 0x4));
  EXPECT_TRUE(has(v, "alarm"));
  EXPECT_NE(v.condition.find("0x0004"), std::string::npos) << v.condition;
  EXPECT_FALSE(w.observe(period(5.0, true, 0x4)).condition.empty());
  const WatchVerdict cleared = w.observe(period(10.0, true, 0));
  EXPECT_TRUE(has(cleared, "alarm_cleared"));
  EXPECT_TRUE(cleared.condition.empty());
  EXPECT_DOUBLE_EQ(w.alarm_s(), 10.0);
}

TEST(ChamberWatch, NothingIsConcludedWhenTheLinkIsDownOrTheLoopIsNotExpected) {
  ChamberWatch w;
  WatchInput down = period(0.0, false);
  down.link_ok = false;
  EXPECT_TRUE(w.observe(down).events.empty());
  WatchInput not_started = period(5.0, false);
  not_started.loop_expected = false;
  EXPECT_TRUE(w.observe(not_started).events.empty());
  EXPECT_DOUBLE_EQ(w.loop_off_s(), 0.0);
}

GuardDecision clip(double requested_c, double setpoint_c) {
  GuardDecision g;
  g.requested_c = requested_c;
  g.setpoint_c = setpoint_c;
  g.clipped_air = requested_c != setpoint_c;
  return g;
}

TEST(ClipReport, AClipSmallerThanTheEncodingResolutionIsNoWarning) {
  // The demo: "+61.17 °C limited to +61.17 °C", 0.004 °C on an int16 0.1 °C register.
  ClipReport r(300.0);
  EXPECT_FALSE(r.on_setpoint(0.0, clip(61.174, 61.170), 0.1));
  EXPECT_EQ(r.significant_clips(), 0u);
  EXPECT_FALSE(r.flush(10.0));
}

TEST(ClipReport, RepeatedClipsGiveOneWarningAndOneSummary) {
  ClipReport r(300.0);
  const auto first = r.on_setpoint(0.0, clip(80.0, 75.0), 1e-4);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->kind, "limit_clip");
  for (int k = 1; k <= 20; ++k) EXPECT_FALSE(r.on_setpoint(5.0 * k, clip(80.0 + k, 75.0), 1e-4)) << k;
  // Unclipped again, after more than the interval: the summary of the 20 that followed.
  const auto summary = r.on_setpoint(400.0, GuardDecision{}, 1e-4);
  ASSERT_TRUE(summary);
  EXPECT_EQ(summary->kind, "limit_clip_summary");
  EXPECT_NE(summary->message.find("20 more setpoint(s)"), std::string::npos) << summary->message;
  EXPECT_NE(summary->message.find("largest change 25.00 °C"), std::string::npos) << summary->message;
  EXPECT_EQ(r.significant_clips(), 21u);
}

TEST(ClipReport, ClipsWithinTheIntervalAreFoldedIntoTheNextSummary) {
  ClipReport r(300.0);
  ASSERT_TRUE(r.on_setpoint(0.0, clip(80.0, 75.0), 1e-4));
  EXPECT_FALSE(r.on_setpoint(5.0, GuardDecision{}, 1e-4));     // episode over, nothing pending
  EXPECT_FALSE(r.on_setpoint(10.0, clip(79.0, 75.0), 1e-4));   // a second episode inside 300 s: no warning
  EXPECT_FALSE(r.on_setpoint(15.0, GuardDecision{}, 1e-4));    // ends inside the interval: held back
  const auto end = r.flush(20.0);                              // end of the run
  ASSERT_TRUE(end);
  EXPECT_NE(end->message.find("1 more setpoint(s)"), std::string::npos) << end->message;
}

}  // namespace chamber_watch_test
}  // namespace ats::thermal
