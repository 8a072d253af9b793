// Chamber safety on the project's own Modbus server (the rig's chamber
// simulator) with its fault modes: every setpoint rate limited over random
// plans and fault sequences (drops, outages, panel Off / locked, alarms, word
// order changed mid-run, stops); and `ats run` against the in-process rig:
// a word-order mismatch refused at connect, SIGTERM leaving a safe hold, an
// honest chamber_log while the link is down.
#include "../thermal/tests/logged_model.hpp"
#include "ats/db/database.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/test/child.hpp"
#include "ats/test/json_lines.hpp"
#include "ats/test/files.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/modbus_server.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <cmath>
#include <random>
#include <regex>
#include <thread>

namespace chamber_safety_rig_test {

namespace fs = std::filesystem;
using namespace ats;

using thermal::testing::LoggedModel;

constexpr double kEpsC = 1e-4;  // float32 on the wire at these magnitudes

thermal::RegisterMap map_named(const std::string& name) {
  return thermal::load_register_map(thermal::builtin_register_map_dir() + "/" + name + ".toml").value();
}

TEST(ChamberSafetyOnTheRig, EverySetpointIsRateLimitedAndInsideTheAirLimitsOverRandomPlansAndFaults) {
  const auto params = thermal::load_chamber_params(test::fixture("fixtures/rig/chamber.toml").string()).value();
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kCases = 24;  // ~5 s: enough cases that stops (> 5) and safe states (> 5) really occur
  constexpr int kPeriodsPerCase = 160;
  std::size_t checked = 0, exits = 0, safe_entries = 0;
  for (int c = 0; c < kCases; ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    LoggedModel model(params);
    model.m.set_setpoint_c(-30.0 + 90.0 * u(rng));  // whatever the last test left on the controller
    const double held_c = model.m.setpoint_c();
    const thermal::RegisterMap map = map_named(u(rng) < 0.5 ? "watlow-f4t" : "watlow-f4");
    thermal::ModbusServerConfig sc;
    sc.endpoint = thermal::ModbusEndpoint::tcp("127.0.0.1", 0, 1);
    sc.fault_seed = 1000 + static_cast<std::uint64_t>(c);
    thermal::ChamberModbusServer server(model, map, sc);
    ASSERT_TRUE(server.start());
    thermal::LinkConfig lc;
    lc.response_timeout_ms = 20;  // every dropped reply costs one timeout of wall time (localhost answers in < 1 ms;
    lc.retries = 0;               // a late reply is one more dropped reply, which the property must survive too)
    lc.backoff_ms = 0;
    // Connecting is not what this test is about: a connect check that met a late reply is tried again.
    auto chamber = thermal::make_modbus_chamber(server.endpoint(), map, lc);
    for (int attempt = 0; attempt < 5 && !chamber && chamber.error().kind == thermal::OutcomeKind::retryable; ++attempt)
      chamber = thermal::make_modbus_chamber(server.endpoint(), map, lc);
    ASSERT_TRUE(chamber) << chamber.error().message;
    thermal::SteppedClock clock(0.0, [&](double dt) { server.advance_sim_time_s(dt); });
    model.clock = &clock;

    thermal::ThermalLimits l;
    l.min_air_temp_c = -45.0 + 10.0 * u(rng);
    l.max_air_temp_c = 60.0 + 30.0 * u(rng);
    l.min_dut_temp_c = l.min_air_temp_c + 3.0;
    l.max_dut_temp_c = l.max_air_temp_c - 3.0;
    l.max_rate_c_per_min = 0.5 + 4.5 * u(rng);
    l.max_air_dut_diff_c = 5.0 + 15.0 * u(rng);
    thermal::ProfileSpec p;
    p.start_temp_c = std::clamp(20.0 + 20.0 * (u(rng) - 0.5), l.min_dut_temp_c, l.max_dut_temp_c);
    for (int i = 0; i < 4; ++i) {
      thermal::SegmentSpec s;
      const double k = u(rng);
      s.kind = k < 0.5 ? thermal::SegmentKind::ramp : (k < 0.75 ? thermal::SegmentKind::hold : thermal::SegmentKind::soak);
      s.target_c = l.min_dut_temp_c + (l.max_dut_temp_c - l.min_dut_temp_c) * u(rng);
      s.rate_c_per_min = l.max_rate_c_per_min * (0.1 + 0.9 * u(rng));
      s.duration_s = 400.0 * u(rng);
      s.stable_rate_c_per_min = 0.05;
      s.stable_for_s = 120.0;
      s.max_duration_s = 600.0;
      p.segments.push_back(s);
    }
    thermal::RunnerConfig cfg;
    cfg.control_period_s = 2.0 + 8.0 * u(rng);
    cfg.control.mode = u(rng) < 0.75 ? thermal::ControlMode::cascade : thermal::ControlMode::air_following;
    cfg.max_outage_s = 5.0 + 30.0 * u(rng);
    cfg.safe.action = u(rng) < 0.5 ? thermal::SafeAction::hold : thermal::SafeAction::go_to_safe_temp;
    cfg.safe.safe_temp_c = std::clamp(20.0, l.min_dut_temp_c, l.max_dut_temp_c);
    cfg.safe.safe_hold_s = 200.0 + 800.0 * u(rng);
    cfg.safe.resume_when_clear = u(rng) < 0.7;
    cfg.retries_per_call = 0;  // a failed call is a fault of the sequence, not retried (keeps the test short)
    thermal::ProfileRunner runner(*chamber.value(), clock, thermal::build_timeline(p, l).value(), l, cfg, [&] {
      return std::optional<double>(server.with_model([](thermal::SimulatedController& m) { return m.product_temp_c(); }));
    });
    // A fault sequence: at random periods, one of: replies dropped, an outage, the panel Off or
    // locked, an alarm, the word order changed; each lifted a while later; a stop at the end.
    struct Fault { int from, to, kind; };
    std::vector<Fault> faults;
    for (int f = 0; f < 3; ++f) {
      const int from = static_cast<int>(kPeriodsPerCase * 0.8 * u(rng));
      faults.push_back({from, from + 2 + static_cast<int>(20 * u(rng)), static_cast<int>(6 * u(rng))});
    }
    const int exit_at = u(rng) < 0.6 ? static_cast<int>(kPeriodsPerCase * (0.4 + 0.5 * u(rng))) : -1;
    for (int k = 0; k < kPeriodsPerCase && !runner.done(); ++k) {
      for (const auto& f : faults) {
        const bool on = k == f.from, off = k == f.to;
        if (!on && !off) continue;
        switch (f.kind) {
          case 0: server.set_drop_reply_percent(on ? 30.0 : 0.0); break;
          case 1: server.silence_until_sim_s(on ? server.sim_time_s() + 60.0 * u(rng) : NAN); break;
          case 2: server.set_panel(on ? thermal::sim_control::kPanelOff : thermal::sim_control::kPanelNormal); break;
          case 3: server.set_panel(on ? thermal::sim_control::kPanelOffLocked : thermal::sim_control::kPanelNormal); break;
          case 4: on ? server.raise_alarm_bits(0x2) : server.clear_alarm_bits(0x2); break;
          default: server.set_word_order_swapped(on); break;
        }
      }
      if (k == exit_at) {
        runner.begin_exit_hold(runner.state().device_temp_c, "property test stop");
        ++exits;
      }
      runner.step();
    }
    safe_entries += runner.state().safe_entries;
    server.stop();
    // THEN every setpoint the controller received is inside the air limits and rate limited,
    // the first from what it held before the run (+ one encoding step: int16 tenths on the F4).
    const double res_c = map.setpoint.encoding == thermal::Encoding::float32 ? kEpsC : 0.1 + kEpsC;
    double t = 0.0, prev = held_c;
    for (const auto& [at_s, sp] : model.writes) {
      ASSERT_GE(sp, l.min_air_temp_c - kEpsC);
      ASSERT_LE(sp, l.max_air_temp_c + kEpsC);
      ASSERT_LE(std::abs(sp - prev), l.max_rate_c_per_min * (at_s - t) / 60.0 + res_c)
          << sp << " at " << at_s << " s after " << prev << " at " << t << " s";
      t = at_s;
      prev = sp;
    }
    checked += model.writes.size();
  }
  std::printf("[ figure ] %zu setpoints checked over %d random plans with faults (%zu stops, %zu safe states)\n", checked,
              kCases, exits, safe_entries);
  EXPECT_GT(checked, static_cast<std::size_t>(kCases) * 30);
  EXPECT_GT(exits, 5u);
  EXPECT_GT(safe_entries, 5u);  // the faults really sent runs to the safe state
}

// ---- `ats run` against the rig ------------------------------------------------

fs::path write_plan(const fs::path& dir, const std::function<void(std::string&)>& edit = {}) {
  return test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", edit);
}

test::Child spawn_run(const fs::path& plan, const fs::path& db, station::VirtualRig& rig, const fs::path& out) {
  test::SpawnOptions o;
  o.stdout_path = out;
  o.merge_stderr = true;
  return test::Child::spawn_ats({"run", plan.string(), "--db", db.string(), "--json", "--chamber", rig.endpoints().chamber}, o);
}

db::RowId only_run(db::Database& d) {
  auto st = db::Statement::prepare(d, "SELECT id FROM runs");
  EXPECT_TRUE(st.value().step_row());
  return st.value().column_int(0);
}

TEST(ChamberSafetyOnTheRig, AWordOrderMismatchIsRefusedByAtsRunBeforeAnythingMoves) {
  test::TempDir dir("ats-safety");
  const fs::path plan = write_plan(dir.path());
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  rig->chamber_server().set_word_order_swapped(true);  // the controller is set to High-Low
  const double sp_before = rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.setpoint_c(); });
  const int code = spawn_run(plan, dir / "ats.db", *rig, dir / "out.txt").wait(std::chrono::seconds(120));
  const std::string out = test::read_file(dir / "out.txt");
  EXPECT_EQ(code, 3) << out;
  EXPECT_NE(out.find("word order"), std::string::npos) << out;
  EXPECT_NE(out.find("word_order \"big\""), std::string::npos) << out;
  EXPECT_FALSE(rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.running(); }));
  EXPECT_EQ(rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.setpoint_c(); }), sp_before);
}

