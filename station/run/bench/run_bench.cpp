// run_bench.cpp — run-engine figures (prints them; no pass/fail).
//
//  1. cycle: a 16-device, 8-hour profile sampled at 1 Hz on the virtual rig in
//     stepped time (in this process: rig servers on their threads, the engine
//     talking Modbus TCP and SCPI over ptys, samples into a SQLite store).
//     Prints wall time, samples/s and readings/s (target <= 30 s wall), and the
//     ratio against a baseline measured here: the same number of bare scans
//     (the SCPI protocol floor).
//  2. jitter: DeadlineScheduler on RealClock at 10 Hz; lateness p50 / p99
//     (target p99 <= 1 ms), against a naive sleep_for(interval) loop.
//  3. drift: cumulative drift of the deadline grid after 10^7 intervals of
//     0.1 s (target 0) against accumulated `t += interval`.
//
// ATS_BENCH_CYCLE_HOURS overrides the 8 h (e.g. 0.5 for a quick look).
#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/run/deadline.hpp"
#include "ats/station/run/engine.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/rig/rig.hpp"
#include "ats/station/run/run_db.hpp"
#include "ats/station/run/run_sample.hpp"
#include "ats/station/run/run_session.hpp"
#include "ats/thermal/clocks.hpp"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace ats;

