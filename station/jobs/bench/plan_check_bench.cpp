// plan_check_bench.cpp — time of `ats plan check` for the demo plan with 16 devices
// (fixtures/plans/demo-16.toml; target: under one second), against a baseline measured in
// the same run: simulating the plan's timeline alone (chamber model + profile runner in
// stepped time), which every plan check does once. Also the covariance analysis of one
// device group alone, and one fit of a data set of the same size (what the analysis
// predicts), for scale.
#include "ats/fit/thermal_fit.hpp"
#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/thermal/chamber_params.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

namespace {

using namespace ats;

constexpr int kRepeats = 5;  // best of 5: the machine is shared, the minimum is the cost
const std::string kSource = ATS_SOURCE_DIR;

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

template <class F>
double best_of(F&& f) {
  double best = 1e300;
  for (int i = 0; i < kRepeats; ++i) {
    const double t0 = now_s();
    f();
    best = std::min(best, now_s() - t0);
  }
  return best;
}

void bench_plan_check() {
  auto loaded = station::load_plan(kSource + "/fixtures/plans/demo-16.toml");
  if (!loaded.ok()) {
    std::printf("plan check: demo-16.toml refused: %s\n", station::format_plan_error(loaded.errors[0]).c_str());
    return;
  }
  const station::Plan& plan = *loaded.plan;
  auto chamber = thermal::load_chamber_params(kSource + "/fixtures/rig/chamber.toml");
  auto devices = station::load_devices_toml(kSource + "/fixtures/rig/devices.toml");
  if (!chamber || !devices) return;

  std::size_t groups = 0;
  int readings = 0;
  const double check_s = best_of([&] {
    auto r = station::check_plan_covariance(plan);
    if (!r) std::printf("plan check failed: %s\n", r.error().message.c_str());
    else groups = r.value().groups.size(), readings = r.value().groups.front().covariance.n_samples;
  });
  station::PlanTrajectory tr;
  const double timeline_s = best_of([&] { tr = station::simulate_plan_trajectory(plan, chamber.value()).value(); });

  const auto& dev = devices.value().devices.front();
  const auto samples = station::predicted_samples(plan, tr, 0, dev).value();
  const auto options = station::plan_check_fit_options(plan);
  const double covariance_s = best_of([&] {
    auto c = fit::predict_plan_covariance(samples, station::nominal_of(dev), fit::PlanNoise{}, options);
    benchmark::DoNotOptimize(c);
  });
  // One fit of a simulated run of the same plan and size.
  fit::FitDataset data;
  station::SimAccelerometer acc(dev);
  acc.start_run(0);
  for (auto s : samples) {
    s.output = acc.output_ma(s.time_s, s.case_temp_c, s.input_g, s.pendulous_g, s.output_axis_g);
    s.device_temp_c = acc.internal_temp_c(s.time_s, s.case_temp_c);
    data.samples.push_back(s);
  }
  std::string fit_status = "ok";
  const double fit_s = best_of([&] {
    auto f = fit::fit_thermal_model(data, options);
    if (!f) fit_status = "FAILED: " + f.error().message;
  });

  std::printf("plan check: demo-16.toml, %d devices in %zu group(s), %.2f h simulated, %d readings per device\n",
              static_cast<int>(plan.devices.size()), groups, tr.duration_s / 3600.0, readings);
  std::printf("plan check: total %.1f ms (target < 1000 ms), best of %d\n", check_s * 1e3, kRepeats);
  std::printf("plan check: baseline timeline simulation alone %.1f ms; check = %.2fx the timeline\n",
              timeline_s * 1e3, check_s / timeline_s);
  std::printf("plan check: covariance of one group %.2f ms; one fit of the same data %.1f ms (%.1fx the covariance, fit %s)\n",
              covariance_s * 1e3, fit_s * 1e3, fit_s / covariance_s, fit_status.c_str());
}

// Microbenchmark: the covariance analysis of one device group of the demo-16 plan.
void BM_PlanCovarianceOneGroup(benchmark::State& state) {
  auto loaded = station::load_plan(kSource + "/fixtures/plans/demo-16.toml");
  auto chamber = thermal::load_chamber_params(kSource + "/fixtures/rig/chamber.toml");
  auto devices = station::load_devices_toml(kSource + "/fixtures/rig/devices.toml");
  if (!loaded.ok() || !chamber || !devices) {
    state.SkipWithError("fixtures");
    return;
  }
  const auto tr = station::simulate_plan_trajectory(*loaded.plan, chamber.value()).value();
  const auto& dev = devices.value().devices.front();
  const auto samples = station::predicted_samples(*loaded.plan, tr, 0, dev).value();
  const auto options = station::plan_check_fit_options(*loaded.plan);
  for (auto _ : state)
    benchmark::DoNotOptimize(fit::predict_plan_covariance(samples, station::nominal_of(dev), fit::PlanNoise{}, options));
}
BENCHMARK(BM_PlanCovarianceOneGroup)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  bench_plan_check();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
