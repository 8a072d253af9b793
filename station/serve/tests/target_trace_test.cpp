// The plan's target rebuilt sample by sample with the runner's rate-limited reference.
#include "ats/station/serve/target_trace.hpp"

#include <gtest/gtest.h>

namespace ats::station::serve {
namespace target_trace_test {

// Values are sums of exact binary fractions of the rates below: only rounding remains.
constexpr double kTolC = 1e-9;
constexpr double kMaxRate = 2.0;  // °C/min, the plan's limit (preconditioning and soaks)

thermal::Timeline timeline() {
  thermal::ProfileSpec p;
  p.start_temp_c = 20.0;
  thermal::SegmentSpec ramp{thermal::SegmentKind::ramp, 25.0, 1.0, 0, 0, 0, 0, "heat"};
  thermal::SegmentSpec hold{thermal::SegmentKind::hold, 0, 0, 60.0, 0, 0, 0, "hold"};
  thermal::SegmentSpec soak{thermal::SegmentKind::soak, 20.0, 0, 0, 0.05, 60, 600, "soak"};
  p.segments = {ramp, hold, soak};
  thermal::ThermalLimits lim;
  lim.max_rate_c_per_min = kMaxRate;
  auto tl = thermal::build_timeline(p, lim);
  EXPECT_TRUE(tl) << tl.error().message;
  return tl.value();
}

TEST(TargetTrace, StartsAtTheDeviceAndPreconditionsAtTheLimitRate) {
  TargetTrace t(timeline(), kMaxRate);
  EXPECT_FALSE(t.next(0, "preconditioning", 0, 0, std::nullopt).has_value());
  EXPECT_NEAR(*t.next(0, "preconditioning", 0, 0, 17.0), 17.0, kTolC);
  EXPECT_NEAR(*t.next(60, "preconditioning", 0, 0, 18.0), 19.0, kTolC);   // 2 °C/min for 1 min
  EXPECT_NEAR(*t.next(120, "preconditioning", 0, 0, 19.0), 20.0, kTolC);  // stops at start_temp_c
  EXPECT_NEAR(*t.next(180, "preconditioning", 0, 0, 19.5), 20.0, kTolC);
}

TEST(TargetTrace, RampsAtTheSegmentRateHoldsAndSoaksToTheTarget) {
  TargetTrace t(timeline(), kMaxRate);
  (void)t.next(0, "running", 0, 0, 20.0);
  EXPECT_NEAR(*t.next(60, "running", 0, 0, 20.5), 21.0, kTolC);    // ramp 1 °C/min
  EXPECT_NEAR(*t.next(300, "running", 0, 0, 24.0), 25.0, kTolC);   // reached, clamped at 25
  EXPECT_NEAR(*t.next(330, "running", 0, 1, 25.0), 25.0, kTolC);   // hold: stays
  EXPECT_NEAR(*t.next(360, "running", 0, 2, 25.0), 24.0, kTolC);   // soak to 20 at 2 °C/min
  EXPECT_NEAR(*t.next(600, "running", 0, 2, 22.0), 20.0, kTolC);
}

TEST(TargetTrace, APausedOrSuspendedRunDoesNotMoveTheTarget) {
  TargetTrace t(timeline(), kMaxRate);
  (void)t.next(0, "running", 0, 0, 20.0);
  EXPECT_NEAR(*t.next(60, "paused", 0, 0, 20.5), 20.0, kTolC);
  EXPECT_NEAR(*t.next(120, "suspended", 0, 0, 20.5), 20.0, kTolC);
  EXPECT_NEAR(*t.next(180, "running", 0, 0, 20.5), 21.0, kTolC);  // one more minute of ramp
}

}  // namespace target_trace_test
}  // namespace ats::station::serve
