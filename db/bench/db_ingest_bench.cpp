// db_ingest_bench.cpp — sustained sample ingestion through SampleWriter versus
// raw SQLite prepared single-row INSERTs in one transaction (the baseline),
// both into the real schema on a fresh file made by Database::open (16 KiB
// pages, WAL, synchronous=NORMAL) with the SAME page cache as the writer's
// connection (WriterOptions::cache_kib), so the baseline gets every pragma the
// writer gets.
//
// Each iteration starts from a fresh file and measures, with the wall clock:
//   writer:   stream = push() N samples one by one from this thread + flush()
//             (every sample committed in the WAL; the writer's helper thread
//             checkpoints concurrently); close = close(): the connections
//             close, checkpointing the rest of the WAL into the file + fsync.
//   baseline: stream = BEGIN; N x (bind 13 columns, step, reset); COMMIT
//             (auto-checkpoint off, so the copy is not hidden inside COMMIT);
//             close = sqlite3_close: checkpoints the whole WAL + fsync.
// The Google Benchmark time is the STREAM time ("samples_per_s" = streaming
// rate); counters close_ms and e2e_per_s (N / (stream + close)) give the rest.
// Also: push latency p50/p99/max (every 16th push timed on its own), samples
// per CPU-second of the whole process, and the load average.
// Targets (issue #2): writer >= 1e6 samples/s and >= 0.5 x baseline.
#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"

#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ats::db::RowId;
using ats::db::Sample;
using Clock = std::chrono::steady_clock;

constexpr int kDevices = 8;                 // a typical fixture holds 8 instruments
constexpr std::int64_t kSamples = 1'000'000;
constexpr std::int64_t kLatencyEvery = 16;  // time every 16th push on its own

// CPU time per thread name of this process, s, from /proc/self/task/*/schedstat
// (first field: ns on a CPU). The writer names its threads "ats-db-writer" and
// "ats-db-ckpt"; the producer is the main thread.
std::map<std::string, double> thread_cpu_s() {
  std::map<std::string, double> out;
  for (const auto& task : fs::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::ifstream sched(task.path() / "schedstat");
    std::string name;
    double ns = 0.0;
    if (std::getline(comm, name) && (sched >> ns)) {
      if (task.path().filename() == std::to_string(::getpid())) name = "producer";
      out[name] += 1e-9 * ns;
    }
  }
  return out;
}

