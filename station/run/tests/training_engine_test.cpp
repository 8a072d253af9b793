// Thermal training in the run engine, on simulated units of known settling:
// fixtures/plans/training-short.toml run in-process (chamber model behind
// thermal::InProcessChamber, a scanner reading the SimAccelerometers of
// fixtures/rig/devices.toml, an instant positioner, stepped time). Each
// simulated unit starts run n = cycle − 1 when the engine enters that cycle,
// so its bias / scale factor at T_ref change from cycle to cycle with the
// training scatter σ_run(n) of sim_accelerometer.hpp. The cycle at which the
// rule must stop is computed from those units' known per-cycle offsets (the
// rule applied to the truth), never written down.
#include "ats/station/run/engine.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/station/run/training.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "engine_bench.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

namespace ats::station {
namespace {

const std::string kSource = ATS_SOURCE_DIR;

// Error of one cycle's estimate of bias / scale factor at T_ref (beyond a
// constant per unit, which cancels in the spread), µg and ppm. White noise
// (5 µg per reading over ~600 readings) gives ~0.2; the rest is the first
// sample of each cycle being scanned before the unit's new run begins (the
// engine labels a sample after its control period) and cycles starting from
// slightly different thermal states. Measured on this fixture: differences
// between cycles off by at most 1.0 µg and 1.44 ppm, i.e. ~0.5 µg / ~0.7 ppm
// per cycle; the bounds below leave some room above that.
constexpr double kBiasCycle_ug = 0.8;
constexpr double kSfCycle_ppm = 1.0;
// A difference of two cycles carries two such errors.
constexpr double kBiasEstimate_ug = 2.0 * kBiasCycle_ug;
constexpr double kSfEstimate_ppm = 2.0 * kSfCycle_ppm;
// The sample std of N = 3 values each off by at most ε moves by at most
// ε·sqrt(N/(N−1)) = 1.22 ε: the truth's spreads must stay that far from the
// limits at every deciding cycle so that estimation cannot change a decision.
constexpr double kBiasMargin_ug = 1.22 * kBiasCycle_ug;
constexpr double kSfMargin_ppm = 1.22 * kSfCycle_ppm;

/// The units of the bench: devices.toml entry i for plan device i, wired as the plan says.
std::vector<SimAccelerometerParams> bench_units(const Plan& plan) {
  auto rig = load_devices_toml(kSource + "/fixtures/rig/devices.toml");
  EXPECT_TRUE(rig.has_value()) << (rig.has_value() ? "" : rig.error().message);
  std::vector<SimAccelerometerParams> out;
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    SimAccelerometerParams p = rig.value().devices.at(i % rig.value().devices.size());
    p.serial = plan.devices[i].serial;
    p.output_channel = plan.devices[i].output_channel;
    p.temp_channel = plan.devices[i].temp_channel.value_or(0);
    p.r_load_ohm = plan.devices[i].load_ohm;
    out.push_back(p);
  }
  return out;
}

class InstantPositioner final : public Positioner {
 public:
  thermal::Status move_to_deg(double a) override {
    angle_deg_ = a;
    return {};
  }
  thermal::Result<double> angle_deg() override { return angle_deg_; }
  thermal::Result<bool> settled() override { return true; }
  thermal::Status stop() override { return {}; }
  thermal::Status reconnect() override { return {}; }
  std::string endpoint() const override { return "instant-positioner"; }
  double angle_deg_ = 0.0;
};

/// Reads the simulated units on the chamber model: output volts, internal sensor °C, fixture °C.
class UnitScanner final : public Scanner {
 public:
  UnitScanner(thermal::ChamberModel& m, std::vector<SimAccelerometer>& units, InstantPositioner& pos,
              thermal::Clock& clock, int fixture_channel)
      : model_(m), units_(units), pos_(pos), clock_(clock), fixture_channel_(fixture_channel) {}
  thermal::Result<std::string> identify() override { return std::string("ATS,UNIT-SCANNER,0,1"); }
  thermal::Status configure(const ScanConfig& c) override {
    config_ = c;
    return {};
  }
  thermal::Result<Scan> scan() override {
    const double t = clock_.now_s();
    const AxisInputs g = gravity_at_angle(pos_.angle_deg_);
    Scan s;
    for (std::size_t i = 0; i < units_.size(); ++i) {
      auto& u = units_[i];
      const double case_c = model_.device_temp_c(static_cast<int>(i));
      s.readings.push_back({u.params().output_channel, ChannelKind::volts_dc,
                            u.output_volts(t, case_c, g.a_i_g, g.a_p_g, g.a_o_g), ""});
      s.readings.push_back({u.params().temp_channel, ChannelKind::temp_c, u.internal_temp_c(t, case_c), ""});
    }
    s.readings.push_back({fixture_channel_, ChannelKind::temp_c, model_.product_temp_c(), ""});
    std::sort(s.readings.begin(), s.readings.end(), [](auto& a, auto& b) { return a.channel < b.channel; });
    return s;
  }
  thermal::Result<ScanReading> read_channel(int channel) override {
    auto s = scan();
    for (const auto& r : s.value().readings)
      if (r.channel == channel) return r;
    return thermal::fatal("unit-scanner: no channel " + std::to_string(channel));
  }
  thermal::Status reconnect() override { return {}; }
  std::string endpoint() const override { return "unit-scanner"; }

