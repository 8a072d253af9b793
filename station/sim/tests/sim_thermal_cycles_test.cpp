// The virtual rig's units count the thermal cycles they went through from their
// own case temperature (sim_thermal_cycles.hpp).
#include "ats/station/sim/sim_thermal_cycles.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

using ats::station::cycle_counter_for;
using ats::station::ThermalCycleCounter;
using ats::thermal::ProfileSpec;
using ats::thermal::SegmentKind;
using ats::thermal::SegmentSpec;

// training-short.toml's cycle: +20 → +30 → +10 → +20 °C, then a hold.
ProfileSpec short_cycle(int repeat_count) {
  ProfileSpec p;
  p.start_temp_c = 20.0;
  p.repeat_count = repeat_count;
  for (double target : {30.0, 10.0, 20.0}) {
    SegmentSpec s;
    s.kind = SegmentKind::ramp;
    s.target_c = target;
    s.rate_c_per_min = 2.0;
    p.segments.push_back(s);
  }
  SegmentSpec hold;
  hold.kind = SegmentKind::hold;
  hold.duration_s = 120.0;
  p.segments.push_back(hold);
  return p;
}

// One cycle sampled every 0.1 °C, with an end-of-ramp overshoot of overshoot_c
// above +20 on the way back (a real cascade overshoots ≈ 2 °C).
void append_cycle(std::vector<double>& temps_c, double overshoot_c) {
  for (double t = 20.0; t < 30.0; t += 0.1) temps_c.push_back(t);
  for (double t = 30.0; t > 10.0; t -= 0.1) temps_c.push_back(t);
  for (double t = 10.0; t < 20.0 + overshoot_c; t += 0.1) temps_c.push_back(t);
  for (double t = 20.0 + overshoot_c; t > 20.0; t -= 0.1) temps_c.push_back(t);
  for (int i = 0; i < 50; ++i) temps_c.push_back(20.0);  // the hold
}

TEST(ThermalCycleCounter, CountsANewCycleWhenTheUnitLeavesTheStartTemperatureAfterBothExtremes) {
  auto counter = cycle_counter_for(short_cycle(3));
  ASSERT_TRUE(counter.has_value());
  std::vector<double> temps_c;
  for (int c = 0; c < 3; ++c) append_cycle(temps_c, 2.0);
  std::vector<double> fired_at_c;
  for (double t : temps_c) {
    if (counter->update(t)) fired_at_c.push_back(t);
  }
  ASSERT_EQ(fired_at_c.size(), 2u) << "three cycles: two new ones begin";
  EXPECT_EQ(counter->cycles(), 2);
  // reach = min(3 °C, 15 % of the 20 °C span) = 3 °C: the new cycle is counted on
  // the first ramp of the next cycle, just past +23 °C.
  constexpr double kStepTolerance_c = 0.1 + 1e-9;  // the synthetic trajectory's step
  for (double t : fired_at_c) EXPECT_NEAR(t, 23.0, kStepTolerance_c);
}

TEST(ThermalCycleCounter, AnOvershootSmallerThanTheReachDoesNotStartACycle) {
  ThermalCycleCounter counter(20.0, 30.0, 10.0, 3.0);
  std::vector<double> temps_c;
  append_cycle(temps_c, 2.5);  // overshoot 2.5 °C < reach 3 °C
  for (double t : temps_c) EXPECT_FALSE(counter.update(t)) << "at " << t << " °C";
  EXPECT_EQ(counter.cycles(), 0);
}

TEST(ThermalCycleCounter, HalfACycleIsNotACycle) {
  ThermalCycleCounter counter(20.0, 30.0, 10.0, 3.0);
  // Up to the hot extreme, back to start and out again: the cold extreme was never reached.
  for (double t = 20.0; t < 30.0; t += 0.1) counter.update(t);
  for (double t = 30.0; t > 20.0; t -= 0.1) counter.update(t);
  for (double t = 20.0; t < 30.0; t += 0.1) EXPECT_FALSE(counter.update(t));
  EXPECT_EQ(counter.cycles(), 0);
}

TEST(ThermalCycleCounter, ASingleCycleProfileOrOneThatNeverLeavesItsStartHasNothingToCount) {
  EXPECT_FALSE(cycle_counter_for(short_cycle(1)).has_value());
  ProfileSpec flat = short_cycle(5);
  for (auto& s : flat.segments) s.target_c = 20.5;
  EXPECT_FALSE(cycle_counter_for(flat).has_value());
}

}  // namespace
