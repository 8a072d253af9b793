// thermal_over_modbus_test.cpp — the thermal "must show" items over the real
// protocol: the station's ProfileRunner drives the real ModbusChamber driver
// against ChamberModbusServer serving the ChamberModel physics, in stepped
// time. The runner's SteppedClock advances the simulator through the
// sim-control block (holding 9000..) over a second Modbus link, so the only
// C++ calls into the server are test setup (faults, the seed) and
// observation of the noise-free physics for the figures.
//
// The device temperature the cascade controls comes from the rig's
// instruments, not from the chamber's Modbus registers (the Watlow F4T map
// has no product input): a DeviceTempFn reading the model's fixture probe
// (noise 0.02 °C rms) — what the in-process tests use through the chamber's
// product input.
#include "../thermal/tests/modbus_test_support.hpp"
#include "../thermal/tests/ramp_scenario.hpp"
#include "../thermal/tests/runner_rig.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/modbus_pty_pair.hpp"
#include "ats/thermal/modbus_server.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/register_map.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"
#include "ats/thermal/soak_rate.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

namespace ats::thermal {
namespace {

// Figure of merit and requirement as in thermal/tests/profile_runner_test.cpp (ramp_scenario.hpp).
using ::ats::thermal::testing::kRateTolerance;
using ::ats::thermal::testing::kSettleS;
using ::ats::thermal::testing::kStrideS;
using ::ats::thermal::testing::kWindowS;
using ::ats::thermal::testing::outage_runner_config;
// Response timeouts (wall ms). The simulator answers in well under a millisecond.
// Fault cases: every dropped reply / silent period costs one timeout of wall
// time, so it is short; a spurious one on a loaded machine is only one more
// retryable failure there.
constexpr int kFaultTimeoutMs = 50;
// Fault-free cases assert that no link error happened: a generous timeout that
// only a stalled machine would reach (it costs nothing when replies come).
constexpr int kFaultFreeTimeoutMs = 1000;
// Control block: never retried (a retried advance whose first reply was only
// late would advance time twice), so its timeout is generous too.
constexpr int kControlTimeoutMs = 2000;
// Give up on a run that has not finished after this much simulated time.
constexpr double kMaxSimS = 8 * 3600.0;

using ::ats::thermal::testing::builtin_map;
using ::ats::thermal::testing::EventLog;
using ::ats::thermal::testing::rig_params;
using ::ats::thermal::testing::Wire;

LinkConfig link_config(int response_timeout_ms, int retries) {
  LinkConfig c;
  c.response_timeout_ms = response_timeout_ms;
  c.byte_timeout_ms = 200;  // only waited once a reply has begun: never in these runs unless the machine stalls
  c.retries = retries;
  c.backoff_ms = 0;
  return c;
}

/// ChamberModel behind a started ChamberModbusServer; the station side: a
/// ModbusChamber driver, a control-block ModbusLink and a SteppedClock whose
/// advance writes sim_control::kAdvanceMs over that link.
struct ModbusRig : EventLog {
  ModbusRig(Wire wire, const RegisterMap& map, const LinkConfig& link, std::uint64_t fault_seed = 1)
      : model(rig_params()) {
    ModbusServerConfig cfg;
    cfg.fault_seed = fault_seed;
    if (wire == Wire::tcp) {
      cfg.endpoint = ModbusEndpoint::tcp("127.0.0.1", 0, map.default_unit_id);
    } else {
      const Status st = pty.open(dir.path().string());
      if (!st) throw std::runtime_error(st.error().message);
      cfg.endpoint = ModbusEndpoint::rtu(pty.a_path(), 19200, map.default_unit_id);
    }
    server = std::make_unique<ChamberModbusServer>(model, map, cfg);
    const Status st = server->start();
    if (!st) throw std::runtime_error(st.error().message);
    ModbusEndpoint client = server->endpoint();
    if (wire == Wire::rtu) client.device = pty.b_path();
    chamber = make_modbus_chamber(client, map, link).value();
    control = std::make_unique<ModbusLink>(client, link_config(kControlTimeoutMs, 0));
    const Status cst = control->connect();
    if (!cst) throw std::runtime_error(cst.error().message);
    clock.set_on_advance([this](double dt_s) { advance_over_modbus(dt_s); });
  }
  ~ModbusRig() { server->stop(); }

