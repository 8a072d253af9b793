// ProfileRunner on the in-process chamber model with a stepped clock:
// ramp uniformity (cascade vs air following), dropped replies, outages,
// bad readings, safe state, preconditioning, ETA.
#include "ramp_scenario.hpp"
#include "runner_rig.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/soak_rate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ats::thermal {
namespace {

using ::ats::thermal::testing::kRateTolerance;
using ::ats::thermal::testing::kSettleS;
using ::ats::thermal::testing::kStrideS;
using ::ats::thermal::testing::kWindowS;
using ::ats::thermal::testing::outage_runner_config;
// Requirement: after the ramp the devices pass the target by at most this much (issue #13).
constexpr double kOvershootC = 0.3;

using ::ats::thermal::testing::EventLog;
using ::ats::thermal::testing::ForwardingChamber;
using ::ats::thermal::testing::rig_params;

/// Model + in-process chamber + stepped clock that advances the model.
struct SimRig : EventLog {
  explicit SimRig(ChamberFaults faults = {})
      : model(rig_params()), chamber(model, std::move(faults)), clock(0.0, [this](double dt_s) { model.advance_s(dt_s); }) {}
  ChamberModel model;
  InProcessChamber chamber;
  SteppedClock clock;
};

using ::ats::thermal::testing::ramp_20_to_70;
using ::ats::thermal::testing::ramp_limits;

/// The link silent from 1200 s to 1260 s (the ramp is under way; longer than max_outage_s).
ChamberFaults sixty_second_outage() {
  ChamberFaults faults;
  faults.outages = {{1200.0, 1260.0}};
  return faults;
}

struct RampRun {
  RunPhase final_phase = RunPhase::not_started;
  double ramp_start_s = -1.0, ramp_end_s = -1.0;
  double worst_error = 0.0;  ///< max over devices of max |rate/nominal − 1|
  std::size_t windows = 0;
  double overshoot_c = -INFINITY;  ///< max over devices of T − 70 °C after the ramp's end
  RunnerState final_state;
};

RampRun run_ramp(SimRig& rig, const RunnerConfig& cfg, DeviceTempFn device = {}) {
  const ThermalLimits lim = ramp_limits();
  auto tl = build_timeline(ramp_20_to_70(), lim);
  if (!tl) throw std::runtime_error(tl.error().message);
  ProfileRunner runner(rig.chamber, rig.clock, tl.value(), lim, cfg, std::move(device), rig.recorder());
  std::vector<std::vector<TimedTemp>> traces(static_cast<std::size_t>(rig.model.device_count()));
  RampRun out;
  const auto record = [&] {
    for (int i = 0; i < rig.model.device_count(); ++i)
      traces[static_cast<std::size_t>(i)].push_back({rig.clock.now_s(), rig.model.device_temp_c(i)});
  };
  record();
  while (runner.step() && rig.clock.now_s() < 8 * 3600.0) {
    record();
    const auto& st = runner.state();
    if (st.segment_index == 0 && out.ramp_start_s < 0) out.ramp_start_s = st.time_s;
    if (st.segment_index == 1 && out.ramp_end_s < 0) out.ramp_end_s = st.time_s;
  }
  out.final_phase = runner.state().phase;
  out.final_state = runner.state();
  if (out.ramp_end_s < 0) return out;  // the ramp never finished (e.g. stopped in safe state)
  for (const auto& trace : traces) {
    const auto u = rate_uniformity(trace, 1.0, out.ramp_start_s + kSettleS, out.ramp_end_s, kWindowS, kStrideS);
    if (!u) throw std::runtime_error("no rate window fits the ramp");
    out.worst_error = std::max(out.worst_error, u->max_error_fraction);
    out.windows = u->windows;
    for (const auto& p : trace)
      if (p.t_s >= out.ramp_end_s) out.overshoot_c = std::max(out.overshoot_c, p.temp_c - 70.0);
  }
  return out;
}

TEST(ProfileRunner, CascadeKeepsTheDeviceRateWithinThreePercentWhileAirFollowingDoesNot) {
  SimRig cascade_rig, air_rig;
  RunnerConfig cascade_cfg;  // default: cascade on the product (fixture) probe
  RunnerConfig air_cfg;
  air_cfg.control.mode = ControlMode::air_following;
  const RampRun cascade = run_ramp(cascade_rig, cascade_cfg);
  const RampRun air = run_ramp(air_rig, air_cfg);
  std::printf("[ figure ] 1 °C/min ramp +20→+70 °C, max device-rate error after 5 min: cascade %.2f %%, "
              "air following %.2f %% (%zu windows of 5 min); overshoot at the end %.2f °C\n",
              100 * cascade.worst_error, 100 * air.worst_error, cascade.windows, cascade.overshoot_c);
  EXPECT_EQ(cascade.final_phase, RunPhase::completed);
  EXPECT_EQ(air.final_phase, RunPhase::completed);
  EXPECT_GT(cascade.windows, 70u);  // ≈ (50 − 5 − 5) min / 30 s windows really evaluated
  EXPECT_LT(cascade.worst_error, kRateTolerance);
  EXPECT_LT(cascade.overshoot_c, kOvershootC);
  // Air following lags by the whole thermal chain: far outside the tolerance.
  EXPECT_GT(air.worst_error, 3 * kRateTolerance);
  EXPECT_EQ(cascade_rig.count("safe_state"), 0);
  EXPECT_EQ(cascade_rig.count("soak_stable"), 1);
  // At the ramp start the feed-forward asks for an ≈ 11 °C air lead at once: the rate limit clips it
  // (one warning; the rest of that clipping is summarised).
  ASSERT_NE(cascade_rig.first("limit_clip"), nullptr);
  EXPECT_NE(cascade_rig.first("limit_clip")->message.find("rate limit"), std::string::npos);
  EXPECT_LT(cascade_rig.first("limit_clip")->time_s, 60.0);
  EXPECT_GT(cascade.final_state.clipped_writes, 0u);
}

TEST(ProfileRunner, CompletesTheProfileWithOnePercentDroppedReplies) {
  ChamberFaults faults;
  faults.drop_probability = 0.01;
  SimRig rig(faults);
  RunnerConfig cfg;
  cfg.retries_per_call = 1;
  const RampRun run = run_ramp(rig, cfg);
  EXPECT_EQ(run.final_phase, RunPhase::completed);
  EXPECT_GT(rig.chamber.failed_calls(), 5u);  // drops really happened (≈ 1 % of ~2000 calls)
  EXPECT_EQ(rig.count("safe_state"), 0);
  EXPECT_LT(run.worst_error, kRateTolerance);  // a dropped write only holds the setpoint one period
}

TEST(ProfileRunner, AThirtySecondOutageReachesTheSafeStateSaysWhyAndResumes) {
  ChamberFaults faults;
  faults.outages = {{1200.0, 1230.0}};
  SimRig rig(faults);
  RunnerConfig cfg = outage_runner_config(true);
  const RampRun run = run_ramp(rig, cfg);
  ASSERT_EQ(rig.count("safe_state"), 1);
  const ThermalEvent* safe = rig.first("safe_state");
  EXPECT_NE(safe->message.find("chamber link lost"), std::string::npos) << safe->message;
  EXPECT_GE(safe->time_s, 1200.0 + cfg.max_outage_s - cfg.control_period_s);
  EXPECT_LT(safe->time_s, 1230.0);
  ASSERT_EQ(rig.count("resumed"), 1);
  EXPECT_GE(rig.first("resumed")->time_s, 1230.0);
  EXPECT_LT(rig.first("resumed")->time_s, 1230.0 + 2 * cfg.control_period_s);
  EXPECT_EQ(run.final_phase, RunPhase::completed);
  EXPECT_EQ(run.final_state.safe_entries, 1u);
}

TEST(ProfileRunner, WithoutResumeTheSafeStateGoesToTheSafeTemperatureThenStops) {
  SimRig rig(sixty_second_outage());
  RunnerConfig cfg = outage_runner_config(false);
  cfg.safe.action = SafeAction::go_to_safe_temp;
  cfg.safe.safe_temp_c = 25.0;
  cfg.safe.safe_hold_s = 900.0;
  const RampRun run = run_ramp(rig, cfg);
  EXPECT_EQ(run.final_phase, RunPhase::stopped);
  EXPECT_EQ(rig.count("resumed"), 0);
  ASSERT_EQ(rig.count("stopped"), 1);
  const double stop_t = rig.first("stopped")->time_s;
  EXPECT_NEAR(stop_t - rig.first("safe_state")->time_s, cfg.safe.safe_hold_s, cfg.control_period_s);
  EXPECT_FALSE(rig.model.running());
  // After the link came back the setpoint was driven towards 25 °C at the rate limit:
  // the last written setpoint is below where the ramp had been (~40 °C at 20 min).
  EXPECT_LT(run.final_state.air_setpoint_c, 40.0);
  EXPECT_GE(run.final_state.air_setpoint_c, cfg.safe.safe_temp_c);
}

TEST(ProfileRunner, ANaNDeviceReadingLeadsToTheSafeStateAndNeverToANaNSetpoint) {
  SimRig rig;
  const auto device = [&rig]() -> std::optional<double> {
    const double t = rig.clock.now_s();
    if (t >= 900.0 && t < 960.0) return std::nan("");
    if (t >= 2000.0 && t < 2010.0) return std::nullopt;  // scanner returned nothing
    return rig.model.product_temp_c();
  };
  RunnerConfig cfg;
  const RampRun run = run_ramp(rig, cfg, device);
  EXPECT_EQ(run.final_phase, RunPhase::completed);
  EXPECT_EQ(rig.count("safe_state"), 2);
  EXPECT_EQ(rig.count("resumed"), 2);
  const ThermalEvent* safe = rig.first("safe_state");
  EXPECT_NEAR(safe->time_s, 900.0, 0.0);  // at once: max_bad_reading_s = 0
  EXPECT_NE(safe->message.find("invalid"), std::string::npos);
  for (double sp : rig.chamber.written_setpoints_c()) ASSERT_TRUE(std::isfinite(sp));
}

TEST(ProfileRunner, PreconditionsToTheStartTemperatureBeforeTheFirstSegment) {
  SimRig rig;  // chamber at +20 °C
  ProfileSpec p;
  p.start_temp_c = 30.0;
  SegmentSpec h;
  h.kind = SegmentKind::hold;
  h.duration_s = 300.0;
  p.segments = {h};
  auto tl = build_timeline(p, ThermalLimits{});
  ASSERT_TRUE(tl);
  RunnerConfig cfg;
  double fixture_at_done_c = NAN;
  const EventFn rec = [&](const ThermalEvent& e) {
    rig.events.push_back(e);
    if (e.kind == "precondition_done") fixture_at_done_c = rig.model.true_fixture_temp_c();
  };
  ProfileRunner runner(rig.chamber, rig.clock, tl.value(), ThermalLimits{}, cfg, {}, rec);
  EXPECT_EQ(runner.run_until_done(6 * 3600.0), RunPhase::completed);
  const ThermalEvent* done = rig.first("precondition_done");
  ASSERT_NE(done, nullptr);
  const ThermalEvent* seg = rig.first("segment_start");
  ASSERT_NE(seg, nullptr);
  EXPECT_GE(seg->time_s, done->time_s);
  // 10 °C at the 3 °C/min default precondition rate: at least 200 s.
  EXPECT_GT(done->time_s, 10.0 / 3.0 * 60.0);
  // Done means the probe read within tolerance; the probe noise (0.02 °C rms) adds a little.
  EXPECT_NEAR(fixture_at_done_c, 30.0, cfg.start_tolerance_c + 0.1);
}

TEST(ProfileRunner, EtaTracksTheActualCompletionTime) {
  SimRig rig;
  const ThermalLimits lim = ramp_limits();
  TimelineOptions opt;  // the default estimate: measured on this chamber
  auto tl = build_timeline(ramp_20_to_70(), lim, opt);
  ASSERT_TRUE(tl);
  ProfileRunner runner(rig.chamber, rig.clock, tl.value(), lim, RunnerConfig{}, {}, rig.recorder());
  double eta_mid_ramp_s = NAN;
  while (runner.step()) {
    if (std::isnan(eta_mid_ramp_s) && runner.state().time_s >= 1500.0) eta_mid_ramp_s = runner.state().eta_s;
  }
  const double done_s = runner.state().time_s;
  EXPECT_EQ(runner.state().remaining_s, 0.0);
  // The soak's end depends on settling; the nominal estimate is allowed 15 % of the run.
  constexpr double kEtaToleranceFraction = 0.15;
  EXPECT_NEAR(eta_mid_ramp_s, done_s, kEtaToleranceFraction * done_s);
}

TEST(ProfileRunner, HoldActionKeepsTheLastSetpointUntilTheChamberIsStopped) {
  SimRig rig(sixty_second_outage());
  RunnerConfig cfg = outage_runner_config(false);
  cfg.safe.action = SafeAction::hold;
  cfg.safe.safe_hold_s = 600.0;
  const double before_outage_c = [&] {
    // Same rig, same seed: the setpoint just before the outage, from a clean run to 1195 s.
    SimRig probe;
    const ThermalLimits lim = ramp_limits();
    ProfileRunner r(probe.chamber, probe.clock, build_timeline(ramp_20_to_70(), lim).value(), lim, cfg);
    r.run_until_done(1195.0);
    return r.state().air_setpoint_c;
  }();
  const RampRun run = run_ramp(rig, cfg);
  EXPECT_EQ(run.final_phase, RunPhase::stopped);
  const auto& w = rig.chamber.written_setpoints_c();
  ASSERT_FALSE(w.empty());
  EXPECT_DOUBLE_EQ(w.back(), before_outage_c);  // every safe-state write repeated it
  EXPECT_FALSE(rig.model.running());
}

TEST(ProfileRunner, AChamberAlarmSendsItToTheSafeStateUntilItClears) {
  SimRig rig;
  const auto device = [&rig]() -> std::optional<double> {
    const double t = rig.clock.now_s();
    rig.model.set_alarm_bits(t >= 1000.0 && t < 1100.0 ? 0x4 : 0);  // fault injection by time
    return rig.model.product_temp_c();
  };
  const RampRun run = run_ramp(rig, RunnerConfig{}, device);
  EXPECT_EQ(run.final_phase, RunPhase::completed);
  ASSERT_EQ(rig.count("safe_state"), 1);
  EXPECT_NE(rig.first("safe_state")->message.find("alarm"), std::string::npos);
  EXPECT_GE(rig.first("resumed")->time_s, 1100.0);
}

/// Delegates to the in-process chamber but refuses setpoint writes after a time (fatal).
class FailingWrites final : public ForwardingChamber {
 public:
  FailingWrites(InProcessChamber& inner, const Clock& clock, double from_s)
      : ForwardingChamber(inner), clock_(clock), from_s_(from_s) {}
  Status write_setpoint_c(double sp) override {
    if (clock_.now_s() >= from_s_) return fatal("illegal data address 300");
    return inner_.write_setpoint_c(sp);
  }

