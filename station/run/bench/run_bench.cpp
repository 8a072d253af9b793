// run_bench.cpp — run-engine figures (prints them; no pass/fail).
//
//  1. cycle: a 16-device, 8-hour profile sampled at 1 Hz on the virtual rig in
//     stepped time (in this process: rig servers on their threads, the engine
//     talking Modbus TCP and SCPI over ptys, samples into a SQLite store).
//     Prints wall time, samples/s and readings/s (target <= 30 s wall), and the
//     ratio against a baseline measured here: the same number of bare scans
//     (the SCPI protocol floor).
//  2. jitter: three sampling loops at 10 Hz side by side (phases 1/3 interval
//     apart) under a CPU load this bench creates (2 busy threads per core,
//     each streaming through its own 8 MiB): the baseline
//     std::this_thread::sleep_for(t_k - now) (a relative sleep, what
//     libstdc++'s sleep_until does), DeadlineScheduler on RealClock (absolute
//     clock_nanosleep), and the same after request_realtime_sampling()
//     (SCHED_FIFO, the production setting). Lateness p50 / p99 / max of each
//     (target p99 <= 1 ms) and the heap allocations made inside wait_next
//     (target 0: the sampling wait neither allocates nor does I/O).
//  3. drift: cumulative drift of the deadline grid after 10^7 intervals of
//     0.1 s (target 0) against accumulated `t += interval`.
//  4. scale: 64 devices x 24 h at 1 Hz on the stepped rig: wall time, memory
//     peak (the process's max RSS, rig included), database size (and bytes per
//     reading), against the same bare-scan baseline as the cycle.
//
// ATS_BENCH_CYCLE_HOURS overrides the 8 h (e.g. 0.5 for a quick look),
// ATS_BENCH_SCALE_HOURS the 24 h (0 skips the scale bench).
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
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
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

// Heap allocations made by the calling thread while its counter is armed
// (the jitter bench arms it around wait_next()).
namespace run_bench_alloc {
thread_local bool armed = false;
thread_local std::uint64_t count = 0;
}  // namespace run_bench_alloc

