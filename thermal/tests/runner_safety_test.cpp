// ProfileRunner safety behaviours (profile_runner.hpp): every write rate limited
// from what the controller holds, the exit hold, the safe-state stop sent as soon
// as a call gets through, the outage threshold honoured within one period, the
// controller's mode watched (panel Off → one restore → suspension), implausible
// readings — in process and over Modbus TCP against the project's server.
#include "modbus_test_support.hpp"
#include "logged_model.hpp"
#include "ramp_scenario.hpp"
#include "runner_rig.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/sim_control.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ats::thermal {
namespace runner_safety_test {

using ::ats::thermal::testing::LoggedModel;
using ::ats::thermal::testing::ramp_20_to_70;
using ::ats::thermal::testing::ramp_limits;

constexpr double kEpsC = 1e-9;  // rounding slack of exact arithmetic

using ::ats::thermal::testing::EventLog;
using ::ats::thermal::testing::ForwardingChamber;
using ::ats::thermal::testing::rig_params;

Timeline hold_timeline(double temp_c, double duration_s, const ThermalLimits& lim) {
  ProfileSpec p;
  p.start_temp_c = temp_c;
  SegmentSpec h;
  h.kind = SegmentKind::hold;
  h.duration_s = duration_s;
  p.segments = {h};
  return build_timeline(p, lim).value();
}

/// |Δ setpoint| ≤ rate · Δt between every two setpoints the controller held one after the other.
void expect_rate_limited(const std::vector<std::pair<double, double>>& w, double first_held_c, double rate_c_per_min) {
  double prev_t = 0.0, prev_c = first_held_c;
  for (const auto& [t, c] : w) {
    ASSERT_LE(std::abs(c - prev_c), rate_c_per_min * (t - prev_t) / 60.0 + kEpsC) << "at " << t << " s";
    prev_t = t;
    prev_c = c;
  }
}

TEST(RunnerSafety, TheFirstWriteOfARunIsRateLimitedFromTheSetpointTheControllerHolds) {
  // The issue: a +15 °C step from the controller's setpoint at the first write.
  LoggedModel model(rig_params());
  model.m.set_setpoint_c(35.0);  // left there by a previous test; the devices sit at +20 °C
  InProcessChamber chamber(model);
  SteppedClock clock(0.0, [&](double dt) { model.advance_s(dt); });
  const ThermalLimits lim = ramp_limits();
  RunnerConfig cfg;
  ProfileRunner runner(chamber, clock, build_timeline(ramp_20_to_70(), lim).value(), lim, cfg);
  for (int k = 0; k < 200; ++k) runner.step();
  ASSERT_FALSE(model.writes.empty());
  expect_rate_limited(model.writes, 35.0, lim.max_rate_c_per_min);
  EXPECT_GT(model.writes.front().second, 35.0 - lim.max_rate_c_per_min * cfg.control_period_s / 60.0 - kEpsC);
}

TEST(RunnerSafety, TheExitHoldRampsToItsTargetAtTheRateLimitAndStaysThere) {
  LoggedModel model(rig_params());
  InProcessChamber chamber(model);
  SteppedClock clock(0.0, [&](double dt) { model.advance_s(dt); });
  const ThermalLimits lim = ramp_limits();
  EventLog ev;
  ProfileRunner runner(chamber, clock, build_timeline(ramp_20_to_70(), lim).value(), lim, RunnerConfig{}, {}, ev.recorder());
  while (runner.state().time_s < 1800.0) runner.step();  // mid-ramp: the air leads the devices by ~13 °C
  const double device_c = runner.state().device_temp_c;
  ASSERT_GT(runner.state().air_setpoint_c - device_c, 5.0);
  runner.begin_exit_hold(device_c, "station stopping");
  EXPECT_EQ(runner.state().phase, RunPhase::exit_hold);
  int periods = 0;
  while (!runner.exit_hold_reached() && periods++ < 1000) runner.step();
  ASSERT_TRUE(runner.exit_hold_reached());
  EXPECT_NEAR(model.m.setpoint_c(), device_c, 1e-6);
  expect_rate_limited(model.writes, 20.0, lim.max_rate_c_per_min);
  ASSERT_NE(ev.first("exit_hold"), nullptr);
  ASSERT_NE(ev.first("exit_hold_reached"), nullptr);
  // It stays: more periods write the same target.
  for (int k = 0; k < 10; ++k) runner.step();
  EXPECT_NEAR(model.m.setpoint_c(), device_c, 1e-6);
}

/// The in-process chamber, with reads failing (timeouts costing `read_cost_s` of
/// clock time each) from `fail_from_s` until `fail_to_s`; every other call gets through.
class ReadsFail final : public ForwardingChamber {
 public:
  ReadsFail(InProcessChamber& inner, SteppedClock& clock, double from_s, double to_s, double read_cost_s = 0.0)
      : ForwardingChamber(inner), clock_(clock), from_s_(from_s), to_s_(to_s), cost_s_(read_cost_s) {}
  Result<ChamberReading> read() override {
    const double t = clock_.now_s();
    if (t >= from_s_ && t < to_s_) {
      if (cost_s_ > 0.0) clock_.wait_until_s(t + cost_s_);
      return retryable("read: Connection timed out");
    }
    return inner_.read();
  }
  Result<double> read_setpoint_c() override { return inner_.read_setpoint_c(); }

