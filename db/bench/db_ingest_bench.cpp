// db_ingest_bench.cpp — sustained sample ingestion through SampleWriter versus
// raw SQLite prepared single-row INSERTs in one transaction (the baseline),
// both into the real schema (Database::open: WAL, synchronous=NORMAL).
//
// Each iteration starts from a fresh file and times, with the wall clock:
//   writer:   push() N samples one by one from this thread, flush(), close()
//   baseline: BEGIN; N x (bind 13 columns, step, reset); COMMIT; close
// close is inside the timing for both so the WAL checkpoint into the database
// file is counted (sustained rate, not just "into the WAL").
// Reported: samples_per_s for each (wall clock), per_cpu_s (samples per CPU-second
// of the whole process), push_ns (producer wall time per push) and, at the end,
// the ratio writer / baseline. Targets: writer >= 1e6 samples/s and
// ratio >= 0.5.
#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"

#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace {

namespace fs = std::filesystem;
using ats::db::RowId;
using ats::db::Sample;
using Clock = std::chrono::steady_clock;

constexpr int kDevices = 8;            // a typical fixture holds 8 instruments
constexpr std::int64_t kSamples = 1'000'000;

double g_writer_rate = 0.0;
double g_writer_cpu_rate = 0.0;
double g_baseline_cpu_rate = 0.0;

// CPU time of the whole process (all threads: producer, writer, checkpointer), s.
// On a shared, overloaded machine samples per CPU-second shows what the code
// costs independent of how much of a core the scheduler granted.
double process_cpu_s() {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}
double g_baseline_rate = 0.0;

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
Sample make_sample(const Fixture& f, std::int64_t i) {
  Sample s;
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
  s.raw_unit = "V";
  return s;
}

void BM_WriterIngest(benchmark::State& state) {
  double push_s_total = 0.0;
  double cpu_s_total = 0.0;
  for (auto _ : state) {
    Fixture f = fresh_database("writer.db");
    auto w = ats::db::SampleWriter::open(f.path);
    if (!w) {
      state.SkipWithError(w.error().message.c_str());
      return;
    }
    Sample s = make_sample(f, 0);
    const double cpu0 = process_cpu_s();
    const auto t0 = Clock::now();
    for (std::int64_t i = 0; i < kSamples; ++i) {
      s.seq = i;
      s.device_id = f.device_ids[i % kDevices];
      s.time_s = 10.0 * static_cast<double>(i / kDevices);
      s.raw_value = 1.3 + 1e-6 * static_cast<double>(i % 997);
      w.value()->push(s);
    }
    const auto t_pushed = Clock::now();
    const auto stats_before_close = w.value()->stats();
    if (auto st = w.value()->close(); !st) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
    w.value().reset();
    const auto t1 = Clock::now();
    cpu_s_total += process_cpu_s() - cpu0;
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    push_s_total += std::chrono::duration<double>(t_pushed - t0).count();
    state.counters["commits"] = static_cast<double>(stats_before_close.commits);
    state.counters["max_batch"] = static_cast<double>(stats_before_close.max_batch_samples);
    fs::remove_all(f.path.parent_path());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kSamples), benchmark::Counter::kIsRate);
  state.counters["push_ns"] = push_s_total * 1e9 / static_cast<double>(state.iterations() * kSamples);
  g_writer_cpu_rate = static_cast<double>(state.iterations() * kSamples) / cpu_s_total;
  state.counters["per_cpu_s"] = g_writer_cpu_rate;
}

void BM_RawSqliteBaseline(benchmark::State& state) {
  double cpu_s_total = 0.0;
  for (auto _ : state) {
    Fixture f = fresh_database("baseline.db");
    auto opened = ats::db::Database::open(f.path);
    if (!opened) {
      state.SkipWithError(opened.error().message.c_str());
      return;
    }
    std::optional<ats::db::Database> db(std::move(opened.value()));
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db->handle(),
                       "INSERT INTO samples(run_id, seq, device_id, time_s, cycle, segment, setpoint_c, "
                       "air_temp_c, fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit) "
                       "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)",
                       -1, &st, nullptr);
    const double cpu0 = process_cpu_s();
    const auto t0 = Clock::now();
    sqlite3_exec(db->handle(), "BEGIN", nullptr, nullptr, nullptr);
    for (std::int64_t i = 0; i < kSamples; ++i) {
      const Sample s = make_sample(f, i);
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
      sqlite3_bind_text(st, 13, "V", 1, SQLITE_STATIC);
      if (sqlite3_step(st) != SQLITE_DONE) {
        state.SkipWithError(sqlite3_errmsg(db->handle()));
        return;
      }
      sqlite3_reset(st);
    }
    sqlite3_exec(db->handle(), "COMMIT", nullptr, nullptr, nullptr);
    sqlite3_finalize(st);
    db.reset();  // close: checkpoints the WAL into the file
    const auto t1 = Clock::now();
    cpu_s_total += process_cpu_s() - cpu0;
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    fs::remove_all(f.path.parent_path());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kSamples), benchmark::Counter::kIsRate);
  g_baseline_cpu_rate = static_cast<double>(state.iterations() * kSamples) / cpu_s_total;
  state.counters["per_cpu_s"] = g_baseline_cpu_rate;
}

// Captures the samples_per_s of both benchmarks for the ratio line.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      auto it = r.counters.find("samples_per_s");
      if (it == r.counters.end() || r.iterations == 0) continue;
      const double rate = it->second.value;  // already divided by the manual time
      if (r.benchmark_name().find("BM_WriterIngest") == 0) g_writer_rate = rate;
      if (r.benchmark_name().find("BM_RawSqliteBaseline") == 0) g_baseline_rate = rate;
    }
  }
};

}  // namespace

BENCHMARK(BM_RawSqliteBaseline)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_WriterIngest)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\nwriter:   %.0f samples/s (target >= 1000000)\n", g_writer_rate);
  std::printf("baseline: %.0f samples/s (raw prepared INSERT, one transaction)\n", g_baseline_rate);
  if (g_baseline_rate > 0.0) {
    std::printf("ratio writer/baseline: %.2f (target >= 0.5)\n", g_writer_rate / g_baseline_rate);
  }
  std::printf("per CPU-second (all threads): writer %.0f, baseline %.0f samples; load average "
              "above the core count makes the wall-clock figures lower than these\n",
              g_writer_cpu_rate, g_baseline_cpu_rate);
  return 0;
}
