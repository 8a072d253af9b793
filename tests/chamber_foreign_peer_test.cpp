// Chamber safety against a controller ATS did not write: the Watlow-F4T-like
// peer on pymodbus (tests/python/f4t_peer.py), over real Modbus TCP, driven by
// ATS's own watlow-f4t map and driver. Shows: a word-order mismatch refused at
// connect with nothing written; the loop switched Off at the panel noticed
// (event, one restore, suspension when locked) and a verdict that cannot pass
// over it; every setpoint the peer received rate limited over random plans and
// fault sequences; a stop (what SIGTERM asks) leaving a hold inside the limits.
#include "ats/station/run/engine.hpp"
#include "ats/test/foreign_peer.hpp"
#include "ats/test/plan_toml.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/register_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace chamber_foreign_peer_test {

using namespace ats;
using test::ForeignPeer;

// float32 at these magnitudes holds a setpoint to 1e-5 °C; what the peer decodes
// is compared with what the station meant within this.
constexpr double kFloatResC = 1e-4;

thermal::RegisterMap f4t_map() {
  auto m = thermal::load_register_map(thermal::builtin_register_map_dir() + "/watlow-f4t.toml");
  if (!m) throw std::runtime_error(m.error().message);
  return m.value();
}

thermal::LinkConfig link() {
  thermal::LinkConfig c;
  c.response_timeout_ms = 2000;  // pymodbus on a loaded machine; no faults are injected on the wire
  c.retries = 1;
  c.backoff_ms = 0;
  return c;
}

/// |Δ setpoint| ≤ rate · Δt + resolution between every two the peer held one after the other,
/// the first counted from `held_c` at `from_s`; every one inside the air limits.
void expect_rate_limited_and_inside(const std::vector<test::PeerWrite>& w, double from_s, double held_c,
                                    const thermal::ThermalLimits& l) {
  double t = from_s, c = held_c;
  for (const auto& x : w) {
    ASSERT_LE(std::abs(x.value - c), l.max_rate_c_per_min * (x.t_s - t) / 60.0 + kFloatResC)
        << "setpoint " << x.value << " at " << x.t_s << " s after " << c << " at " << t << " s";
    ASSERT_GE(x.value, l.min_air_temp_c - kFloatResC);
    ASSERT_LE(x.value, l.max_air_temp_c + kFloatResC);
    t = x.t_s;
    c = x.value;
  }
}

TEST(ForeignPeer, AWordOrderMismatchIsRefusedAtConnectAndNothingIsWritten) {
  test::TempDir dir("ats-peer");
  test::ForeignPeerOptions o;
  o.word_order = "high-low";  // the map says Low-High
  auto peer = ForeignPeer::start(dir.path(), o);
  auto chamber = thermal::make_modbus_chamber(peer->endpoint(), f4t_map(), link());
  ASSERT_FALSE(chamber);
  EXPECT_EQ(chamber.error().kind, thermal::OutcomeKind::fatal);
  EXPECT_NE(chamber.error().message.find("word order"), std::string::npos) << chamber.error().message;
  EXPECT_TRUE(peer->writes().empty()) << "the peer received a write";
}

// ---- the engine on the peer ---------------------------------------------------

const std::string kPlan = test::two_device_plan_toml({.station_id = "TS-PEER",
                                                      .operator_name = "peer test",
                                                      .serial_prefix = "P",
                                                      .lot = "L-PEER",
                                                      .outage_to_safe_s = 20,
                                                      .ramp_target_c = 30,
                                                      .ramp_rate_c_per_min = 1.0,
                                                      .hold_s = 120,
                                                      .interval_s = 5,
                                                      .cascade = false});

/// Device outputs ~1.3 V; the fixture channel reads the peer's fixture probe (an instrument).
class PeerScanner final : public station::Scanner {
 public:
  explicit PeerScanner(ForeignPeer& p) : peer_(p) {}
  thermal::Result<std::string> identify() override { return std::string("ATS,PEER-SCANNER,0,1"); }
  thermal::Status configure(const station::ScanConfig& c) override {
    config_ = c;
    return {};
  }
  thermal::Result<station::Scan> scan() override {
    station::Scan s;
    for (int ch : config_.volts_channels) s.readings.push_back(reading(ch));
    for (int ch : config_.temp_channels) s.readings.push_back(reading(ch));
    std::sort(s.readings.begin(), s.readings.end(), [](auto& a, auto& b) { return a.channel < b.channel; });
    return s;
  }
  thermal::Result<station::ScanReading> read_channel(int channel) override { return reading(channel); }
  thermal::Status reconnect() override { return {}; }  // the peer's scanner is in process: nothing to reopen
  std::string endpoint() const override { return "peer-scanner"; }

