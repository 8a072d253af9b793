// ramp_uniformity_bench — the cascade's figures on the chamber model of
// fixtures/rig/chamber.toml (the rig's physics), each against its target
// (issue #13), cascade vs plain air following measured in the same run:
//
//   rate error   max over devices and 5-min least-squares windows (stride 30 s)
//                from 5 min after the ramp start until the reference reaches the
//                target of |slope of the noise-free device temperature / R − 1|;
//                target ≤ 3 %. 1 °C/min, +20 → +70 °C, setpoint rate limit
//                5 °C/min (ramp_scenario.hpp); also shown at 3 °C/min, where the
//                best open-loop shape reaches 2.96 % (the air lead of ≈ 13 °C
//                takes 4.3 min to build): information, no target.
//   overshoot    max over devices of T − target after the ramp's end; ≤ 0.3 °C.
//   ramp time    segment start to the reference at the target, vs the
//                nominal |ΔT| / R of `ats profile show`; within 10 %. Also for
//                the short ramp of fixtures/plans/e2e-short.toml (+20 → +25 °C
//                at 2 °C/min, 2.5 min; followed here by a 30-min hold so the
//                overshoot is seen where the devices land).
//   start soak   a soak at +20 °C with the devices already there (the demo's
//                first segment: stable 0.05 °C/min for 600 s): time to stable
//                vs stable_for_s + the 120 s rate window; target ≤ that + one
//                control period (10 s).
// Time per iteration is the cost of simulating the profile (stepped clock).
#include "../tests/ramp_scenario.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/soak_rate.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>

namespace {
using namespace ats::thermal;

constexpr double kRateTargetFraction = 0.03;
constexpr double kOvershootTargetC = 0.3;
constexpr double kDurationTargetFraction = 0.10;
constexpr double kSettleAfterStartS = 300.0;

struct Figure {
  double rate_error = 0.0;  ///< fraction
  double overshoot_c = -INFINITY;
  double ramp_s = 0.0, nominal_s = 0.0;
  double soak_s = 0.0;      ///< first soak segment: start to soak_stable
  bool completed = false;
};

ChamberParams params() {
  auto p = load_chamber_params(std::string(ATS_SOURCE_DIR) + "/fixtures/rig/chamber.toml");
  if (!p) throw std::runtime_error(p.error().message);
  return p.value();
}

/// Runs `spec` on the model; the ramp is segment `ramp_index` (−1: none), the soak `soak_index`.
Figure simulate(const ProfileSpec& spec, const ThermalLimits& lim, ControlMode mode, double period_s, int ramp_index,
                int soak_index) {
  ChamberModel model(params());
  InProcessChamber chamber(model);
  SteppedClock clock(0.0, [&](double dt_s) { model.advance_s(dt_s); });
  auto tl = build_timeline(spec, lim);
  if (!tl) throw std::runtime_error(tl.error().message);
  RunnerConfig cfg;
  cfg.control.mode = mode;
  cfg.control_period_s = period_s;
  double soak_start_s = -1.0, soak_end_s = -1.0;
  ProfileRunner runner(chamber, clock, tl.value(), lim, cfg, {}, [&](const ThermalEvent& e) {
    if (e.kind == "soak_stable" && soak_end_s < 0) soak_end_s = e.time_s;
  });
  std::vector<std::vector<TimedTemp>> traces(static_cast<std::size_t>(model.device_count()));
  double ramp_start_s = -1.0, ramp_end_s = -1.0;
  while (runner.step() && clock.now_s() < 8 * 3600.0) {
    for (int i = 0; i < model.device_count(); ++i)
      traces[static_cast<std::size_t>(i)].push_back({clock.now_s(), model.device_temp_c(i)});
    const int seg = runner.state().segment_index;
    if (seg == ramp_index && ramp_start_s < 0) ramp_start_s = runner.state().time_s;
    if (seg == ramp_index + 1 && ramp_end_s < 0) ramp_end_s = runner.state().time_s;
    if (seg == soak_index && soak_start_s < 0) soak_start_s = runner.state().time_s;
  }
  Figure f;
  f.completed = runner.state().phase == RunPhase::completed;
  if (soak_index >= 0) f.soak_s = soak_end_s - soak_start_s;
  if (ramp_index < 0) return f;
  const auto& ramp = tl.value().segments[static_cast<std::size_t>(ramp_index)];
  f.nominal_s = ramp.nominal_duration_s;
  f.ramp_s = ramp_end_s - ramp_start_s;
  const double up = ramp.to_temp_c > ramp.from_temp_c ? 1.0 : -1.0;
  for (const auto& trace : traces) {
    for (const auto& p : trace)
      if (p.t_s >= ramp_end_s) f.overshoot_c = std::max(f.overshoot_c, up * (p.temp_c - ramp.to_temp_c));
    const auto u = rate_uniformity(trace, ramp.spec.rate_c_per_min, ramp_start_s + kSettleAfterStartS, ramp_end_s, 300.0, 30.0);
    if (u) f.rate_error = std::max(f.rate_error, u->max_error_fraction);
  }
  return f;
}

ProfileSpec short_ramp() {  // fixtures/plans/e2e-short.toml's ramp, then 30 min to see where the devices land
  ProfileSpec p;
  p.start_temp_c = 20.0;
  p.segments = {testing::ramp(25.0, 2.0), testing::hold(1800.0)};
  return p;
}
ThermalLimits e2e_limits() {  // fixtures/plans/e2e-short.toml and demo.toml air/DUT limits
  ThermalLimits l;
  l.max_air_temp_c = 75.0;
  l.max_dut_temp_c = 72.0;
  l.max_rate_c_per_min = 3.0;
  return l;
}
ProfileSpec start_soak() {  // fixtures/plans/demo.toml segment 1
  ProfileSpec p;
  p.start_temp_c = 20.0;
  p.segments = {testing::soak(20.0, 600.0, 3600.0)};
  return p;
}

std::map<std::string, Figure>& figures() {
  static std::map<std::string, Figure> f;
  return f;
}

void run_case(benchmark::State& state, const std::string& name, const ProfileSpec& spec, const ThermalLimits& lim,
              ControlMode mode, double period_s, int ramp_index, int soak_index) {
  Figure f;
  for (auto _ : state) benchmark::DoNotOptimize(f = simulate(spec, lim, mode, period_s, ramp_index, soak_index));
  figures()[name] = f;
  state.counters["rate_error_pct"] = 100.0 * f.rate_error;
  state.counters["overshoot_c"] = f.overshoot_c;
  state.counters["ramp_min"] = f.ramp_s / 60.0;
  state.counters["completed"] = f.completed ? 1.0 : 0.0;
}

ThermalLimits ramp_limits_at(double rate) {
  ThermalLimits l = testing::ramp_limits();
  l.max_rate_c_per_min = rate;
  return l;
}

void BM_Ramp_Cascade(benchmark::State& s) { run_case(s, "cascade", testing::ramp_20_to_70(), testing::ramp_limits(), ControlMode::cascade, 5.0, 0, -1); }
void BM_Ramp_AirFollowing(benchmark::State& s) { run_case(s, "air", testing::ramp_20_to_70(), testing::ramp_limits(), ControlMode::air_following, 5.0, 0, -1); }
void BM_Ramp_Cascade_SetpointRate3(benchmark::State& s) { run_case(s, "cascade3", testing::ramp_20_to_70(), ramp_limits_at(3.0), ControlMode::cascade, 5.0, 0, -1); }
void BM_ShortRamp_Cascade(benchmark::State& s) { run_case(s, "short", short_ramp(), e2e_limits(), ControlMode::cascade, 2.0, 0, -1); }
void BM_ShortRamp_AirFollowing(benchmark::State& s) { run_case(s, "short_air", short_ramp(), e2e_limits(), ControlMode::air_following, 2.0, 0, -1); }
void BM_StartSoak_Cascade(benchmark::State& s) { run_case(s, "soak", start_soak(), e2e_limits(), ControlMode::cascade, 10.0, -1, 0); }
void BM_StartSoak_AirFollowing(benchmark::State& s) { run_case(s, "soak_air", start_soak(), e2e_limits(), ControlMode::air_following, 10.0, -1, 0); }

BENCHMARK(BM_Ramp_Cascade)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ramp_AirFollowing)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ramp_Cascade_SetpointRate3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShortRamp_Cascade)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShortRamp_AirFollowing)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StartSoak_Cascade)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StartSoak_AirFollowing)->Unit(benchmark::kMillisecond);