 private:
  const Clock& clock_;
  double from_s_;
};

TEST(ProfileRunner, AFatalErrorGoesToTheSafeStateWithoutResumingAndStops) {
  SimRig rig;
  FailingWrites chamber(rig.chamber, rig.clock, 1000.0);
  const ThermalLimits lim = ramp_limits();
  RunnerConfig cfg;
  cfg.safe.resume_when_clear = true;  // fatal errors never resume anyway
  cfg.safe.safe_hold_s = 300.0;
  ProfileRunner runner(chamber, rig.clock, build_timeline(ramp_20_to_70(), lim).value(), lim, cfg, {},
                       rig.recorder());
  EXPECT_EQ(runner.run_until_done(4 * 3600.0), RunPhase::stopped);
  ASSERT_EQ(rig.count("safe_state"), 1);
  EXPECT_NE(rig.first("safe_state")->message.find("fatal chamber error: illegal data address 300"), std::string::npos);
  EXPECT_NE(rig.first("safe_state")->message.find("no automatic resume"), std::string::npos);
  EXPECT_EQ(rig.count("resumed"), 0);
  EXPECT_NEAR(rig.first("stopped")->time_s - rig.first("safe_state")->time_s, cfg.safe.safe_hold_s,
              cfg.control_period_s);
}

}  // namespace
}  // namespace ats::thermal