 private:
  /// Channel `ch` as configured: a temperature channel reads the peer's fixture, a voltage channel 1.3 V + 10 µV·ch.
  station::ScanReading reading(int ch) const {
    const auto& t = config_.temp_channels;
    if (std::find(t.begin(), t.end(), ch) != t.end()) return {ch, station::ChannelKind::temp_c, peer_.fixture_temp_c()};
    return {ch, station::ChannelKind::volts_dc, 1.3 + 1e-5 * ch};
  }
  ForeignPeer& peer_;
  station::ScanConfig config_;
};

struct Recorder final : station::RunRecorder {
  std::vector<std::pair<db::EventKind, std::string>> events;
  std::vector<station::RunSample> samples;
  void record_sample(const station::RunSample& s) override { samples.push_back(s); }
  void record_event(double, db::EventKind k, std::string_view m, std::string_view) override { events.emplace_back(k, std::string(m)); }
  thermal::Status record_status(station::RunState, std::string_view) override { return {}; }
  thermal::Status flush() override { return {}; }
  bool has(const std::string& part) const {
    return std::any_of(events.begin(), events.end(), [&](auto& e) { return e.second.find(part) != std::string::npos; });
  }
};

struct PeerStation {
  PeerStation() : dir("ats-peer") {
    auto loaded = station::load_plan_text(kPlan, "peer-plan.toml");
    if (!loaded.ok()) throw std::runtime_error(station::format_plan_error(loaded.errors[0]));
    plan = *loaded.plan;
    peer = ForeignPeer::start(dir.path());
    chamber = thermal::make_modbus_chamber(peer->endpoint(), f4t_map(), link()).value();
    scanner = std::make_unique<PeerScanner>(*peer);
    clock.set_on_advance([this](double dt_s) { peer->advance_s(dt_s); });
  }
  station::RunSummary run(std::function<void(station::RunEngine&, double)> at_sample) {
    station::EngineOptions o;
    station::RunEngine* self = nullptr;
    o.after_sample = [&](double t_s, std::uint64_t) { at_sample(*self, t_s); };
    station::RunEngine engine(plan, {chamber.get(), scanner.get(), nullptr}, clock, recorder, o);
    self = &engine;
    return engine.run();
  }
  test::TempDir dir;
  station::Plan plan;
  std::unique_ptr<ForeignPeer> peer;
  std::unique_ptr<thermal::Chamber> chamber;
  std::unique_ptr<PeerScanner> scanner;
  thermal::SteppedClock clock;
  Recorder recorder;
};

TEST(ForeignPeer, ALoopSwitchedOffAtThePanelIsRestoredOnceAndTheVerdictCannotPass) {
  PeerStation st;
  bool switched = false;
  const auto sum = st.run([&](station::RunEngine&, double t_s) {
    if (!switched && t_s >= 150.0) {
      st.peer->set_panel(1);  // the operator switches the loop Off at the front panel
      switched = true;
    }
  });
  ASSERT_EQ(sum.final_state, station::RunState::completed) << sum.reason;
  EXPECT_TRUE(st.recorder.has("controller loop not running (mode 62 (stop value))")) ;
  EXPECT_TRUE(st.recorder.has("controller loop running again"));
  // The peer got one restore write (mode 10) after the Off.
  int restores = 0;
  for (const auto& w : st.peer->writes()) restores += w.reg == "mode" && w.value == 10.0 && w.t_s >= 150.0;
  EXPECT_EQ(restores, 1);
  ASSERT_EQ(sum.verdicts.size(), 2u);
  for (const auto& v : sum.verdicts) {
    EXPECT_NE(v.overall, station::OverallVerdict::pass) << station::format_verdict_line(v);
    const auto c = std::find_if(v.checks.begin(), v.checks.end(), [](auto& x) { return x.name == "chamber_control"; });
    ASSERT_NE(c, v.checks.end());
    EXPECT_EQ(c->status, station::CheckStatus::fail);
    EXPECT_GT(c->value, 0.0);
  }
}

TEST(ForeignPeer, ALockedPanelSuspendsTheRunAfterOneRestoreAttempt) {
  PeerStation st;
  st.plan.safe_state.resume_when_clear = false;  // a suspension ends the run: quick to observe
  bool switched = false;
  const auto sum = st.run([&](station::RunEngine&, double t_s) {
    if (!switched && t_s >= 150.0) {
      st.peer->set_panel(2);  // Off, remote mode writes ignored
      switched = true;
    }
  });
  EXPECT_EQ(sum.final_state, station::RunState::aborted);
  EXPECT_NE(sum.reason.find("after one restore attempt"), std::string::npos) << sum.reason;
  EXPECT_GE(sum.suspensions, 1u);
  EXPECT_TRUE(sum.verdicts.empty());
}