 private:
  SteppedClock& clock_;
  double from_s_, to_s_, cost_s_;
};

TEST(RunnerSafety, TheSafeHoldStopTimerRunsWhileReadsFailAndTheStopGoesOutAtItsTime) {
  ChamberModel model(rig_params());
  InProcessChamber inner(model);
  SteppedClock clock(0.0, [&](double dt) { model.advance_s(dt); });
  ReadsFail chamber(inner, clock, 1000.0, 1e9);  // reads never come back; writes do
  const ThermalLimits lim = ramp_limits();
  RunnerConfig cfg;
  cfg.safe.safe_hold_s = 300.0;
  cfg.safe.resume_when_clear = false;
  EventLog ev;
  ProfileRunner runner(chamber, clock, build_timeline(ramp_20_to_70(), lim).value(), lim, cfg, {}, ev.recorder());
  EXPECT_EQ(runner.run_until_done(4 * 3600.0), RunPhase::stopped);
  ASSERT_NE(ev.first("safe_state"), nullptr);
  ASSERT_NE(ev.first("stopped"), nullptr);
  EXPECT_NEAR(ev.first("stopped")->time_s - ev.first("safe_state")->time_s, cfg.safe.safe_hold_s, cfg.control_period_s);
  EXPECT_FALSE(model.running());
}

TEST(RunnerSafety, OutageToSafeIsHonouredWithinOneControlPeriodWhenTheFailingCallsTakeTime) {
  // Each failing read costs 3 s of timeouts: the outage is measured to the end of them.
  ChamberModel model(rig_params());
  InProcessChamber inner(model);
  SteppedClock clock(0.0, [&](double dt) { model.advance_s(dt); });
  constexpr double kOutageStartS = 1000.0;
  ReadsFail chamber(inner, clock, kOutageStartS, 1e9, 3.0);
  const ThermalLimits lim = ramp_limits();
  RunnerConfig cfg;
  cfg.max_outage_s = 10.0;
  EventLog ev;
  ProfileRunner runner(chamber, clock, build_timeline(ramp_20_to_70(), lim).value(), lim, cfg, {}, ev.recorder());
  runner.run_until_done(kOutageStartS + 120.0);
  ASSERT_NE(ev.first("safe_state"), nullptr);
  const double late_s = ev.first("safe_state")->time_s - kOutageStartS;
  EXPECT_GE(late_s, cfg.max_outage_s - cfg.control_period_s);
  EXPECT_LE(late_s, cfg.max_outage_s + cfg.control_period_s) << ev.first("safe_state")->message;
}

/// The Watlow F4T map over Modbus TCP on a FakeController; the runner's clock
/// advances the server's model.
struct ServedRun {
  explicit ServedRun(const ThermalLimits& lim, RunnerConfig cfg = {})
      : served(testing::Wire::tcp, testing::builtin_map("watlow-f4t")),
        clock(0.0, [this](double dt) { served.server->advance_sim_time_s(dt); }) {
    served.fake([](testing::FakeController& m) { m.air_c = 20.0; m.sp_c = 20.0; return 0; });
    chamber = make_modbus_chamber(served.client_endpoint, testing::builtin_map("watlow-f4t"), testing::test_link()).value();
    runner = std::make_unique<ProfileRunner>(*chamber, clock, hold_timeline(20.0, 7200.0, lim), lim, cfg,
                                             [this]() -> std::optional<double> {
                                               return served.fake([](testing::FakeController& m) { return m.product_temp_c(); }) ;
                                             },
                                             ev.recorder());
  }
  void run_until(double t_s) {
    while (clock.now_s() < t_s && runner->step()) {
    }
  }
  testing::ServedChamber served;
  SteppedClock clock;
  std::unique_ptr<Chamber> chamber;
  EventLog ev;
  std::unique_ptr<ProfileRunner> runner;
};

ThermalLimits served_limits() {  // FakeController: product = air − 1.5 °C; a wide device band
  ThermalLimits l;
  l.min_dut_temp_c = 0.0;
  l.max_dut_temp_c = 60.0;
  return l;
}

TEST(RunnerSafety, ALoopSwitchedOffAtThePanelIsNoticedAndRestoredOnceOverModbus) {
  ServedRun r(served_limits());
  r.run_until(300.0);
  ASSERT_EQ(r.runner->state().phase, RunPhase::running);
  r.served.server->set_panel(sim_control::kPanelOff);  // the operator switches the loop Off
  r.run_until(330.0);
  ASSERT_NE(r.ev.first("mode_lost"), nullptr);
  EXPECT_NE(r.ev.first("mode_lost")->message.find("62 (stop value)"), std::string::npos) << r.ev.first("mode_lost")->message;
  ASSERT_NE(r.ev.first("mode_restored"), nullptr);
  EXPECT_TRUE(r.served.fake([](testing::FakeController& m) { return m.run; }));
  EXPECT_EQ(r.runner->state().phase, RunPhase::running);
  EXPECT_GT(r.runner->state().loop_off_s, 0.0);  // the verdict will not pass over it
}

TEST(RunnerSafety, ALockedPanelOffSuspendsAfterOneRestoreAttemptAndResumesWhenTheLoopRunsAgain) {
  ServedRun r(served_limits());
  r.run_until(300.0);
  r.served.server->set_panel(sim_control::kPanelOffLocked);  // Off, remote mode writes ignored
  r.run_until(360.0);
  ASSERT_NE(r.ev.first("mode_lost"), nullptr);
  ASSERT_NE(r.ev.first("safe_state"), nullptr);
  EXPECT_NE(r.ev.first("safe_state")->message.find("after one restore attempt"), std::string::npos)
      << r.ev.first("safe_state")->message;
  EXPECT_EQ(r.runner->state().phase, RunPhase::safe_state);
  EXPECT_LE(r.ev.first("safe_state")->time_s - r.ev.first("mode_lost")->time_s, 2 * 5.0 + kEpsC);
  // The operator unlocks and switches it back on at the panel: the condition clears.
  r.served.server->set_panel(sim_control::kPanelNormal);
  r.served.fake([](testing::FakeController& m) { m.run = true; return 0; });
  r.run_until(420.0);
  EXPECT_EQ(r.runner->state().phase, RunPhase::running);
  EXPECT_EQ(r.ev.count("resumed"), 1);
}

TEST(RunnerSafety, AWordOrderChangeMidRunIsABadReadingThatSaysWhy) {
  ServedRun r(served_limits());
  r.run_until(300.0);
  r.served.server->set_word_order_swapped(true);  // someone changes the F4T's Modbus Word Order setting
  r.run_until(330.0);
  ASSERT_NE(r.ev.first("safe_state"), nullptr);
  EXPECT_NE(r.ev.first("safe_state")->message.find("word order"), std::string::npos) << r.ev.first("safe_state")->message;
}

TEST(RunnerSafety, TheSafeStateHoldNeverKeepsASetpointBeyondTheDeviceLimits) {
  // Demo limits: air up to +75 °C, devices to +72 °C; the cascade near the top of a ramp
  // to +70 °C asks for more than +75 °C and is clipped there. A link outage then → hold.
  LoggedModel model(rig_params());
  ChamberFaults faults;
  faults.outages = {{2800.0, 2900.0}};  // near the top of the ramp: the setpoint is clipped at +75 °C
  InProcessChamber chamber(model, faults);
  SteppedClock clock(0.0, [&](double dt) { model.advance_s(dt); });
  ThermalLimits lim;
  lim.max_air_temp_c = 75.0;
  lim.max_dut_temp_c = 72.0;
  lim.max_rate_c_per_min = 2.0;
  RunnerConfig cfg;
  cfg.safe.action = SafeAction::hold;
  cfg.safe.resume_when_clear = false;
  cfg.safe.safe_hold_s = 3600.0;
  ProfileRunner runner(chamber, clock, build_timeline(ramp_20_to_70(), lim).value(), lim, cfg);
  runner.run_until_done(2900.0 + 1200.0);
  ASSERT_EQ(runner.state().phase, RunPhase::safe_state);
  EXPECT_LE(model.m.setpoint_c(), lim.max_dut_temp_c + kEpsC);
  expect_rate_limited(model.writes, 20.0, lim.max_rate_c_per_min);
}

}  // namespace runner_safety_test
}  // namespace ats::thermal