const char* verdict(bool ok) { return ok ? "meets" : "MISSES"; }

void print_row(const char* what, const Figure& cas, const Figure& air, double cas_value, double air_value,
               const char* unit, double target, bool lower_is_better) {
  const bool ok = lower_is_better ? cas_value <= target : cas_value >= target;
  std::printf("  %-34s cascade %9.3f %-6s air following %9.3f %-6s target %s %.3g  %s\n", what, cas_value, unit,
              air_value, unit, lower_is_better ? "<=" : ">=", target, verdict(ok));
  (void)cas;
  (void)air;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  auto& f = figures();
  if (f.count("cascade") && f.count("air")) {
    const Figure &c = f["cascade"], &a = f["air"];
    std::printf("\n1 °C/min ramp +20 → +70 °C on fixtures/rig/chamber.toml (setpoint rate limit 5 °C/min), "
                "noise-free device temperatures, all devices:\n");
    print_row("rate error after the first 5 min", c, a, 100 * c.rate_error, 100 * a.rate_error, "%",
              100 * kRateTargetFraction, true);
    print_row("overshoot past +70 °C", c, a, c.overshoot_c, a.overshoot_c, "°C", kOvershootTargetC, true);
    print_row("ramp time / nominal 50 min - 1", c, a, 100 * (c.ramp_s / c.nominal_s - 1), 100 * (a.ramp_s / a.nominal_s - 1),
              "%", 100 * kDurationTargetFraction, true);
    std::printf("  cascade / air following rate-error ratio: %.3f\n", c.rate_error / a.rate_error);
  }
  if (f.count("cascade3"))
    std::printf("  (setpoint rate limit 3 °C/min: cascade rate error after 5 min %.2f %%, overshoot %.2f °C; "
                "physical bound of that limit: 2.96 %%)\n",
                100 * f["cascade3"].rate_error, f["cascade3"].overshoot_c);
  if (f.count("short") && f.count("short_air")) {
    const Figure &c = f["short"], &a = f["short_air"];
    std::printf("\nShort ramp +20 → +25 °C at 2 °C/min (fixtures/plans/e2e-short.toml, nominal %.1f min):\n", c.nominal_s / 60);
    print_row("ramp time / nominal - 1", c, a, 100 * (c.ramp_s / c.nominal_s - 1), 100 * (a.ramp_s / a.nominal_s - 1),
              "%", 100 * kDurationTargetFraction, true);
    print_row("overshoot past +25 °C", c, a, c.overshoot_c, a.overshoot_c, "°C", kOvershootTargetC, true);
  }
  if (f.count("soak") && f.count("soak_air")) {
    const Figure &c = f["soak"], &a = f["soak_air"];
    const double target_s = 600.0 + 120.0 + 10.0;
    std::printf("\nSoak at +20 °C with the devices already there (demo segment 1, stable_for_s 600 + 120 s rate window):\n");
    print_row("time to stable", c, a, c.soak_s, a.soak_s, "s", target_s, true);
  }
  return 0;
}