  /// The clock's advance: one FC16 write of dt in ms to the control block,
  /// then the test's hook (e.g. starting an outage at a given time).
  void advance_over_modbus(double dt_s) {
    std::uint16_t w[2];
    split_u32(static_cast<std::uint32_t>(std::llround(dt_s * 1000.0)), WordOrder::big, w);
    const Status st = control->write_registers(sim_control::kAdvanceMs, 2, w, "advance_ms");
    if (!st) throw std::runtime_error("advancing simulated time failed: " + st.error().message);
    if (after_advance) after_advance(clock.now_s());
  }

  /// The rig's fixture probe (an instrument, not the chamber link).
  DeviceTempFn fixture_probe() {
    return [this]() -> std::optional<double> {
      return server->with_model([](SimulatedController& m) { return m.product_temp_c(); });
    };
  }
  bool any_fatal_event() const {
    return std::any_of(events.begin(), events.end(),
                       [](const auto& e) { return e.message.find("fatal") != std::string::npos; });
  }
  const ModbusChamber& driver() const { return static_cast<const ModbusChamber&>(*chamber); }

  ChamberModel model;
  test::TempDir dir{"ats-e2e-modbus"};
  PtyPair pty;
  std::unique_ptr<ChamberModbusServer> server;
  std::unique_ptr<Chamber> chamber;
  std::unique_ptr<ModbusLink> control;
  SteppedClock clock{0.0};
  std::function<void(double now_s)> after_advance;
};

using ::ats::thermal::testing::ramp_20_to_70;
using ::ats::thermal::testing::ramp_limits;

struct RampRun {
  RunPhase final_phase = RunPhase::not_started;
  double ramp_start_s = -1.0, ramp_end_s = -1.0;
  double worst_error = 0.0;  ///< max over devices of max |rate/nominal − 1|
  std::size_t windows = 0;
  RunnerState final_state;
};

RampRun run_ramp(ModbusRig& rig, const RunnerConfig& cfg) {
  const ThermalLimits lim = ramp_limits();
  auto tl = build_timeline(ramp_20_to_70(), lim);
  if (!tl) throw std::runtime_error(tl.error().message);
  ProfileRunner runner(*rig.chamber, rig.clock, tl.value(), lim, cfg, rig.fixture_probe(), rig.recorder());
  const int n = rig.model.device_count();
  std::vector<std::vector<TimedTemp>> traces(static_cast<std::size_t>(n));
  const auto record = [&] {
    rig.server->with_model([&](SimulatedController& m) {
      for (int i = 0; i < n; ++i) traces[static_cast<std::size_t>(i)].push_back({rig.clock.now_s(), m.device_temp_c(i)});
    });
  };
  RampRun out;
  record();
  while (runner.step() && rig.clock.now_s() < kMaxSimS) {
    record();
    const auto& st = runner.state();
    if (st.segment_index == 0 && out.ramp_start_s < 0) out.ramp_start_s = st.time_s;
    if (st.segment_index == 1 && out.ramp_end_s < 0) out.ramp_end_s = st.time_s;
  }
  out.final_phase = runner.state().phase;
  out.final_state = runner.state();
  if (out.ramp_end_s < 0) return out;  // the ramp never finished
  for (const auto& trace : traces) {
    const auto u = rate_uniformity(trace, 1.0, out.ramp_start_s + kSettleS, out.ramp_end_s, kWindowS, kStrideS);
    if (!u) throw std::runtime_error("no rate window fits the ramp");
    out.worst_error = std::max(out.worst_error, u->max_error_fraction);
    out.windows = u->windows;
  }
  return out;
}

TEST(ThermalOverModbus, CascadeOverTcpKeepsTheDeviceRateWithinThreePercentAndAirFollowingIsWorse) {
  // GIVEN the Watlow F4T map served over loopback TCP with the rig's chamber physics
  const RegisterMap map = builtin_map("watlow-f4t");
  ModbusRig cascade_rig(Wire::tcp, map, link_config(kFaultFreeTimeoutMs, 1));
  ModbusRig air_rig(Wire::tcp, map, link_config(kFaultFreeTimeoutMs, 1));
  RunnerConfig cascade_cfg;  // default: cascade on the device (fixture-probe) temperature
  RunnerConfig air_cfg;
  air_cfg.control.mode = ControlMode::air_following;

  // WHEN a 1 °C/min ramp +20 → +70 °C runs in each mode
  const RampRun cascade = run_ramp(cascade_rig, cascade_cfg);
  const RampRun air = run_ramp(air_rig, air_cfg);

  std::cout << "[ figure ] over Modbus TCP (watlow-f4t): 1 °C/min ramp +20→+70 °C, max device-rate error after "
               "5 min: cascade "
            << 100 * cascade.worst_error << " %, air following " << 100 * air.worst_error << " % ("
            << cascade.windows << " windows of 5 min; " << cascade_rig.driver().link_stats().transactions
            << " driver transactions)\n";
  RecordProperty("cascade_rate_error_percent", std::to_string(100 * cascade.worst_error));
  RecordProperty("air_following_rate_error_percent", std::to_string(100 * air.worst_error));

  // THEN both complete; cascade holds the rate within 3 % after the first 10 min, air following is worse
  EXPECT_EQ(cascade.final_phase, RunPhase::completed);
  EXPECT_EQ(air.final_phase, RunPhase::completed);
  EXPECT_GT(cascade.windows, 70u);  // ≈ (50 − 5 − 5) min / 30 s windows really evaluated
  EXPECT_LT(cascade.worst_error, kRateTolerance);
  EXPECT_GT(air.worst_error, cascade.worst_error);
  // Air following lags by the whole thermal chain: far outside the tolerance (as in process).
  EXPECT_GT(air.worst_error, 3 * kRateTolerance);
  EXPECT_EQ(cascade_rig.count("safe_state"), 0);
  EXPECT_EQ(cascade_rig.count("link_error"), 0);
  // The simulator really moved through the control block: an hour of simulated time at least.
  EXPECT_NEAR(cascade_rig.server->sim_time_s(), cascade_rig.clock.now_s(), cascade_rig.model.params().step_s);
  EXPECT_GT(cascade_rig.server->sim_time_s(), 3600.0);
  // The last setpoint the runner wrote is what the server holds (float32: 1e-4 °C).
  const double server_sp_c = cascade_rig.server->with_model([](SimulatedController& m) { return m.setpoint_c(); });
  EXPECT_NEAR(server_sp_c, cascade.final_state.air_setpoint_c, 1e-4);
}

TEST(ThermalOverModbus, TheProfileCompletesWithOnePercentOfRepliesDroppedAtTheServer) {
  // GIVEN the F4T map over TCP, 1 % of replies dropped by the server's seeded RNG, and no
  // retries inside the driver: every drop reaches the runner, whose policy is one retry per call
  const RegisterMap map = builtin_map("watlow-f4t");
  ModbusRig rig(Wire::tcp, map, link_config(kFaultTimeoutMs, 0), /*fault_seed=*/20261213);
  rig.server->set_drop_reply_percent(1.0);
  RunnerConfig cfg;
  cfg.retries_per_call = 1;

  // WHEN the ramp profile runs
  const RampRun run = run_ramp(rig, cfg);

  // THEN it completes without safe state or fatal event, and drops really happened
  const ServerStats stats = rig.server->stats();
  std::cout << "[ figure ] 1 % drops: " << stats.dropped << " replies dropped of " << stats.requests
            << " requests; runner failed calls " << run.final_state.failed_calls << ", rate error "
            << 100 * run.worst_error << " %\n";
  EXPECT_EQ(run.final_phase, RunPhase::completed);
  EXPECT_TRUE(rig.first("completed") != nullptr);
  EXPECT_EQ(rig.count("safe_state"), 0);
  EXPECT_FALSE(rig.any_fatal_event());
  // ≈ 1 % of several thousand requests; 10 proves the fault was active, far below the expectation.
  EXPECT_GT(stats.dropped, 10);
  EXPECT_GE(run.final_state.failed_calls, static_cast<std::uint64_t>(stats.dropped) / 2);
  EXPECT_LT(run.worst_error, kRateTolerance);  // a lost period only holds the setpoint for one period
}

constexpr double kOutageStartS = 1200.0;
constexpr double kOutageS = 30.0;

/// Start a kOutageS outage of simulated time when the clock reaches kOutageStartS, by writing
/// sim_control::kSilentUntilSimMs over the control link (as a rig operator's tool would).
void schedule_outage(ModbusRig& rig) {
  rig.after_advance = [&rig, armed = true](double now_s) mutable {
    if (!armed || now_s < kOutageStartS) return;
    armed = false;
    std::uint16_t w[2];
    split_u32(static_cast<std::uint32_t>(std::llround((now_s + kOutageS) * 1000.0)), WordOrder::big, w);
    const Status st = rig.control->write_registers(sim_control::kSilentUntilSimMs, 2, w, "silent_until_sim_ms");
    if (!st) throw std::runtime_error("starting the outage failed: " + st.error().message);
  };
}

TEST(ThermalOverModbus, AThirtySecondOutageReachesTheSafeStateSaysWhyAndResumes) {
  // GIVEN the F4T map over TCP; at t = 1200 s the controller stops answering for 30 s of simulated time
  const RegisterMap map = builtin_map("watlow-f4t");
  ModbusRig rig(Wire::tcp, map, link_config(kFaultTimeoutMs, 0));
  schedule_outage(rig);
  RunnerConfig cfg = outage_runner_config(true);

  // WHEN the ramp profile runs
  const RampRun run = run_ramp(rig, cfg);

  // THEN the runner enters the safe state during the outage, says the link was lost, resumes, completes
  EXPECT_GT(rig.server->stats().ignored_silent, 0);
  ASSERT_EQ(rig.count("safe_state"), 1);
  const ThermalEvent* safe = rig.first("safe_state");
  std::cout << "[ event ] " << safe->time_s << " s: " << safe->message << "\n";
  EXPECT_NE(safe->message.find("chamber link lost"), std::string::npos) << safe->message;
  EXPECT_GE(safe->time_s, kOutageStartS + cfg.max_outage_s - cfg.control_period_s);
  EXPECT_LT(safe->time_s, kOutageStartS + kOutageS);
  ASSERT_EQ(rig.count("resumed"), 1);
  EXPECT_GE(rig.first("resumed")->time_s, kOutageStartS + kOutageS);
  EXPECT_LT(rig.first("resumed")->time_s, kOutageStartS + kOutageS + 2 * cfg.control_period_s);
  EXPECT_EQ(run.final_phase, RunPhase::completed);
  EXPECT_EQ(run.final_state.safe_entries, 1u);
  EXPECT_FALSE(rig.any_fatal_event());
}

TEST(ThermalOverModbus, WithoutResumeTheOutageEndsWithTheChamberStoppedOverModbus) {
  // GIVEN the same outage, but the safe state goes to +25 °C and does not resume
  const RegisterMap map = builtin_map("watlow-f4t");
  ModbusRig rig(Wire::tcp, map, link_config(kFaultTimeoutMs, 0));
  schedule_outage(rig);
  RunnerConfig cfg = outage_runner_config(false);
  cfg.safe.action = SafeAction::go_to_safe_temp;
  cfg.safe.safe_temp_c = 25.0;
  cfg.safe.safe_hold_s = 900.0;

  // WHEN the ramp profile runs
  const RampRun run = run_ramp(rig, cfg);

  // THEN after safe_hold_s the runner stops the chamber: the server's model is not running
  EXPECT_EQ(run.final_phase, RunPhase::stopped);
  EXPECT_EQ(rig.count("resumed"), 0);
  ASSERT_EQ(rig.count("stopped"), 1);
  ASSERT_NE(rig.first("safe_state"), nullptr);
  EXPECT_NEAR(rig.first("stopped")->time_s - rig.first("safe_state")->time_s, cfg.safe.safe_hold_s,
              cfg.control_period_s);
  EXPECT_FALSE(rig.server->with_model([](SimulatedController& m) { return m.running(); }));
  // After the link came back the setpoint was driven towards 25 °C (the ramp had been near 40 °C).
  EXPECT_LT(run.final_state.air_setpoint_c, 40.0);
  EXPECT_GE(run.final_state.air_setpoint_c, cfg.safe.safe_temp_c);
}

TEST(ThermalOverModbus, AShortProfileOverRtuOnAPtyCompletesWithTheRunnersSetpointsAtTheServer) {
  // GIVEN the F4T map over Modbus RTU at 19200 8N1 on a socat pty pair
  const RegisterMap map = builtin_map("watlow-f4t");
  ModbusRig rig(Wire::rtu, map, link_config(kFaultFreeTimeoutMs, 1));
  ProfileSpec p;
  p.start_temp_c = 20.0;  // the rig starts at +20 °C: no preconditioning
  p.segments = {testing::hold(120.0), testing::ramp(23.0, 1.0)};
  const ThermalLimits lim;
  auto tl = build_timeline(p, lim);
  ASSERT_TRUE(tl) << tl.error().message;
  RunnerConfig cfg;
  ProfileRunner runner(*rig.chamber, rig.clock, tl.value(), lim, cfg, rig.fixture_probe(), rig.recorder());

  // WHEN it runs; after every period the server's setpoint is compared with what the runner wrote
  // (float32 on the wire: 1e-4 °C is far above its rounding at these magnitudes, far below a step)
  constexpr double kSetpointTolC = 1e-4;
  double worst_sp_diff_c = 0.0;
  int compared = 0;
  while (runner.step() && rig.clock.now_s() < kMaxSimS) {
    const double written_c = runner.state().air_setpoint_c;
    if (!std::isfinite(written_c)) continue;
    const double at_server_c = rig.server->with_model([](SimulatedController& m) { return m.setpoint_c(); });
    worst_sp_diff_c = std::max(worst_sp_diff_c, std::abs(at_server_c - written_c));
    ++compared;
  }

  // THEN it completes, every setpoint arrived, and the chamber was started with the F4T's run value
  std::cout << "[ figure ] RTU 19200 on a pty: " << runner.state().writes << " setpoint writes, "
            << rig.driver().link_stats().transactions << " transactions, worst setpoint difference at server "
            << worst_sp_diff_c << " °C\n";
  EXPECT_EQ(runner.state().phase, RunPhase::completed);
  EXPECT_EQ(rig.count("safe_state"), 0);
  EXPECT_GT(compared, 50);  // ≈ (120 s + 180 s) / 5 s periods
  EXPECT_LT(worst_sp_diff_c, kSetpointTolC);
  EXPECT_GT(runner.state().writes, 50u);
  EXPECT_TRUE(rig.server->with_model([](SimulatedController& m) { return m.running(); }));
  // The ramp segment ends when its reference reaches the +23 °C target.
  EXPECT_NEAR(runner.state().reference_c, 23.0, 1e-6);
  EXPECT_EQ(rig.server->stats().exceptions, 0);
}

}  // namespace
}  // namespace ats::thermal