namespace {

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// 16 devices at a fixed orientation, 1 Hz, 8 h: ramps at 1 °C/min and holds.
std::string cycle_plan_text(const fs::path& dir, double hours) {
  std::ostringstream t;
  t << "[station]\nid = \"TS-BENCH\"\noperator = \"bench\"\n"
    << "[chamber]\ntransport = \"tcp\"\nhost = \"127.0.0.1\"\nport = 15099\nregister_map = \"watlow-f4t\"\n"
    << "[scanner]\ndevice = \"" << (dir / "scanner").string() << "\"\nbaud = 115200\nnplc = 2\nmains_hz = 50\nsettle_ms = 2\n"
    << "channels = [";
  for (int i = 0; i < 16; ++i) t << (101 + i) << ", ";
  t << "117]\nfixture_channel = 117\n";
  for (int i = 0; i < 16; ++i)
    t << "[[devices]]\nserial = \"BENCH-" << (i + 1) << "\"\nmodel = \"QA-3000\"\nlot = \"L-BENCH\"\noutput_channel = "
      << (101 + i) << "\nload_ohm = 1000.0\n";
  // Ramps and holds of 50 + 60 + 110 + 60 + 60 min = 340 min; a last hold fills up to `hours`.
  const double last_hold_s = std::max(60.0, hours * 3600.0 - 340.0 * 60.0);
  const bool short_run = hours * 3600.0 < 340.0 * 60.0;
  t << "[profile]\nstart_temp_c = 20\n";
  if (short_run) {
    t << "[[profile.segments]]\nkind = \"hold\"\nduration_s = " << hours * 3600.0 << "\n";
  } else {
    t << "[[profile.segments]]\nkind = \"ramp\"\ntarget_c = 70\nrate_c_per_min = 1.0\n"
      << "[[profile.segments]]\nkind = \"hold\"\nduration_s = 3600\n"
      << "[[profile.segments]]\nkind = \"ramp\"\ntarget_c = -40\nrate_c_per_min = 1.0\n"
      << "[[profile.segments]]\nkind = \"hold\"\nduration_s = 3600\n"
      << "[[profile.segments]]\nkind = \"ramp\"\ntarget_c = 20\nrate_c_per_min = 1.0\n"
      << "[[profile.segments]]\nkind = \"hold\"\nduration_s = " << last_hold_s << "\n";
  }
  t << "[sampling]\ninterval_s = 1\n[control]\nmode = \"cascade\"\n"
    << "[limits]\nmin_air_temp_c = -45\nmax_air_temp_c = 75\nmin_dut_temp_c = -42\nmax_dut_temp_c = 72\n"
    << "max_rate_c_per_min = 3.0\nmax_air_dut_diff_c = 15\n";
  return t.str();
}

void bench_cycle() {
  const char* env = std::getenv("ATS_BENCH_CYCLE_HOURS");
  const double hours = env ? std::atof(env) : 8.0;
  std::string templ = (fs::temp_directory_path() / "ats-bench-XXXXXX").string();
  const fs::path dir = ::mkdtemp(templ.data());
  const fs::path plan_path = dir / "plan.toml";
  { std::ofstream(plan_path) << cycle_plan_text(dir, hours); }
  auto loaded = station::load_plan(plan_path);
  if (!loaded.ok()) {
    std::printf("cycle: plan refused: %s\n", station::format_plan_error(loaded.errors[0]).c_str());
    return;
  }
  const station::Plan& plan = *loaded.plan;
  station::RigOptions ro;
  ro.params_dir = station::default_rig_params_dir();
  ro.plan = plan;
  ro.port = 0;
  auto rig_r = station::VirtualRig::start(ro);
  if (!rig_r) {
    std::printf("cycle: rig: %s\n", rig_r.error().message.c_str());
    return;
  }
  auto rig = std::move(rig_r).value();
  auto endpoint = thermal::parse_modbus_endpoint(rig->endpoints().chamber).value();
  station::StationLinks links;
  if (auto st = station::open_station_links(plan, station::ClockChoice::rig, endpoint, links); !st) {
    std::printf("cycle: links: %s\n", st.error().message.c_str());
    return;
  }

  // Baseline: bare scans over the same pty (the protocol floor per sample).
  constexpr int kBaselineScans = 2000;
  (void)links.scanner->configure(station::Sampler::scan_config(plan));
  const double b0 = wall_now_s();
  for (int i = 0; i < kBaselineScans; ++i) (void)links.scanner->scan();
  const double scan_s = (wall_now_s() - b0) / kBaselineScans;

  auto database = db::Database::open(dir / "bench.db");
  db::NewRun nr;
  nr.station = plan.station_id;
  nr.plan_toml = plan.source_text;
  auto ref = db::create_run(database.value(), nr).value();
  auto ids = station::register_run_devices(database.value(), ref.id, plan).value();
  auto writer = db::SampleWriter::open(dir / "bench.db").value();
  station::DbRunRecorder recorder(plan, database.value(), *writer, ref.id, ids);
  station::EngineOptions eo;
  eo.run_id = ref.guid;
  eo.wait_slice_s = links.wait_slice_s;
  eo.epoch_s = links.clock->now_s();
  station::RunEngine engine(plan, {links.chamber.get(), links.scanner.get(), nullptr}, *links.clock, recorder, eo);
  const double w0 = wall_now_s();
  const station::RunSummary sum = engine.run();
  const double wall_s = wall_now_s() - w0;
  (void)writer->close();
  const auto stats = writer->stats();
  std::printf("cycle: 16 devices, %.2f h profile at 1 Hz, stepped rig: %s after %.0f s simulated\n", hours,
              std::string(station::to_string(sum.final_state)).c_str(), sum.run_time_s);
  std::printf("cycle: wall %.2f s (target <= 30 s for 8 h), %.0f samples/s, %.0f readings/s, %llu samples, "
              "%llu missed deadlines, speed-up %.0fx real time\n",
              wall_s, sum.samples / wall_s, stats.committed_samples / wall_s,
              static_cast<unsigned long long>(sum.samples), static_cast<unsigned long long>(sum.missed_deadlines),
              sum.run_time_s / wall_s);
  std::printf("cycle: baseline bare scan %.3f ms; engine per sample %.3f ms = %.2fx the bare scan\n", scan_s * 1e3,
              wall_s / std::max<double>(1.0, sum.samples) * 1e3,
              wall_s / std::max<double>(1.0, sum.samples) / scan_s);
  rig->stop();
  std::error_code ec;
  fs::remove_all(dir, ec);
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void bench_jitter() {
  constexpr double kInterval_s = 0.1;  // 10 Hz
  constexpr int kTicks = 200;          // 20 s of real time
  thermal::RealClock clock;
  station::DeadlineScheduler s(clock, clock.now_s() + kInterval_s, kInterval_s);
  std::vector<double> late;
  for (int k = 0; k < kTicks; ++k) late.push_back(s.wait_next().lateness_s);
  const double grid_drift_s = clock.now_s() - s.deadline_s(kTicks - 1);

  // Baseline: sleep_for(interval) after each "sample".
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> naive_late;
  for (int k = 1; k <= kTicks; ++k) {
    std::this_thread::sleep_for(std::chrono::duration<double>(kInterval_s));
    const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    naive_late.push_back(since - k * kInterval_s);
  }
  std::printf("jitter: 10 Hz on RealClock, %d ticks: lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms "
              "(target p99 <= 1 ms); drift at the end %.3f ms\n",
              kTicks, percentile(late, 0.5) * 1e3, percentile(late, 0.99) * 1e3, s.max_lateness_s() * 1e3,
              grid_drift_s * 1e3);
  std::printf("jitter: baseline sleep_for loop: drift after %d ticks %.3f ms (deadline grid: %.3f ms, ratio %.1fx)\n",
              kTicks, naive_late.back() * 1e3, late.back() * 1e3,
              naive_late.back() / std::max(1e-9, late.back()));
}

void bench_drift() {
  constexpr double kInterval_s = 0.1;
  constexpr std::uint64_t kTicks = 10'000'000;  // 11.6 days at 10 Hz
  thermal::SteppedClock clock;
  station::DeadlineScheduler s(clock, 0.0, kInterval_s);
  double accumulated = 0.0;
  station::Tick last;
  for (std::uint64_t k = 0; k < kTicks; ++k) {
    last = s.wait_next();
    if (k > 0) accumulated += kInterval_s;
  }
  const double exact = static_cast<double>(kTicks - 1) * kInterval_s;
  std::printf("drift: %llu intervals of 0.1 s on a stepped clock: grid drift %.3e s (target 0), "
              "accumulated t += interval drift %.3e s\n",
              static_cast<unsigned long long>(kTicks), last.deadline_s - exact, accumulated - exact);
}

// A microbenchmark of the formatting path the status line takes every sample.
void BM_ProgressJson(benchmark::State& state) {
  station::ProgressSnapshot p;
  p.state = "running";
  p.air_temp_c = 45.2;
  for (auto _ : state) benchmark::DoNotOptimize(station::format_progress_json(p));
}
BENCHMARK(BM_ProgressJson);

}  // namespace

int main(int argc, char** argv) {
  bench_drift();
  bench_jitter();
  bench_cycle();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