TEST(ChamberSafetyOnTheRig, SigtermMidRampLeavesTheChamberHoldingTheDeviceTemperatureInsideTheLimits) {
  test::TempDir dir("ats-safety");
  // A longer ramp (+20 → +60 °C at 2 °C/min, 20 min) so the stop lands in it, with the air leading.
  const fs::path plan = write_plan(dir.path(), [](std::string& t) { test::replace_all(t, "target_c = 25", "target_c = 60"); });
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  const fs::path db_path = dir / "ats.db";
  test::Child run = spawn_run(plan, db_path, *rig, dir / "out.txt");
  while (run.running() && rig->sim_time_s() < 600.0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const double air_sp_at_signal = rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.setpoint_c(); });
  const double fixture_at_signal_c =
      rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.product_temp_c(); });
  run.signal(SIGTERM);
  const int code = run.wait(std::chrono::seconds(120));
  const std::string out = test::read_file(dir / "out.txt");
  EXPECT_EQ(code, 3) << out;
  auto d = db::Database::open(db_path);
  ASSERT_TRUE(d);
  const auto id = only_run(d.value());
  EXPECT_EQ(db::find_run(d.value(), id).value().status, db::RunStatus::interrupted);
  const auto events = db::events_for_run(d.value(), id).value();
  std::optional<double> target_c;
  bool reached = false;
  for (const auto& e : events) {
    std::smatch m;
    if (e.message.rfind("station stopping", 0) == 0 &&
        std::regex_search(e.message, m, std::regex("→ ([+-][0-9.]+) °C")))
      target_c = std::stod(m[1]);
    reached = reached || e.message.rfind("controller holds", 0) == 0;
  }
  ASSERT_TRUE(target_c) << "no exit hold event";
  EXPECT_TRUE(reached);
  const double held_c = rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.setpoint_c(); });
  EXPECT_NEAR(held_c, *target_c, 0.01);  // the event rounds to 0.01 °C
  EXPECT_LT(held_c, air_sp_at_signal - 5.0) << "the cascade's lead was taken back";
  // The hold is the device (fixture) temperature when the stop was handled: at most a couple of
  // 2-s samples after the signal, at 2 °C/min (+ the probe's 0.02 °C noise).
  EXPECT_NEAR(held_c, fixture_at_signal_c, 0.5);
  EXPECT_LE(held_c, 72.0);  // max_dut_temp_c
  EXPECT_TRUE(rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.running(); }));
  // AND left alone for two hours the devices settle at the hold: while the air's lead is taken back at
  // the rate limit they warm on by ≈ L² / (2 · B · τ) (15 °C lead, 3 °C/min, τ ≈ 11 min: ≈ 3.4 °C),
  // never further, then come back to it.
  double peak_c = -INFINITY, end_c = NAN;
  for (int minute = 0; minute < 120; ++minute) {
    rig->chamber_server().advance_sim_time_s(60.0);
    end_c = rig->chamber_server().with_model([](thermal::SimulatedController& m) { return m.device_temp_c(0); });
    peak_c = std::max(peak_c, end_c);
  }
  constexpr double kStoredHeatRiseC = 4.0;  // the estimate above, rounded up
  EXPECT_LE(peak_c, held_c + kStoredHeatRiseC);
  EXPECT_NEAR(end_c, held_c, 0.3);  // settled: two hours is ten fixture time constants
}

