// ramp_uniformity_bench — how uniform is the devices' rate in a 1 °C/min ramp
// from +20 to +70 °C, cascade vs plain air following (the baseline, measured in
// the same run), on the chamber model of fixtures/rig/chamber.toml.
//
// Figure: max over the devices and over 5-min windows (stride 30 s, from 10 min
// after the ramp start to the moment the reference reaches +70 °C) of
// |least-squares slope of the noise-free device temperature / 1 °C/min − 1|, in %.
// Counters: max_rate_error_pct, min/max_rate_c_per_min, ramp_duration_min, and for
// cascade error_ratio_vs_air_following (< 1: better than the baseline).
// Time per iteration is the cost of simulating the whole profile (stepped clock).
#include "../tests/ramp_scenario.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/soak_rate.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace {
using namespace ats::thermal;

struct Figure {
  double max_error = 0.0;
  double min_rate = 1e9, max_rate = -1e9;
  double ramp_s = 0.0;
  bool completed = false;
};

Figure simulate(ControlMode mode) {
  auto params = load_chamber_params(std::string(ATS_SOURCE_DIR) + "/fixtures/rig/chamber.toml");
  if (!params) throw std::runtime_error(params.error().message);
  ChamberModel model(params.value());
  InProcessChamber chamber(model);
  SteppedClock clock(0.0, [&](double dt_s) { model.advance_s(dt_s); });

  const ThermalLimits lim = ::ats::thermal::testing::ramp_limits();
  const ProfileSpec spec = ::ats::thermal::testing::ramp_20_to_70();
  auto tl = build_timeline(spec, lim);
  if (!tl) throw std::runtime_error(tl.error().message);

  RunnerConfig cfg;
  cfg.control.mode = mode;
  ProfileRunner runner(chamber, clock, tl.value(), lim, cfg);
  std::vector<std::vector<TimedTemp>> traces(static_cast<std::size_t>(model.device_count()));
  double ramp_start_s = -1.0, ramp_end_s = -1.0;
  while (runner.step() && clock.now_s() < 8 * 3600.0) {
    for (int i = 0; i < model.device_count(); ++i)
      traces[static_cast<std::size_t>(i)].push_back({clock.now_s(), model.device_temp_c(i)});
    if (runner.state().segment_index == 0 && ramp_start_s < 0) ramp_start_s = runner.state().time_s;
    if (runner.state().segment_index == 1 && ramp_end_s < 0) ramp_end_s = runner.state().time_s;
  }
  Figure f;
  f.completed = runner.state().phase == RunPhase::completed;
  f.ramp_s = ramp_end_s - ramp_start_s;
  for (const auto& trace : traces) {
    const auto u = rate_uniformity(trace, 1.0, ramp_start_s + 600.0, ramp_end_s, 300.0, 30.0);
    if (!u) throw std::runtime_error("no rate window fits the ramp");
    f.max_error = std::max(f.max_error, u->max_error_fraction);
    f.min_rate = std::min(f.min_rate, u->min_rate_c_per_min);
    f.max_rate = std::max(f.max_rate, u->max_rate_c_per_min);
  }
  return f;
}

std::map<int, Figure>& figures() {
  static std::map<int, Figure> f;
  return f;
}

void report(benchmark::State& state, const Figure& f) {
  state.counters["max_rate_error_pct"] = 100.0 * f.max_error;
  state.counters["min_rate_c_per_min"] = f.min_rate;
  state.counters["max_rate_c_per_min"] = f.max_rate;
  state.counters["ramp_duration_min"] = f.ramp_s / 60.0;
  state.counters["completed"] = f.completed ? 1.0 : 0.0;
}

void BM_RampUniformity_AirFollowing(benchmark::State& state) {
  Figure f;
  for (auto _ : state) benchmark::DoNotOptimize(f = simulate(ControlMode::air_following));
  figures()[0] = f;
  report(state, f);
}

void BM_RampUniformity_Cascade(benchmark::State& state) {
  Figure f;
  for (auto _ : state) benchmark::DoNotOptimize(f = simulate(ControlMode::cascade));
  figures()[1] = f;
  report(state, f);
  if (!figures().count(0)) figures()[0] = simulate(ControlMode::air_following);  // baseline, same run
  state.counters["error_ratio_vs_air_following"] = f.max_error / figures()[0].max_error;
}

BENCHMARK(BM_RampUniformity_AirFollowing)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RampUniformity_Cascade)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (figures().count(0) && figures().count(1)) {
    const Figure& air = figures()[0];
    const Figure& cas = figures()[1];
    std::printf("\n1 °C/min ramp +20 → +70 °C on fixtures/rig/chamber.toml, device rate after the first 10 min\n"
                "(5-min least-squares windows on the noise-free device temperatures, all devices):\n");
    std::printf("  %-15s max error %6.2f %%   rate %.4f .. %.4f °C/min   ramp %.1f min\n", "air following",
                100 * air.max_error, air.min_rate, air.max_rate, air.ramp_s / 60.0);
    std::printf("  %-15s max error %6.2f %%   rate %.4f .. %.4f °C/min   ramp %.1f min\n", "cascade",
                100 * cas.max_error, cas.min_rate, cas.max_rate, cas.ramp_s / 60.0);
    std::printf("  cascade / air following error ratio: %.3f (requirement: cascade within 3 %%)\n",
                cas.max_error / air.max_error);
  }
  return 0;
}