 private:
  thermal::ChamberModel& model_;
  std::vector<SimAccelerometer>& units_;
  InstantPositioner& pos_;
  thermal::Clock& clock_;
  int fixture_channel_;
  ScanConfig config_;
};

struct Event {
  db::EventKind kind;
  std::string message;
  std::string detail;
};

/// Keeps everything; starts the units' next run when the engine enters a new cycle.
struct TrainingRecorder final : RunRecorder {
  std::vector<SimAccelerometer>* units = nullptr;
  int sim_cycle = 0;
  int last_cycle = 0;
  std::vector<Event> events;
  std::vector<RunState> statuses;
  void record_sample(const RunSample& s) override {
    last_cycle = std::max(last_cycle, s.cycle);
    if (s.cycle > sim_cycle) {
      sim_cycle = s.cycle;
      for (auto& u : *units) u.start_run(s.cycle - 1);
    }
  }
  void record_event(double, db::EventKind k, std::string_view m, std::string_view d) override {
    events.push_back({k, std::string(m), std::string(d)});
  }
  thermal::Status record_status(RunState s, std::string_view) override {
    statuses.push_back(s);
    return {};
  }
  thermal::Status flush() override { return {}; }
  std::vector<nlohmann::json> training_details(const std::string& type) const {
    std::vector<nlohmann::json> out;
    for (const auto& e : events)
      if (e.kind == db::EventKind::training && !e.detail.empty()) {
        auto j = nlohmann::json::parse(e.detail);
        if (j.value("type", "") == type) out.push_back(j);
      }
    return out;
  }
};

struct TrainingBench {
  Plan plan;
  std::unique_ptr<thermal::ChamberModel> model;
  std::unique_ptr<thermal::InProcessChamber> chamber;
  std::vector<SimAccelerometer> units;
  InstantPositioner positioner;
  std::unique_ptr<UnitScanner> scanner;
  thermal::SteppedClock clock;
  TrainingRecorder recorder;