TEST(ForeignPeer, AStopMidRampLeavesTheChamberHoldingTheDeviceTemperatureReachedAtTheRateLimit) {
  PeerStation st;
  double device_at_stop_c = NAN;
  const auto sum = st.run([&](station::RunEngine& e, double t_s) {
    if (std::isnan(device_at_stop_c) && t_s >= 300.0) {  // mid-ramp: the air leads the fixture
      device_at_stop_c = st.peer->fixture_temp_c();
      e.request_interrupt();  // what SIGTERM / SIGHUP ask for
    }
  });
  ASSERT_EQ(sum.final_state, station::RunState::interrupted) << sum.reason;
  const auto w = st.peer->setpoint_writes();
  ASSERT_FALSE(w.empty());
  // The hold: the device temperature of the last control period (one sample later than the hook's
  // reading: 5 s at most 1 °C/min from it), inside the DUT limits.
  EXPECT_NEAR(w.back().value, device_at_stop_c, 0.2);
  EXPECT_LE(w.back().value, st.plan.limits.max_dut_temp_c);
  expect_rate_limited_and_inside(w, 0.0, 20.0, st.plan.limits);
  EXPECT_TRUE(st.recorder.has("station stopping"));
}

// ---- property over random plans and fault sequences ------------------------------

TEST(ForeignPeer, EverySetpointThePeerReceivesIsRateLimitedOverRandomPlansAndFaults) {
  test::TempDir dir("ats-peer");
  auto peer = ForeignPeer::start(dir.path());
  auto chamber = thermal::make_modbus_chamber(peer->endpoint(), f4t_map(), link()).value();
  thermal::SteppedClock clock(0.0, [&](double dt_s) { peer->advance_s(dt_s); });
  std::mt19937_64 rng(1313);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kCases = 6;             // each case costs ~1 s of pymodbus round trips
  constexpr int kPeriodsPerCase = 90;
  std::size_t checked = 0;
  for (int c = 0; c < kCases; ++c) {
    thermal::ThermalLimits l;
    l.min_air_temp_c = -40.0;
    l.max_air_temp_c = 60.0 + 30.0 * u(rng);
    l.min_dut_temp_c = -35.0;
    l.max_dut_temp_c = l.max_air_temp_c - 5.0;
    l.max_rate_c_per_min = 0.5 + 4.5 * u(rng);
    l.max_air_dut_diff_c = 5.0 + 15.0 * u(rng);
    thermal::ProfileSpec p;
    p.start_temp_c = 10.0 + 30.0 * u(rng);
    for (int i = 0; i < 3; ++i) {
      thermal::SegmentSpec s;
      s.kind = u(rng) < 0.6 ? thermal::SegmentKind::ramp : thermal::SegmentKind::hold;
      s.target_c = l.min_dut_temp_c + 10.0 + (l.max_dut_temp_c - l.min_dut_temp_c - 20.0) * u(rng);
      s.rate_c_per_min = l.max_rate_c_per_min * (0.2 + 0.8 * u(rng));
      s.duration_s = 300.0 * u(rng);
      p.segments.push_back(s);
    }
    thermal::RunnerConfig cfg;
    cfg.control_period_s = 3.0 + 7.0 * u(rng);
    cfg.control.mode = u(rng) < 0.7 ? thermal::ControlMode::cascade : thermal::ControlMode::air_following;
    cfg.safe.safe_temp_c = std::clamp(20.0, l.min_dut_temp_c, l.max_dut_temp_c);
    const double panel_off_at = kPeriodsPerCase * u(rng), panel_kind = u(rng);
    const int exit_at = static_cast<int>(kPeriodsPerCase * (0.5 + 0.5 * u(rng)));
    const auto before = peer->setpoint_writes();
    const double from_s = peer->sim_time_s();
    const double held_c = before.empty() ? 20.0 : before.back().value;  // what the last case left
    thermal::ProfileRunner runner(*chamber, clock, thermal::build_timeline(p, l).value(), l, cfg,
                                  [&]() -> std::optional<double> { return peer->fixture_temp_c(); });
    for (int k = 0; k < kPeriodsPerCase; ++k) {
      if (k == static_cast<int>(panel_off_at)) peer->set_panel(panel_kind < 0.5 ? 1 : 2);
      if (k == static_cast<int>(panel_off_at) + 5) peer->set_panel(0);
      if (k == exit_at) runner.begin_exit_hold(runner.state().device_temp_c, "property test stop");
      runner.step();
    }
    peer->set_panel(0);
    const auto all = peer->setpoint_writes();
    const std::vector<test::PeerWrite> these(all.begin() + static_cast<long>(before.size()), all.end());
    SCOPED_TRACE("case " + std::to_string(c));
    expect_rate_limited_and_inside(these, from_s, held_c, l);
    checked += these.size();
  }
  EXPECT_GT(checked, static_cast<std::size_t>(kCases) * 20);  // writes really happened
}

}  // namespace chamber_foreign_peer_test
