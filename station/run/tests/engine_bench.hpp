// engine_bench.hpp — one simulated station for the RunEngine tests (no
// Modbus, no ptys): the chamber model behind thermal::InProcessChamber (with
// outage windows), a scanner that reads the model (with link-loss and
// faulted-channel faults), a stepped clock that advances the model, an
// in-memory recorder. Shared by engine_run_test and engine_recovery_test
// (training_engine_test takes its chamber model, rig_chamber_model).
#pragma once

#include "ats/station/run/engine.hpp"
#include "ats/test/plan_toml.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ats::station::engine_bench {

inline const std::string kPlanText = test::two_device_plan_toml({});

/// Reads the chamber model: device outputs ~1.3 V, the fixture channel its
/// true temperature. Faults for the recovery tests: a window of clock time in
/// which the link is gone (scans fail fatal "device hung up", reconnects fail
/// until it ends), and a channel whose reading is always faulted (loose cable).
class ModelScanner final : public Scanner {
 public:
  ModelScanner(thermal::ChamberModel& m, const thermal::Clock& clock) : model_(m), clock_(clock) {}
  thermal::Result<std::string> identify() override { return std::string("ATS,MODEL-SCANNER,0,1"); }
  thermal::Status configure(const ScanConfig& c) override {
    if (gone()) return thermal::fatal("model-scanner: device hung up");
    config_ = c;
    return {};
  }
  thermal::Result<Scan> scan() override {
    ++scans;
    if (gone()) return thermal::fatal("model-scanner: device hung up");
    Scan s;
    for (int ch : config_.volts_channels) s.readings.push_back(reading(ch, ChannelKind::volts_dc));
    for (int ch : config_.temp_channels) s.readings.push_back(reading(ch, ChannelKind::temp_c));
    std::sort(s.readings.begin(), s.readings.end(), [](auto& a, auto& b) { return a.channel < b.channel; });
    return s;
  }
  thermal::Result<ScanReading> read_channel(int channel) override {
    ++channel_reads;
    if (gone()) return thermal::fatal("model-scanner: device hung up");
    const bool temp = std::find(config_.temp_channels.begin(), config_.temp_channels.end(), channel) !=
                      config_.temp_channels.end();
    return reading(channel, temp ? ChannelKind::temp_c : ChannelKind::volts_dc);
  }
  thermal::Status reconnect() override {
    reconnect_times_s.push_back(clock_.now_s());
    if (gone()) return thermal::fatal("model-scanner: cannot open: no such device");
    return {};
  }
  std::string endpoint() const override { return "model-scanner"; }

  int scans = 0;
  int channel_reads = 0;
  std::vector<double> reconnect_times_s;
  std::vector<std::pair<double, double>> down_s;  ///< [from, to) clock times without a link
  int faulted_channel = 0;                          ///< 0: none

 private:
  bool gone() const {
    const double t = clock_.now_s();
    return std::any_of(down_s.begin(), down_s.end(), [t](const auto& w) { return t >= w.first && t < w.second; });
  }
  ScanReading reading(int ch, ChannelKind kind) const {
    ScanReading r{ch, kind, kind == ChannelKind::volts_dc ? 1.3 + 1e-5 * ch : model_.true_fixture_temp_c(), ""};
    if (ch == faulted_channel) {
      r.value = 9.9e37;
      r.fault = "channel " + std::to_string(ch) + " reading +9.900000E+37 is out of range (overload)";
    }
    return r;
  }
  thermal::ChamberModel& model_;
  const thermal::Clock& clock_;
  ScanConfig config_;
};

struct MemoryRecorder final : RunRecorder {
  std::vector<RunSample> samples;
  std::vector<std::pair<db::EventKind, std::string>> events;
  std::vector<double> event_times_s;       ///< parallel to events
  std::vector<std::string> event_details;  ///< parallel to events
  std::vector<RunState> statuses;
  void record_sample(const RunSample& s) override { samples.push_back(s); }
  void record_event(double t_s, db::EventKind k, std::string_view m, std::string_view detail) override {
    events.emplace_back(k, std::string(m));
    event_times_s.push_back(t_s);
    event_details.emplace_back(detail);
  }
  thermal::Status record_status(RunState s, std::string_view) override {
    statuses.push_back(s);
    return {};
  }
  thermal::Status flush() override { return {}; }
  bool has(const std::string& prefix) const {
    return std::any_of(events.begin(), events.end(), [&](auto& e) { return e.second.rfind(prefix, 0) == 0; });
  }
  /// Index of the first event starting with `prefix` at or after `from`, or events.size().
  std::size_t find(const std::string& prefix, std::size_t from = 0) const {
    for (std::size_t i = from; i < events.size(); ++i)
      if (events[i].second.rfind(prefix, 0) == 0) return i;
    return events.size();
  }
  std::size_t count(const std::string& prefix) const {
    return static_cast<std::size_t>(
        std::count_if(events.begin(), events.end(), [&](auto& e) { return e.second.rfind(prefix, 0) == 0; }));
  }
  std::string dump() const {
    std::string out;
    for (std::size_t i = 0; i < events.size(); ++i)
      out += std::to_string(event_times_s[i]) + " " + events[i].second + "\n";
    return out;
  }
};

/// The virtual rig's chamber (fixtures/rig/chamber.toml) holding `devices` devices;
/// `initial_temp_c` (when finite) replaces its starting temperature of air, fixture and devices.
inline std::unique_ptr<thermal::ChamberModel> rig_chamber_model(int devices, double initial_temp_c = NAN) {
  auto params = thermal::load_chamber_params(std::string(ATS_SOURCE_DIR) + "/fixtures/rig/chamber.toml");
  EXPECT_TRUE(params.has_value());
  if (std::isfinite(initial_temp_c)) params.value().initial_temp_c = initial_temp_c;
  return std::make_unique<thermal::ChamberModel>(params.value(), devices);
}

/// One simulated station: model, in-process chamber, scanner, stepped clock.
struct Bench {
  Plan plan;
  std::unique_ptr<thermal::ChamberModel> model;
  std::unique_ptr<thermal::InProcessChamber> chamber;
  std::unique_ptr<ModelScanner> scanner;
  thermal::SteppedClock clock;
  MemoryRecorder recorder;

  /// `initial_temp_c` (when finite) replaces chamber.toml's starting temperature of air, fixture and devices.
  explicit Bench(std::string text = kPlanText, thermal::ChamberFaults faults = {}, double initial_temp_c = NAN) {
    auto loaded = load_plan_text(text, "unit-plan.toml");
    EXPECT_TRUE(loaded.ok()) << (loaded.errors.empty() ? "" : format_plan_error(loaded.errors[0]));
    plan = *loaded.plan;
    model = rig_chamber_model(2, initial_temp_c);
    chamber = std::make_unique<thermal::InProcessChamber>(*model, faults);
    scanner = std::make_unique<ModelScanner>(*model, clock);
    clock.set_on_advance([this](double dt_s) { model->advance_s(dt_s); });
  }
  RunSummary run(EngineOptions o, std::function<void(RunEngine&, std::uint64_t)> at_sample = {}) {
    RunEngine* self = nullptr;
    if (at_sample) o.after_sample = [&](double, std::uint64_t k) { at_sample(*self, k); };
    RunEngine engine(plan, {chamber.get(), scanner.get(), nullptr}, clock, recorder, o);
    self = &engine;
    return engine.run();
  }
};

inline thermal::ChamberFaults outage(double from_s, double to_s) {
  thermal::ChamberFaults f;
  f.outages.push_back({from_s, to_s});
  return f;
}

}  // namespace ats::station::engine_bench