void* operator new(std::size_t n) {
  if (run_bench_alloc::armed) ++run_bench_alloc::count;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Scanner channel of the i-th signal: 101…140, 201…240, 301…340.
int bench_channel(int i) { return 100 * (1 + i / 40) + 1 + i % 40; }

/// `devices` devices at a fixed orientation, 1 Hz, `hours`: ramps at 1 °C/min
/// and holds. More than 16 devices integrate for 0.02 PLC (65 channels fit in
/// the 1 s interval); 16 use the 2 PLC the cycle figure has always used.
std::string cycle_plan_text(const fs::path& dir, int devices, double hours) {
  const bool fast = devices > 16;
  std::ostringstream t;
  t << "[station]\nid = \"TS-BENCH\"\noperator = \"bench\"\n"
    << "[chamber]\ntransport = \"tcp\"\nhost = \"127.0.0.1\"\nport = 15099\nregister_map = \"watlow-f4t\"\n"
    << "[scanner]\ndevice = \"" << (dir / "scanner").string() << "\"\nbaud = 115200\nnplc = "
    << (fast ? "0.02" : "2") << "\nmains_hz = 50\nsettle_ms = " << (fast ? "1" : "2") << "\n"
    << "channels = [";
  for (int i = 0; i < devices; ++i) t << bench_channel(i) << ", ";
  t << bench_channel(devices) << "]\nfixture_channel = " << bench_channel(devices) << "\n";
  for (int i = 0; i < devices; ++i)
    t << "[[devices]]\nserial = \"BENCH-" << (i + 1) << "\"\nmodel = \"QA-3000\"\nlot = \"L-BENCH\"\noutput_channel = "
      << bench_channel(i) << "\nload_ohm = 1000.0\n";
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

double load_average_1min() {
  double l[1] = {0.0};
  return ::getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

double env_or(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

/// `label`: "cycle" (16 devices, 8 h, target <= 30 s wall) or "scale".
void bench_cycle(const char* label, int devices, double hours) {
  std::string templ = (fs::temp_directory_path() / "ats-bench-XXXXXX").string();
  const fs::path dir = ::mkdtemp(templ.data());
  const fs::path plan_path = dir / "plan.toml";
  { std::ofstream(plan_path) << cycle_plan_text(dir, devices, hours); }
  auto loaded = station::load_plan(plan_path);
  if (!loaded.ok()) {
    std::printf("%s: plan refused: %s\n", label, station::format_plan_error(loaded.errors[0]).c_str());
    return;
  }
  const station::Plan& plan = *loaded.plan;
  station::RigOptions ro;
  ro.params_dir = station::default_rig_params_dir();
  ro.plan = plan;
  ro.port = 0;
  auto rig_r = station::VirtualRig::start(ro);
  if (!rig_r) {
    std::printf("%s: rig: %s\n", label, rig_r.error().message.c_str());
    return;
  }
  auto rig = std::move(rig_r).value();
  auto endpoint = thermal::parse_modbus_endpoint(rig->endpoints().chamber).value();
  station::StationLinks links;
  if (auto st = station::open_station_links(plan, station::ClockChoice::rig, endpoint, links); !st) {
    std::printf("%s: links: %s\n", label, st.error().message.c_str());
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
  std::error_code ec;
  const double db_bytes = static_cast<double>(fs::file_size(dir / "bench.db", ec));
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const double per_sample_s = wall_s / std::max<double>(1.0, static_cast<double>(sum.samples));
  std::printf("%s: %d devices, %.2f h profile at 1 Hz, stepped rig: %s after %.0f s simulated (load average %.2f)\n",
              label, devices, hours, std::string(station::to_string(sum.final_state)).c_str(), sum.run_time_s,
              load_average_1min());
  if (std::string(label) == "cycle")
    std::printf("cycle: wall %.2f s (target <= 30 s for 8 h), %.0f samples/s, %.0f readings/s, %llu samples, "
                "%llu missed deadlines, speed-up %.0fx real time\n",
                wall_s, sum.samples / wall_s, stats.committed_samples / wall_s,
                static_cast<unsigned long long>(sum.samples), static_cast<unsigned long long>(sum.missed_deadlines),
                sum.run_time_s / wall_s);
  else
    std::printf("%s: wall %.1f s, %.0f samples/s, %.0f readings/s, %llu samples, %llu readings, %llu missed "
                "deadlines, speed-up %.0fx real time; memory peak (max RSS, rig in-process) %.1f MiB; database "
                "%.1f MiB = %.1f bytes per reading\n",
                label, wall_s, sum.samples / wall_s, stats.committed_samples / wall_s,
                static_cast<unsigned long long>(sum.samples), static_cast<unsigned long long>(stats.committed_samples),
                static_cast<unsigned long long>(sum.missed_deadlines), sum.run_time_s / wall_s,
                static_cast<double>(ru.ru_maxrss) / 1024.0, db_bytes / (1024.0 * 1024.0),
                db_bytes / std::max<double>(1.0, static_cast<double>(stats.committed_samples)));
  std::printf("%s: baseline bare scan of %zu channels %.3f ms; engine per sample %.3f ms = %.2fx the bare scan\n",
              label, plan.scanner.channels.size(), scan_s * 1e3, per_sample_s * 1e3, per_sample_s / scan_s);
  rig->stop();
  fs::remove_all(dir, ec);
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Busy threads that keep every core runnable: arithmetic over a private
/// 8 MiB buffer (also evicts the samplers' cache lines).
class CpuLoad {
 public:
  explicit CpuLoad(unsigned threads) {
    for (unsigned i = 0; i < threads; ++i)
      workers_.emplace_back([this] {
        std::vector<std::uint64_t> buf(1u << 20, 1);
        std::uint64_t x = 1;
        while (!stop_.load(std::memory_order_relaxed))
          for (auto& v : buf) v = x = x * 6364136223846793005ULL + v;
        sink_.fetch_add(x, std::memory_order_relaxed);
      });
  }
  ~CpuLoad() {
    stop_ = true;
    for (auto& w : workers_) w.join();
  }
  unsigned size() const { return static_cast<unsigned>(workers_.size()); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sink_{0};
  std::vector<std::thread> workers_;
};

struct LatenessRun {
  std::vector<double> late_s;
  std::uint64_t allocations = 0;  // inside the waits
  std::string note;
};

void print_lateness(const char* name, const LatenessRun& r, double baseline_p99_s) {
  const double p99 = percentile(r.late_s, 0.99);
  std::printf("jitter: %-44s p50 %.3f ms, p99 %.3f ms, max %.3f ms (target p99 <= 1 ms; baseline/this p99 %.1fx); "
              "allocations in wait %llu\n",
              name, percentile(r.late_s, 0.5) * 1e3, p99 * 1e3,
              *std::max_element(r.late_s.begin(), r.late_s.end()) * 1e3, baseline_p99_s / std::max(1e-9, p99),
              static_cast<unsigned long long>(r.allocations));
}

void bench_jitter() {
  constexpr double kInterval_s = 0.1;  // 10 Hz
  const int ticks = static_cast<int>(env_or("ATS_BENCH_JITTER_TICKS", 300));
  thermal::RealClock clock;
  const double t0_s = clock.now_s() + 0.5;  // the load is running by then
  CpuLoad load(2 * std::max(1u, std::thread::hardware_concurrency()));

  // The three loops sample the same grid shifted by a third of an interval
  // each, so they never wake at the same instant and compete with each other.
  auto scheduled = [&](double phase_s, bool realtime) {
    LatenessRun r;
    r.late_s.reserve(static_cast<std::size_t>(ticks));
    if (realtime) r.note = station::request_realtime_sampling().note;
    station::DeadlineScheduler s(clock, t0_s + phase_s, kInterval_s);
    for (int k = 0; k < ticks; ++k) {
      run_bench_alloc::armed = true;
      const station::Tick t = s.wait_next();
      run_bench_alloc::armed = false;
      r.late_s.push_back(t.lateness_s);
    }
    r.allocations = run_bench_alloc::count;
    return r;
  };
  auto relative = [&](double phase_s) {  // the baseline
    LatenessRun r;
    r.late_s.reserve(static_cast<std::size_t>(ticks));
    for (int k = 0; k < ticks; ++k) {
      const double deadline_s = t0_s + phase_s + k * kInterval_s;
      run_bench_alloc::armed = true;
      const double wait_s = deadline_s - clock.now_s();
      if (wait_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
      run_bench_alloc::armed = false;
      r.late_s.push_back(std::max(0.0, clock.now_s() - deadline_s));
    }
    r.allocations = run_bench_alloc::count;
    return r;
  };
  LatenessRun base, abs, rt;
  {
    std::thread a([&] { base = relative(0.0); });
    std::thread b([&] { abs = scheduled(kInterval_s / 3, false); });
    std::thread c([&] { rt = scheduled(2 * kInterval_s / 3, true); });
    a.join();
    b.join();
    c.join();
  }
  std::printf("jitter: 10 Hz, %d ticks each, 3 loops side by side under %u busy threads on %u cores "
              "(load average %.2f); %s\n",
              ticks, load.size(), std::thread::hardware_concurrency(), load_average_1min(), rt.note.c_str());
  const double base_p99 = percentile(base.late_s, 0.99);
  print_lateness("baseline sleep_for(t_k - now):", base, base_p99);
  print_lateness("DeadlineScheduler, absolute sleep:", abs, base_p99);
  print_lateness("DeadlineScheduler, absolute + SCHED_FIFO:", rt, base_p99);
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
  bench_cycle("cycle", 16, env_or("ATS_BENCH_CYCLE_HOURS", 8.0));
  if (const double h = env_or("ATS_BENCH_SCALE_HOURS", 24.0); h > 0) bench_cycle("scale", 64, h);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
