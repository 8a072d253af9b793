// Timeline: nominal durations, cycles, validation messages, text for `ats profile show`.
#include "ats/thermal/timeline.hpp"
#include "segments.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::thermal {
namespace {

using testing::hold;
using testing::ramp;
using testing::soak;

ProfileSpec typical_plan() {  // DOMAIN.md: +20 → +70 → −40 → +20 at 1 °C/min with soaks
  ProfileSpec p;
  p.start_temp_c = 20.0;
  p.segments = {hold(600), ramp(70, 1.0, "up"), soak(70, 900, 7200), ramp(-40, 1.0, "down"), soak(-40, 900, 7200),
                ramp(20, 2.0, "back")};
  p.repeat_count = 2;
  return p;
}

TEST(BuildTimeline, GivesEachSegmentItsNominalDurationAndChainsTheTimes) {
  TimelineOptions opt;
  opt.soak_settle_allowance_s = 1200.0;
  opt.soak_rate_window_s = 120.0;
  const auto tl = build_timeline(typical_plan(), ThermalLimits{}, opt);
  ASSERT_TRUE(tl) << tl.error().message;
  const auto& seg = tl.value().segments;
  ASSERT_EQ(seg.size(), 12u);
  EXPECT_DOUBLE_EQ(seg[0].nominal_duration_s, 600.0);
  EXPECT_DOUBLE_EQ(seg[1].nominal_duration_s, 50.0 * 60.0);   // 50 °C at 1 °C/min
  EXPECT_DOUBLE_EQ(seg[2].nominal_duration_s, 120.0 + 900.0 + 1200.0);  // rate window + stable_for + allowance
  EXPECT_TRUE(seg[2].duration_is_estimate);
  EXPECT_DOUBLE_EQ(seg[3].nominal_duration_s, 110.0 * 60.0);
  EXPECT_DOUBLE_EQ(seg[5].nominal_duration_s, 60.0 / 2.0 * 60.0);
  EXPECT_EQ(seg[6].cycle, 2);
  EXPECT_EQ(seg[6].index_in_cycle, 0);
  EXPECT_DOUBLE_EQ(seg[3].from_temp_c, 70.0);
  EXPECT_DOUBLE_EQ(seg[3].to_temp_c, -40.0);
  double t = 0.0;
  for (const auto& s : seg) {
    EXPECT_DOUBLE_EQ(s.start_s, t);
    t += s.nominal_duration_s;
    EXPECT_DOUBLE_EQ(s.end_s, t);
  }
  const double one_cycle_s = 600 + 3000 + 2220 + 6600 + 2220 + 1800;
  EXPECT_DOUBLE_EQ(tl.value().total_s, 2 * one_cycle_s);
}

TEST(BuildTimeline, ASoakWhereTheDevicesAlreadyAreNeedsOnlyItsRateWindowAndStableTime) {
  // The demo's first segment: a soak at the start temperature. No settle allowance:
  // the devices do not arrive moving; the rate window must still fill.
  ProfileSpec p;
  p.start_temp_c = 20.0;
  p.segments = {soak(20, 600, 3600), ramp(30, 1.0, "up"), hold(60), soak(30, 600, 3600)};
  TimelineOptions opt;
  const auto tl = build_timeline(p, ThermalLimits{}, opt);
  ASSERT_TRUE(tl) << tl.error().message;
  EXPECT_DOUBLE_EQ(tl.value().segments[0].nominal_duration_s, opt.soak_rate_window_s + 600.0);
  // After the ramp (a short hold does not let the devices settle): the allowance is added.
  EXPECT_DOUBLE_EQ(tl.value().segments[3].nominal_duration_s,
                   opt.soak_rate_window_s + 600.0 + opt.soak_settle_allowance_s);
  EXPECT_NE(format_timeline(tl.value()).find("rate window"), std::string::npos);
}

TEST(BuildTimeline, CapsASoakEstimateAtItsMaxDuration) {
  ProfileSpec p;
  p.segments = {soak(20, 600, 650)};  // estimate 120 s window + 600 s stable: above the 650 s cap
  const auto tl = build_timeline(p, ThermalLimits{});
  ASSERT_TRUE(tl);
  EXPECT_DOUBLE_EQ(tl.value().segments[0].nominal_duration_s, 650.0);
}

struct BadCase {
  const char* name;
  ProfileSpec spec;
  const char* expected_fragment;
};

TEST(BuildTimeline, RejectsBadPlansNamingTheField) {
  const ThermalLimits lim;  // rate ≤ 3 °C/min, DUT −42..+72
  std::vector<BadCase> cases;
  ProfileSpec p;
  p.segments = {ramp(70, 5.0, "fast")};
  cases.push_back({"rate above limit", p, "segment 1 (ramp 'fast'): rate_c_per_min 5 above limits max_rate_c_per_min 3"});
  p.segments = {ramp(70, 0.0)};
  cases.push_back({"zero rate", p, "rate_c_per_min 0 must be > 0"});
  p.segments = {hold(60), ramp(80, 1.0)};
  cases.push_back({"target above DUT limit", p, "segment 2 (ramp): target_c 80 outside limits"});
  p.segments = {soak(20, 600, 300)};
  cases.push_back({"max below stable_for", p, "max_duration_s 300 must be > 0 and >= stable_for_s 600"});
  p.segments = {hold(-1)};
  cases.push_back({"negative hold", p, "duration_s -1 must be finite and >= 0"});
  p.segments = {};
  cases.push_back({"no segments", p, "no segments"});
  p.segments = {hold(1)};
  p.repeat_count = 0;
  cases.push_back({"zero cycles", p, "repeat_count 0 must be >= 1"});
  p.repeat_count = 1;
  p.start_temp_c = NAN;
  cases.push_back({"NaN start", p, "start_temp_c must be a finite temperature"});
  for (const auto& c : cases) {
    const auto tl = build_timeline(c.spec, lim);
    ASSERT_FALSE(tl) << c.name;
    EXPECT_EQ(kind_of(tl), OutcomeKind::fatal);
    EXPECT_NE(tl.error().message.find(c.expected_fragment), std::string::npos)
        << c.name << ": got '" << tl.error().message << "'";
  }
}

TEST(BuildTimeline, RejectsInconsistentLimits) {
  ThermalLimits lim;
  lim.max_dut_temp_c = 90.0;  // above max_air_temp_c 75
  ProfileSpec p;
  p.segments = {hold(1)};
  const auto tl = build_timeline(p, lim);
  ASSERT_FALSE(tl);
  EXPECT_NE(tl.error().message.find("DUT range"), std::string::npos);
}

TEST(FormatTimeline, ShowsEverySegmentTheTotalAndHowTheEtaIsEstimated) {
  const auto tl = build_timeline(typical_plan(), ThermalLimits{});
  ASSERT_TRUE(tl);
  const std::string text = format_timeline(tl.value());
  EXPECT_NE(text.find("2 cycle(s) x 6 segment(s)"), std::string::npos);
  EXPECT_NE(text.find("50 min 00 s"), std::string::npos);           // the +20 → +70 ramp
  EXPECT_NE(text.find("~22 min 00 s"), std::string::npos);          // soak: 2 min window + 15 min + 5 min settling
  EXPECT_NE(text.find("Total (nominal): " + format_duration_s(tl.value().total_s)), std::string::npos);
  EXPECT_NE(text.find("2 min 00 s rate window"), std::string::npos);  // the soak's hidden window, said
  EXPECT_NE(text.find("settle allowance 5 min 00 s"), std::string::npos);
  int rows = 0;
  for (std::size_t pos = 0; (pos = text.find(" -> ", pos)) != std::string::npos; ++pos) ++rows;
  EXPECT_EQ(rows, 12);
}

TEST(FormatDuration, UsesHoursMinutesAndSeconds) {
  EXPECT_EQ(format_duration_s(45.0), "45 s");
  EXPECT_EQ(format_duration_s(750.0), "12 min 30 s");
  EXPECT_EQ(format_duration_s(2 * 3600.0 + 5 * 60.0 + 20.0), "2 h 05 min");
  EXPECT_EQ(format_duration_s(NAN), "?");
}

}  // namespace
}  // namespace ats::thermal
