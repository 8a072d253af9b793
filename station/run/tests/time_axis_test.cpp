// time_axis_test.cpp — where a resumed run's time axis continues (time_axis.hpp).
#include "ats/station/run/time_axis.hpp"

#include <gtest/gtest.h>

namespace ats::station {
namespace time_axis_test {

constexpr double kInterval_s = 2.0;

PriorSession prior(const std::string& clock, double epoch_clock_s, double heartbeat_time_s, double heartbeat_unix_s) {
  PriorSession p;
  p.clock = clock;
  p.epoch_clock_s = epoch_clock_s;
  p.heartbeat_time_s = heartbeat_time_s;
  p.heartbeat_unix_s = heartbeat_unix_s;
  return p;
}

TEST(TimeAxis, TheSameRigStillRunningContinuesTheAxisExactlyAndLeavesTheUnstoredSamplesOut) {
  TimeAxisInput in;
  in.last = prior("rig-stepped", 1000.0, 390.0, 5000.0);
  in.last_stored_s = 398.0;  // last sample k = 199 stored; the killed station had gone on to 420 s
  in.last_k = 199;
  in.interval_s = kInterval_s;
  in.clock = "rig-stepped";
  in.clock_now_s = 1420.0;
  in.unix_now_s = 5002.0;
  const auto c = continue_time_axis(in);
  EXPECT_TRUE(c.exact) << c.how;
  EXPECT_DOUBLE_EQ(c.t_now_s, 420.0);
  EXPECT_EQ(c.next_k, 210u);
  EXPECT_EQ(c.skipped, 10u);  // k = 200 … 209: taken by the dead process, never stored
  EXPECT_DOUBLE_EQ(c.epoch_s, 1000.0);
}

TEST(TimeAxis, OnWallTimeTheInterruptionIsOnTheAxisFromUtc) {
  TimeAxisInput in;
  in.last = PriorSession{"real", 77.0, 1'000'000.0, 598.0, 1'000'598.5};
  in.last_stored_s = 600.0;
  in.last_k = 300;
  in.interval_s = kInterval_s;
  in.clock = "real";
  in.clock_now_s = 12.0;  // this process's steady clock: unrelated to the last one's
  in.unix_now_s = 1'000'900.0;  // 15 min after run time 0 + 600 s: 300 s of outage
  const auto c = continue_time_axis(in);
  EXPECT_TRUE(c.exact);
  EXPECT_DOUBLE_EQ(c.t_now_s, 900.0);
  EXPECT_EQ(c.next_k, 450u);
  EXPECT_EQ(c.skipped, 149u);
  EXPECT_DOUBLE_EQ(c.epoch_s, 12.0 - 900.0);
}

TEST(TimeAxis, ARestartedRigWhoseTimeBeganAgainIsEstimatedFromTheHeartbeatAtItsScale) {
  TimeAxisInput in;
  in.last = prior("rig-scaled x60", 5000.0, 200.0, 10'000.0);
  in.last_stored_s = 201.0;
  in.last_k = 100;
  in.interval_s = kInterval_s;
  in.clock = "rig-scaled x60";
  in.clock_now_s = 30.0;           // the new rig started at 0: behind the old epoch
  in.unix_now_s = 10'000.5;        // half a wall second after the last heartbeat: 30 s at x60
  const auto c = continue_time_axis(in);
  EXPECT_FALSE(c.exact);
  EXPECT_DOUBLE_EQ(c.t_now_s, 230.0);
  EXPECT_EQ(c.next_k, 115u);
  EXPECT_NE(c.how.find("estimated"), std::string::npos) << c.how;
}

TEST(TimeAxis, NeverGoesBackBeforeAStoredRowAndNeverMeetsItsTimeAgain) {
  TimeAxisInput in;  // no session record (a run from before sessions existed)
  in.last_stored_s = 51.0;  // an event after the last chamber_log row at 50 s
  in.last_k = 25;
  in.interval_s = kInterval_s;
  in.clock = "rig-stepped";
  in.clock_now_s = 3.0;
  const auto c = continue_time_axis(in);
  EXPECT_DOUBLE_EQ(c.t_now_s, 51.0);
  EXPECT_EQ(c.next_k, 26u);  // 52 s > 51 s
  EXPECT_EQ(c.skipped, 0u);
}

TEST(TimeAxis, ClockRatesFollowTheClockNames) {
  EXPECT_EQ(clock_rate("real"), 1.0);
  EXPECT_EQ(clock_rate("rig-scaled x600"), 600.0);
  EXPECT_EQ(clock_rate("rig-stepped"), 0.0);
}

}  // namespace time_axis_test
}  // namespace ats::station
