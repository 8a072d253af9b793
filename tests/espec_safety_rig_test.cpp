// Chamber safety with an ESPEC chamber, over the real pty link to the rig's
// ESPEC simulator (station/rig sim_espec_server.hpp) and the same chamber
// model, clock and machinery as the Modbus chambers (SetpointGuard,
// check_chamber_at_connect, ChamberWatch, apply_setpoint_c): every setpoint
// the controller received rate limited and inside the air limits over random
// plans and faults; a STANDBY switched by someone else noticed and restored
// once; a controller that stops taking setpoints mid-run caught by the
// read-back of the very next write.
#include "../thermal/tests/logged_model.hpp"
#include "../thermal/tests/segments.hpp"
#include "ats/station/instruments/espec_chamber.hpp"
#include "ats/station/rig/sim_espec_server.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/espec_protocol.hpp"
#include "ats/thermal/modbus_server.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/register_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace espec_safety_rig_test {

using namespace ats;
using thermal::testing::LoggedModel;

// One decimal on the wire: what the controller holds is the request rounded to 0.1 °C.
constexpr double kWireStepC = 0.1 + 1e-9;

/// The rig's chamber on both faces: the Modbus server (model, stepped clock)
/// and the ESPEC simulator on a pty in `dir`; the station's ESPEC driver on it.
struct EspecRig {
  EspecRig(const test::TempDir& dir, double held_setpoint_c)
      : params(thermal::load_chamber_params(test::fixture("fixtures/rig/chamber.toml").string()).value()),
        protocol(thermal::load_espec_protocol(thermal::builtin_protocol_dir() + "/espec-p300.toml").value()),
        model(params) {
    model.m.set_setpoint_c(held_setpoint_c);
    thermal::ModbusServerConfig sc;
    sc.endpoint = thermal::ModbusEndpoint::tcp("127.0.0.1", 0, 1);
    server = std::make_unique<thermal::ChamberModbusServer>(
        model, thermal::load_register_map(thermal::builtin_register_map_dir() + "/watlow-f4t.toml").value(), sc);
    if (!server->start()) throw std::runtime_error("modbus server did not start");
    espec = std::make_unique<station::SimEspecServer>(*server, 1.0, protocol);
    if (!espec->start((dir / "chamber").string())) throw std::runtime_error("espec server did not start");
    thermal::LinkConfig lc;
    lc.response_timeout_ms = 50;  // a silent controller costs one timeout of wall time per call (the pty answers in < 1 ms)
    lc.retries = 0;
    lc.backoff_ms = 0;
    auto c = station::open_espec_chamber(espec->client_path(), {}, protocol, lc);
    if (!c) throw std::runtime_error(c.error().message);
    chamber = std::move(c).value();
    model.writes.clear();  // the connect probe's two writes (one step down and back) are not the run's
    clock = std::make_unique<thermal::SteppedClock>(0.0, [this](double dt) { server->advance_sim_time_s(dt); });
    model.clock = clock.get();
  }
  ~EspecRig() {
    espec->stop();
    server->stop();
  }
  template <class F>
  auto with_model(F&& f) { return server->with_model(f); }

  thermal::ChamberParams params;
  thermal::EspecProtocol protocol;
  LoggedModel model;
  std::unique_ptr<thermal::ChamberModbusServer> server;
  std::unique_ptr<station::SimEspecServer> espec;
  std::unique_ptr<station::EspecChamber> chamber;
  std::unique_ptr<thermal::SteppedClock> clock;
};

thermal::ThermalLimits limits() {
  thermal::ThermalLimits l;
  l.min_air_temp_c = -40.0;
  l.max_air_temp_c = 80.0;
  l.min_dut_temp_c = -35.0;
  l.max_dut_temp_c = 75.0;
  l.max_rate_c_per_min = 2.0;
  l.max_air_dut_diff_c = 15.0;
  return l;
}

thermal::ProfileSpec ramp_to(double start_c, double target_c, double rate_c_per_min, double hold_s) {
  thermal::ProfileSpec p;
  p.start_temp_c = start_c;
  p.segments = {thermal::testing::ramp(target_c, rate_c_per_min), thermal::testing::hold(hold_s)};
  return p;
}

struct EspecRun {
  EspecRun(EspecRig& rig, const thermal::ProfileSpec& p, const thermal::ThermalLimits& l, double period_s = 5.0) {
    thermal::RunnerConfig cfg;
    cfg.control_period_s = period_s;
    cfg.retries_per_call = 0;
    cfg.max_outage_s = 20.0;
    runner = std::make_unique<thermal::ProfileRunner>(
        *rig.chamber, *rig.clock, thermal::build_timeline(p, l).value(), l, cfg,
        [&rig] { return std::optional<double>(rig.with_model([](thermal::SimulatedController& m) { return m.product_temp_c(); })); },
        [this](const thermal::ThermalEvent& e) { events.push_back(e); });
  }
  const thermal::ThermalEvent* first(const std::string& kind) const {
    for (const auto& e : events)
      if (e.kind == kind) return &e;
    return nullptr;
  }
  void steps(int n) {
    for (int i = 0; i < n && runner->step(); ++i) {
    }
  }
  std::unique_ptr<thermal::ProfileRunner> runner;
  std::vector<thermal::ThermalEvent> events;
};