struct Figures {
  std::map<std::string, double> stream_thread_cpu_s;  // summed over iterations
  double stream_s = 0.0;  // summed over iterations
  double close_s = 0.0;
  double cpu_s = 0.0;
  std::int64_t samples = 0;
  std::vector<double> push_ns;  // writer only
  double stream_rate() const { return stream_s > 0 ? samples / stream_s : 0.0; }
  double e2e_rate() const { return stream_s + close_s > 0 ? samples / (stream_s + close_s) : 0.0; }
  double close_ms() const { return samples > 0 ? 1e3 * close_s * kSamples / samples : 0.0; }
};
Figures g_writer;
Figures g_baseline;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// CPU time of the whole process (all threads: producer, writer, checkpointer), s.
double process_cpu_s() {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Fixture {
  fs::path path;
  RowId run_id = 0;
  RowId device_ids[kDevices]{};
};

Fixture fresh_database(const char* name) {
  Fixture f;
  f.path = fs::temp_directory_path() / ("ats_db_bench_" + std::to_string(::getpid())) / name;
  fs::remove_all(f.path.parent_path());
  auto db = ats::db::Database::open(f.path);
  if (!db) throw std::runtime_error(db.error().message);
  ats::db::NewRun nr;
  nr.station = "bench";
  nr.operator_name = "bench";
  auto run = ats::db::create_run(db.value(), nr);
  if (!run) throw std::runtime_error(run.error().message);
  f.run_id = run.value().id;
  for (int d = 0; d < kDevices; ++d) {
    auto id = ats::db::upsert_device(db.value(), {"SN" + std::to_string(d), "Q-FLEX", "LOT1"});
    if (!id) throw std::runtime_error(id.error().message);
    f.device_ids[d] = id.value();
    if (auto s = ats::db::add_run_device(db.value(), {f.run_id, id.value(), d, 101 + d, 1000.0}); !s) {
      throw std::runtime_error(s.error().message);
    }
  }
  return f;
}

// A plausible reading: 10 s sampling, ramp at 1 degC/min, ~1.3 V output.
// Both benchmarks update one Sample in place with this, so they generate rows
// at the same cost.
void next_sample(const Fixture& f, std::int64_t i, Sample& s) {
  s.run_id = f.run_id;
  s.seq = i;
  s.device_id = f.device_ids[i % kDevices];
  s.time_s = 10.0 * static_cast<double>(i / kDevices);
  s.cycle = static_cast<std::int32_t>(i / 400'000);
  s.segment = static_cast<std::int32_t>(i / 50'000);
  s.setpoint_c = 20.0 + s.time_s / 60.0;
  s.air_temp_c = s.setpoint_c - 0.3;
  s.fixture_temp_c = s.setpoint_c - 1.1;
  s.dut_temp_c = s.setpoint_c - 1.3;
  s.position_deg = 0.0;
  s.raw_value = 1.3 + 1e-6 * static_cast<double>(i % 997);
}

void BM_WriterIngest(benchmark::State& state) {
  Figures& g = g_writer;
  for (auto _ : state) {
    Fixture f = fresh_database("writer.db");
    auto w = ats::db::SampleWriter::open(f.path);
    if (!w) {
      state.SkipWithError(w.error().message.c_str());
      return;
    }
    Sample s;
    s.raw_unit = "V";
    const auto threads0 = thread_cpu_s();
    const double cpu0 = process_cpu_s();
    const auto t0 = Clock::now();
    for (std::int64_t i = 0; i < kSamples; ++i) {
      next_sample(f, i, s);
      if (i % kLatencyEvery == 0) {
        const auto p0 = Clock::now();
        w.value()->push(s);
        g.push_ns.push_back(1e9 * seconds(Clock::now() - p0));
      } else {
        w.value()->push(s);
      }
    }
    const auto st_flush = w.value()->flush();
    const auto t_flushed = Clock::now();
    for (const auto& [name, cpu_s] : thread_cpu_s()) {
      g.stream_thread_cpu_s[name] += cpu_s - (threads0.contains(name) ? threads0.at(name) : 0.0);
    }
    const auto stats = w.value()->stats();
    const auto st_close = w.value()->close();
    w.value().reset();
    const auto t1 = Clock::now();
    g.cpu_s += process_cpu_s() - cpu0;
    if (!st_flush || !st_close || stats.committed_samples != static_cast<std::uint64_t>(kSamples)) {
      state.SkipWithError("writer failed or lost samples");
      return;
    }
    state.SetIterationTime(seconds(t_flushed - t0));
    g.stream_s += seconds(t_flushed - t0);
    g.close_s += seconds(t1 - t_flushed);
    g.samples += kSamples;
    state.counters["commits"] = static_cast<double>(stats.commits);
    state.counters["checkpoints"] = static_cast<double>(stats.checkpoints);
    state.counters["max_pending"] = static_cast<double>(stats.max_pending_samples);
    fs::remove_all(f.path.parent_path());
  }
  state.SetItemsProcessed(g.samples);
  state.counters["close_ms"] = g.close_ms();
  state.counters["e2e_per_s"] = g.e2e_rate();
}

void BM_RawSqliteBaseline(benchmark::State& state) {
  Figures& g = g_baseline;
  for (auto _ : state) {
    Fixture f = fresh_database("baseline.db");
    ats::db::OpenOptions oo;
    oo.cache_kib = ats::db::WriterOptions{}.cache_kib;  // same cache as the writer's connection
    auto opened = ats::db::Database::open(f.path, oo);
    if (!opened) {
      state.SkipWithError(opened.error().message.c_str());
      return;
    }
    std::optional<ats::db::Database> db(std::move(opened.value()));
    sqlite3* h = db->handle();
    sqlite3_exec(h, "PRAGMA wal_autocheckpoint=0", nullptr, nullptr, nullptr);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v3(h,
                       "INSERT INTO samples(run_id, seq, device_id, time_s, cycle, segment, setpoint_c, "
                       "air_temp_c, fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit) "
                       "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)",
                       -1, SQLITE_PREPARE_PERSISTENT, &st, nullptr);
    Sample s;
    s.raw_unit = "V";
    const auto threads0 = thread_cpu_s();
    const double cpu0 = process_cpu_s();
    const auto t0 = Clock::now();
    sqlite3_exec(h, "BEGIN", nullptr, nullptr, nullptr);
    for (std::int64_t i = 0; i < kSamples; ++i) {
      next_sample(f, i, s);
      sqlite3_bind_int64(st, 1, s.run_id);
      sqlite3_bind_int64(st, 2, s.seq);
      sqlite3_bind_int64(st, 3, s.device_id);
      sqlite3_bind_double(st, 4, s.time_s);
      sqlite3_bind_int(st, 5, s.cycle);
      sqlite3_bind_int(st, 6, s.segment);
      sqlite3_bind_double(st, 7, s.setpoint_c);
      sqlite3_bind_double(st, 8, s.air_temp_c);
      sqlite3_bind_double(st, 9, *s.fixture_temp_c);
      sqlite3_bind_double(st, 10, *s.dut_temp_c);
      sqlite3_bind_double(st, 11, s.position_deg);
      sqlite3_bind_double(st, 12, s.raw_value);
      sqlite3_bind_text(st, 13, s.raw_unit.data(), static_cast<int>(s.raw_unit.size()), SQLITE_STATIC);
      if (sqlite3_step(st) != SQLITE_DONE) {
        state.SkipWithError(sqlite3_errmsg(h));
        return;
      }
      sqlite3_reset(st);
    }
    if (sqlite3_exec(h, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
      state.SkipWithError(sqlite3_errmsg(h));
      return;
    }
    const auto t_committed = Clock::now();
    g.stream_thread_cpu_s["producer"] += thread_cpu_s().at("producer") - threads0.at("producer");
    sqlite3_finalize(st);
    db.reset();  // close: checkpoints the WAL into the file
    const auto t1 = Clock::now();
    g.cpu_s += process_cpu_s() - cpu0;
    state.SetIterationTime(seconds(t_committed - t0));
    g.stream_s += seconds(t_committed - t0);
    g.close_s += seconds(t1 - t_committed);
    g.samples += kSamples;
    fs::remove_all(f.path.parent_path());
  }
  state.SetItemsProcessed(g.samples);
  state.counters["close_ms"] = g.close_ms();
  state.counters["e2e_per_s"] = g.e2e_rate();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

const char* verdict(bool ok) { return ok ? "met" : "NOT met"; }

}  // namespace

BENCHMARK(BM_RawSqliteBaseline)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_WriterIngest)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const std::string load_before = load_average();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const Figures& w = g_writer;
  const Figures& b = g_baseline;
  std::printf("\nfile system: %s   load average before: %s   after: %s   (%ld cores)\n",
              fs::temp_directory_path().c_str(), load_before.c_str(), load_average().c_str(),
              ::sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("%-9s %16s %14s %18s %16s\n", "", "streaming /s", "close ms", "end-to-end /s",
              "per CPU-s");
  auto row = [](const char* name, const Figures& f) {
    std::printf("%-9s %16.0f %14.1f %18.0f %16.0f\n", name, f.stream_rate(), f.close_ms(),
                f.e2e_rate(), f.cpu_s > 0 ? f.samples / f.cpu_s : 0.0);
  };
  row("writer", w);
  row("baseline", b);
  std::printf("  streaming  = writer: push N + flush (all committed in the WAL); baseline: BEGIN..COMMIT\n"
              "  close ms   = per 1e6 samples: final checkpoint of the WAL into the file + fsync\n"
              "  end-to-end = N / (streaming + close)\n");
  if (b.stream_rate() > 0 && b.e2e_rate() > 0) {
    std::printf("ratio writer/baseline: streaming %.2f, end-to-end %.2f (target >= 0.5)\n",
                w.stream_rate() / b.stream_rate(), w.e2e_rate() / b.e2e_rate());
  }
  std::printf("target >= 1000000 samples/s: streaming %s, end-to-end %s\n",
              verdict(w.stream_rate() >= 1e6), verdict(w.e2e_rate() >= 1e6));
  // What the streaming rate would be if each thread had a core to itself: the
  // busiest thread's CPU time bounds it (2 cores here: producer + checkpointer
  // share one, the writer has the other).
  for (const auto* f : {&w, &b}) {
    std::printf("%s CPU s per 1e6 samples while streaming:", f == &w ? "writer  " : "baseline");
    double busiest_s = 0.0;
    for (const auto& [name, cpu_s] : f->stream_thread_cpu_s) {
      const double per_million_s = f->samples > 0 ? cpu_s * 1e6 / f->samples : 0.0;
      std::printf(" %s %.3f", name.c_str(), per_million_s);
      busiest_s = std::max(busiest_s, per_million_s);
    }
    std::printf("  -> one core per thread would stream %.0f samples/s\n",
                busiest_s > 0 ? 1e6 / busiest_s : 0.0);
  }
  std::printf("push latency (producer, 1 in %lld pushes timed, %zu timings): p50 %.0f ns, p99 %.0f ns, "
              "max %.0f ns\n",
              static_cast<long long>(kLatencyEvery), w.push_ns.size(), percentile(w.push_ns, 0.50),
              percentile(w.push_ns, 0.99), percentile(w.push_ns, 1.0));
  return 0;
}