  explicit TrainingBench(Plan p) : plan(std::move(p)) {
    model = engine_bench::rig_chamber_model(static_cast<int>(plan.devices.size()));
    chamber = std::make_unique<thermal::InProcessChamber>(*model);
    for (const auto& u : bench_units(plan)) units.emplace_back(u);
    scanner = std::make_unique<UnitScanner>(*model, units, positioner, clock, plan.fixture_channel.value());
    recorder.units = &units;
    clock.set_on_advance([this](double dt_s) { model->advance_s(dt_s); });
  }
  RunSummary run() {
    RunEngine engine(plan, {chamber.get(), scanner.get(), &positioner}, clock, recorder, {});
    return engine.run();
  }
};

Plan training_plan() {
  auto loaded = load_plan(kSource + "/fixtures/plans/training-short.toml");
  EXPECT_TRUE(loaded.ok()) << (loaded.errors.empty() ? "" : format_plan_error(loaded.errors[0]));
  return *loaded.plan;
}

/// The rule applied to the units' true per-cycle values (run n = cycle − 1).
struct Prediction {
  std::vector<CycleOutcome> outcomes;  ///< one per cycle up to the stop
  int stop_cycle = 0;
};

Prediction predict(const Plan& plan) {
  Prediction p;
  std::vector<std::string> serials;
  for (const auto& d : plan.devices) serials.push_back(d.serial);
  TrainingTracker truth(*plan.training, serials, plan.profile.repeat_count);
  std::vector<SimAccelerometer> units;
  for (const auto& u : bench_units(plan)) units.emplace_back(u);
  for (int cycle = 1; cycle <= plan.profile.repeat_count; ++cycle) {
    std::vector<CycleEstimate> est;
    for (auto& u : units) {
      u.start_run(cycle - 1);
      CycleEstimate e;
      e.ok = true;
      e.bias_tref_g = u.truth().bias_run_offset_g;  // + a constant per unit: cancels in the spread
      e.k1_tref_ma_per_g = u.truth().k1_ref_ma_per_g;
      est.push_back(e);
    }
    p.outcomes.push_back(truth.end_cycle(cycle, est, cycle == plan.profile.repeat_count));
    if (p.outcomes.back().final_cycle) break;
  }
  p.stop_cycle = p.outcomes.back().cycle;
  return p;
}

TEST(TrainingEngine, TheFixtureLimitsLeaveAMarginAtEveryDecidingCycle) {
  const Plan plan = training_plan();
  const Prediction p = predict(plan);
  const TrainingConfig& c = *plan.training;
  ASSERT_TRUE(p.outcomes.back().stop);
  ASSERT_LT(p.stop_cycle, plan.profile.repeat_count) << "the fixture should stop training early";
  for (const auto& o : p.outcomes)
    for (const auto& d : o.devices) {
      if (!d.spread.evaluated) continue;
      if (d.settled_at_cycle > 0 && d.settled_at_cycle < d.cycle) continue;  // latched: later windows decide nothing
      EXPECT_GT(std::abs(d.spread.bias_spread_ug - c.bias_spread_limit_ug), kBiasMargin_ug)
          << d.serial << " cycle " << d.cycle << " bias spread " << d.spread.bias_spread_ug;
      // Only cycles whose decision depends on the SF spread matter for it.
      if (d.spread.bias_spread_ug <= c.bias_spread_limit_ug) {
        EXPECT_GT(std::abs(d.spread.sf_spread_ppm - c.sf_spread_limit_ppm), kSfMargin_ppm)
            << d.serial << " cycle " << d.cycle << " SF spread " << d.spread.sf_spread_ppm;
      }
    }
}

TEST(TrainingEngine, StopsAtThePredictedCycleAndStoresEveryDecisionWithItsNumbers) {
  const Plan plan = training_plan();
  const Prediction p = predict(plan);
  TrainingBench b(plan);
  const RunSummary sum = b.run();

  // GIVEN units whose settling is known, WHEN the run trains them,
  // THEN it ends normally after the predicted cycle, chamber at its safe temperature.
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  EXPECT_EQ(b.recorder.last_cycle, p.stop_cycle + 1) << "one sample of the next cycle ends the evaluated one";
  ASSERT_FALSE(b.chamber->written_setpoints_c().empty());
  EXPECT_DOUBLE_EQ(b.chamber->written_setpoints_c().back(), plan.safe_state.safe_temp_c);

  const auto units = b.recorder.training_details("training_unit");
  const auto cycles = b.recorder.training_details("training_cycle");
  ASSERT_EQ(cycles.size(), static_cast<std::size_t>(p.stop_cycle));
  ASSERT_EQ(units.size(), static_cast<std::size_t>(p.stop_cycle) * plan.devices.size());
  EXPECT_TRUE(cycles.back()["stop"].get<bool>());
  for (std::size_t k = 0; k + 1 < cycles.size(); ++k) EXPECT_FALSE(cycles[k]["stop"].get<bool>()) << "cycle " << k + 1;

  // Per-cycle estimates follow the units' known offsets (differences from cycle 1).
  std::map<std::string, double> bias1_ug, sf1;
  for (const auto& j : units) {
    const std::string serial = j["serial"];
    const int cycle = j["cycle"];
    const std::size_t i = static_cast<std::size_t>(
        std::find_if(plan.devices.begin(), plan.devices.end(), [&](auto& d) { return d.serial == serial; }) -
        plan.devices.begin());
    ASSERT_TRUE(j["estimate_ok"].get<bool>()) << j.dump();
    const auto& want = p.outcomes.at(static_cast<std::size_t>(cycle - 1)).devices.at(i);
    if (cycle == 1) {
      bias1_ug[serial] = j["bias_tref_ug"].get<double>() - want.estimate.bias_tref_g * 1e6;
      sf1[serial] = j["sf_tref_ma_per_g"].get<double>() / want.estimate.k1_tref_ma_per_g;
    }
    EXPECT_NEAR(j["bias_tref_ug"].get<double>() - want.estimate.bias_tref_g * 1e6, bias1_ug[serial], kBiasEstimate_ug)
        << serial << " cycle " << cycle;
    EXPECT_NEAR((j["sf_tref_ma_per_g"].get<double>() / want.estimate.k1_tref_ma_per_g / sf1[serial] - 1.0) * 1e6, 0.0,
                kSfEstimate_ppm)
        << serial << " cycle " << cycle;
    // The decision numbers are stored with the limits they were compared with.
    EXPECT_EQ(j["last_n"].get<int>(), plan.training->last_n);
    EXPECT_DOUBLE_EQ(j["bias_limit_ug"].get<double>(), plan.training->bias_spread_limit_ug);
    EXPECT_DOUBLE_EQ(j["sf_limit_ppm"].get<double>(), plan.training->sf_spread_limit_ppm);
    EXPECT_EQ(j["status"].get<std::string>(), to_string(want.status)) << j.dump();
    if (j["evaluated"].get<bool>()) {
      EXPECT_NEAR(j["bias_spread_ug"].get<double>(), want.spread.bias_spread_ug, kBiasMargin_ug) << j.dump();
    }
  }

  // Verdict: every unit carries the training check as predicted.
  ASSERT_EQ(sum.verdicts.size(), plan.devices.size());
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    const auto& want = p.outcomes.back().devices[i];
    const auto it = std::find_if(sum.verdicts[i].checks.begin(), sum.verdicts[i].checks.end(),
                                 [](const VerdictCheck& c) { return c.name == "training"; });
    ASSERT_NE(it, sum.verdicts[i].checks.end()) << format_verdict_line(sum.verdicts[i]);
    EXPECT_EQ(it->status, want.status == TrainingStatus::settled ? CheckStatus::pass : CheckStatus::fail)
        << format_verdict_line(sum.verdicts[i]);
    if (want.status == TrainingStatus::settled) {
      EXPECT_DOUBLE_EQ(it->value, want.settled_at_cycle);
    }
  }
}

TEST(TrainingEngine, AUnitThatCannotSettleIsReportedNotSettledAtMaxCycles) {
  Plan plan = training_plan();
  // A bias limit below what the trained units repeat to (σ_final 3 µg) is never met in 4 cycles.
  plan.training->max_cycles = 4;
  plan.training->bias_spread_limit_ug = 0.01;
  TrainingBench b(plan);
  const RunSummary sum = b.run();
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  const auto cycles = b.recorder.training_details("training_cycle");
  ASSERT_EQ(cycles.size(), 4u);
  EXPECT_TRUE(cycles.back()["stop"].get<bool>());
  EXPECT_EQ(cycles.back()["not_settled"].size(), plan.devices.size());
  for (const auto& v : sum.verdicts) {
    EXPECT_EQ(v.overall, OverallVerdict::fail) << format_verdict_line(v);
    EXPECT_NE(format_verdict_line(v).find("not settled within 4 cycle(s)"), std::string::npos) << format_verdict_line(v);
  }
}

}  // namespace
}  // namespace ats::station