TEST(ChamberSafetyOnTheRig, WhileTheLinkIsDownTheChamberLogHoldsNoValuesAndOtherwiseWhatTheControllerHolds) {
  test::TempDir dir("ats-safety");
  // Watlow F4: int16 tenths, so "what the controller holds" differs from what the cascade asked for.
  const fs::path plan = write_plan(dir.path(), [](std::string& t) { test::replace_all(t, "\"watlow-f4t\"", "\"watlow-f4\""); });
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  std::atomic<bool> stop{false};
  std::thread fault([&] {  // 30 s of simulated outage from t = 60 s
    while (!stop && rig->sim_time_s() < 60.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    rig->chamber_server().silence_until_sim_s(90.0);
  });
  const fs::path db_path = dir / "ats.db";
  const int code = spawn_run(plan, db_path, *rig, dir / "out.txt").wait(std::chrono::seconds(240));
  stop = true;
  fault.join();
  ASSERT_EQ(code, 0) << test::read_file(dir / "out.txt");
  auto d = db::Database::open(db_path);
  ASSERT_TRUE(d);
  const auto log = db::read_chamber_log(d.value(), only_run(d.value())).value();
  int empty = 0, fresh = 0;
  for (const auto& row : log) {
    if (!row.air_temp_c) {
      EXPECT_FALSE(row.setpoint_c) << "t " << row.time_s;
      EXPECT_GE(row.time_s, 58.0) << "a row without values outside the outage";
      EXPECT_LE(row.time_s, 96.0) << "a row without values outside the outage";
      ++empty;
    } else {
      ASSERT_TRUE(row.setpoint_c);
      // int16 tenths: the stored setpoint is a value the controller can hold.
      EXPECT_NEAR(*row.setpoint_c * 10.0, std::round(*row.setpoint_c * 10.0), 1e-6) << "t " << row.time_s;
      ++fresh;
    }
  }
  EXPECT_GE(empty, 10);  // ≈ 30 s / 2 s per sample
  EXPECT_GT(fresh, 50);
}

TEST(ChamberSafetyOnTheRig, ProfileShowPlanCheckAndARunAgreeOnTheDemoDurationWithinFivePercent) {
  // The issue: `ats profile show`, `ats plan check` and the run disagreed on how long the demo takes.
  constexpr double kAgreementFraction = 0.05;
  test::TempDir dir("ats-safety");
  const fs::path plan = test::place_plan(dir.path(), "fixtures/plans/demo.toml", "/tmp/ats-rig");
  const auto shown = test::run_ats({"profile", "show", plan.string(), "--json"});
  ASSERT_EQ(shown.code, 0) << shown.err;
  const double profile_s = nlohmann::json::parse(shown.out).at("total_s").get<double>();
  const auto checked = test::run_ats({"plan", "check", plan.string(), "--json"});
  ASSERT_EQ(checked.code, 0) << checked.err;
  const double check_s = nlohmann::json::parse(checked.out).at("duration_s").get<double>();
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  const fs::path db_path = dir / "ats.db";
  const int code = spawn_run(plan, db_path, *rig, dir / "out.txt").wait(std::chrono::seconds(240));
  ASSERT_EQ(code, 0) << test::read_file(dir / "out.txt");
  auto d = db::Database::open(db_path);
  ASSERT_TRUE(d);
  const auto log = db::read_chamber_log(d.value(), only_run(d.value())).value();
  ASSERT_FALSE(log.empty());
  const double run_s = log.back().time_s;  // the last sample: the profile's end
  std::printf("[ figure ] demo duration: profile show %.0f s, plan check %.0f s, run %.0f s\n", profile_s, check_s, run_s);
  EXPECT_NEAR(profile_s / run_s, 1.0, kAgreementFraction);
  EXPECT_NEAR(check_s / run_s, 1.0, kAgreementFraction);
  EXPECT_NEAR(profile_s / check_s, 1.0, kAgreementFraction);
}

}  // namespace chamber_safety_rig_test