/// Every setpoint the model received: inside the air limits, and no faster than the rate limit
/// from the one before (the first from what the controller held before the run).
void expect_rate_limited_and_inside(const LoggedModel& model, double held_c, const thermal::ThermalLimits& l) {
  double t = 0.0, prev = held_c;
  for (const auto& [at_s, sp] : model.writes) {
    ASSERT_GE(sp, l.min_air_temp_c - 1e-9);
    ASSERT_LE(sp, l.max_air_temp_c + 1e-9);
    ASSERT_LE(std::abs(sp - prev), l.max_rate_c_per_min * (at_s - t) / 60.0 + kWireStepC)
        << sp << " at " << at_s << " s after " << prev << " at " << t << " s";
    t = at_s;
    prev = sp;
  }
}

TEST(EspecSafetyOnTheRig, EverySetpointIsRateLimitedAndInsideTheLimitsOverRandomPlansAndFaults) {
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kCases = 6;          // ~2 s over the pty: each fault kind occurs in several cases
  constexpr int kPeriodsPerCase = 90;
  std::size_t checked = 0, safe_entries = 0;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    test::TempDir dir("espec-safety");
    const double held_c = -20.0 + 70.0 * u(rng);  // whatever the last user left on the controller
    EspecRig rig(dir, held_c);
    thermal::ThermalLimits l = limits();
    l.max_rate_c_per_min = 0.5 + 3.5 * u(rng);
    l.max_air_dut_diff_c = 5.0 + 15.0 * u(rng);
    EspecRun run(rig, ramp_to(20.0, l.min_dut_temp_c + (l.max_dut_temp_c - l.min_dut_temp_c) * u(rng), l.max_rate_c_per_min, 300.0),
            l, 2.0 + 8.0 * u(rng));
    struct Fault { int from, to, kind; };
    std::vector<Fault> faults;
    for (int f = 0; f < 3; ++f) {
      const int from = static_cast<int>(kPeriodsPerCase * 0.8 * u(rng));
      faults.push_back({from, from + 2 + static_cast<int>(15 * u(rng)), static_cast<int>(3 * u(rng))});
    }
    for (int k = 0; k < kPeriodsPerCase && !run.runner->done(); ++k) {
      for (const auto& f : faults) {
        const bool on = k == f.from, off = k == f.to;
        if (!on && !off) continue;
        switch (f.kind) {
          case 0: rig.espec->set_silent(on); break;  // the cable pulled
          case 1:
            if (on) rig.with_model([](thermal::SimulatedController& m) { m.set_running(false); return 0; });  // STANDBY at the panel
            break;
          default: rig.with_model([on](thermal::SimulatedController& m) { m.set_alarm_bits(on ? 0x1 : 0); return 0; }); break;
        }
      }
      run.runner->step();
    }
    safe_entries += run.runner->state().safe_entries;
    expect_rate_limited_and_inside(rig.model, held_c, l);
    checked += rig.model.writes.size();
  }
  std::printf("[ figure ] %zu ESPEC setpoints checked over %d random plans with faults (%zu safe states)\n", checked,
              kCases, safe_entries);
  EXPECT_GT(checked, static_cast<std::size_t>(kCases) * 20);
}

TEST(EspecSafetyOnTheRig, AStandbySwitchedBySomeoneElseIsNoticedAndRestoredOnce) {
  test::TempDir dir("espec-safety");
  EspecRig rig(dir, 20.0);
  EspecRun run(rig, ramp_to(20.0, 30.0, 1.0, 600.0), limits());
  run.steps(60);
  ASSERT_EQ(run.runner->state().phase, thermal::RunPhase::running);
  rig.with_model([](thermal::SimulatedController& m) { m.set_running(false); return 0; });  // STANDBY at the panel
  run.steps(3);
  const auto* lost = run.first("mode_lost");
  ASSERT_NE(lost, nullptr);
  EXPECT_NE(lost->message.find("STANDBY"), std::string::npos) << lost->message;
  ASSERT_NE(run.first("mode_restored"), nullptr);
  EXPECT_TRUE(rig.with_model([](thermal::SimulatedController& m) { return m.running(); })) << "MODE, CONSTANT sent once";
  EXPECT_EQ(run.runner->state().phase, thermal::RunPhase::running);
  EXPECT_GT(run.runner->state().loop_off_s, 0.0);  // the verdict will not pass over it
}

TEST(EspecSafetyOnTheRig, AControllerThatStopsTakingSetpointsIsCaughtByTheNextReadBack) {
  test::TempDir dir("espec-safety");
  EspecRig rig(dir, 20.0);
  EspecRun run(rig, ramp_to(20.0, 40.0, 2.0, 60.0), limits());
  run.steps(40);
  ASSERT_EQ(run.runner->state().phase, thermal::RunPhase::running);
  const std::size_t before = rig.model.writes.size();
  rig.espec->set_ignore_setpoints(true);  // answers OK, keeps its setpoint (local operation)
  run.steps(5);
  EXPECT_EQ(rig.model.writes.size(), before);
  std::string why;
  for (const auto& e : run.events)
    if (e.message.find("holds") != std::string::npos || e.message.find("read back") != std::string::npos) why += e.message + "\n";
  EXPECT_FALSE(why.empty()) << "no event names the read-back mismatch";
  EXPECT_NE(run.runner->state().phase, thermal::RunPhase::running) << why;
  expect_rate_limited_and_inside(rig.model, 20.0, limits());
}

}  // namespace espec_safety_rig_test
