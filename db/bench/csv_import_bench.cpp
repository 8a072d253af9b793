// csv_import_bench.cpp — `ats import` of a 1 M-row CSV, against a raw-SQLite baseline.
//
// The CSV (4 devices, 8 columns incl. case_temp_c / pendulous_g / position,
// output[mA], ~70 MB) is generated in memory once. Each iteration, wall clock:
//   check:    check_csv(text)                          parse + validate every row, no database
//   import:   import_csv_text(db, text) into a fresh file, then close (WAL checkpoint counted)
//   baseline: the same 1 M rows as already-parsed numbers, BEGIN; 1 M x (bind 16 columns,
//             step, reset); COMMIT; close — what writing alone costs with single-row INSERTs
// Reported: rows_per_s of each, per CPU-second, and the ratio import / baseline
// (import parses the text twice and checks it; target: import >= 250 000 rows/s,
// i.e. 1 M rows in <= 4 s, and ratio >= 0.5).
#include "ats/db/csv_import.hpp"
#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"

#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kDevices = 4;
constexpr std::int64_t kRows = 1'000'000;

std::map<std::string, double> g_rate, g_cpu_rate;

double process_cpu_s() {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

struct Row {
  double time_s, temp_c, case_c, input_g, output_ma;
  int device;
};

double row_time(std::int64_t i) { return static_cast<double>(i / kDevices) * 10.0 + static_cast<double>(i % kDevices); }

Row make_row(std::int64_t i) {
  Row r;
  r.device = static_cast<int>(i % kDevices);
  r.time_s = row_time(i);
  r.case_c = 20.0 + 40.0 * std::sin(r.time_s / 20000.0);
  r.temp_c = r.case_c - 0.3;
  r.input_g = (i / (kDevices * 30)) % 2 == 0 ? 1.0 : -1.0;
  r.output_ma = 1.3 * (r.input_g + 1e-3 + 2e-5 * (r.temp_c - 20));
  return r;
}

const std::string& csv_text() {
  static const std::string text = [] {
    std::string t = "# station: BENCH\n# started_at: 2026-12-13T00:00:00Z\n"
                    "device,time_s,temp_c,case_temp_c,input_g,pendulous_g,position,output[mA]\n";
    t.reserve(static_cast<std::size_t>(kRows) * 72);
    char line[160];
    for (std::int64_t i = 0; i < kRows; ++i) {
      const Row r = make_row(i);
      std::snprintf(line, sizeof line, "SN-B%02d,%.1f,%.3f,%.3f,%.0f,0,%d,%.9f\n", r.device, r.time_s, r.temp_c,
                    r.case_c, r.input_g, r.input_g > 0 ? 0 : 180, r.output_ma);
      t += line;
    }
    return t;
  }();
  return text;
}

fs::path fresh_dir(const char* name) {
  const fs::path dir = fs::temp_directory_path() / (std::string("ats_csv_bench_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void finish(benchmark::State& state, const char* key, double cpu_s) {
  state.SetItemsProcessed(state.iterations() * kRows);
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kRows), benchmark::Counter::kIsRate);
  g_cpu_rate[key] = static_cast<double>(state.iterations() * kRows) / cpu_s;
  state.counters["per_cpu_s"] = g_cpu_rate[key];
}

void BM_CsvCheck(benchmark::State& state) {
  const std::string& text = csv_text();
  double cpu_s = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto t0 = Clock::now();
    const auto c = ats::db::check_csv(text);
    const auto t1 = Clock::now();
    cpu_s += process_cpu_s() - c0;
    if (!c.ok() || c.rows != kRows) state.SkipWithError("check failed");
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
  finish(state, "check", cpu_s);
}

void BM_CsvImport(benchmark::State& state) {
  const std::string& text = csv_text();
  double cpu_s = 0;
  for (auto _ : state) {
    const fs::path dir = fresh_dir("import");
    auto db = std::make_unique<ats::db::Database>(ats::db::Database::open(dir / "b.db").value());
    const double c0 = process_cpu_s();
    const auto t0 = Clock::now();
    const auto r = ats::db::import_csv_text(*db, text, "bench.csv");
    db.reset();
    const auto t1 = Clock::now();
    cpu_s += process_cpu_s() - c0;
    if (!r.ok()) state.SkipWithError("import failed");
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    fs::remove_all(dir);
  }
  finish(state, "import", cpu_s);
}

void BM_RawInsertBaseline(benchmark::State& state) {
  (void)csv_text();  // same setup cost outside the timing
  double cpu_s = 0;
  for (auto _ : state) {
    const fs::path dir = fresh_dir("baseline");
    auto db = std::make_unique<ats::db::Database>(ats::db::Database::open(dir / "b.db").value());
    ats::db::NewRun nr;
    const auto run = ats::db::create_run(*db, nr).value();
    std::int64_t ids[kDevices];
    for (int d = 0; d < kDevices; ++d) ids[d] = ats::db::upsert_device(*db, {"SN-B" + std::to_string(d), "", ""}).value();
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db->handle(),
                       "INSERT INTO samples(run_id, seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, "
                       "fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit, input_g, pendulous_g, "
                       "output_axis_g) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                       -1, &st, nullptr);
    const double c0 = process_cpu_s();
    const auto t0 = Clock::now();
    sqlite3_exec(db->handle(), "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    for (std::int64_t i = 0; i < kRows; ++i) {
      const Row r = make_row(i);
      sqlite3_bind_int64(st, 1, run.id);
      sqlite3_bind_int64(st, 2, i);
      sqlite3_bind_int64(st, 3, ids[r.device]);
      sqlite3_bind_double(st, 4, r.time_s);
      sqlite3_bind_int(st, 5, 0);
      sqlite3_bind_int(st, 6, 0);
      sqlite3_bind_null(st, 7);
      sqlite3_bind_null(st, 8);
      sqlite3_bind_double(st, 9, r.case_c);
      sqlite3_bind_double(st, 10, r.temp_c);
      sqlite3_bind_double(st, 11, r.input_g > 0 ? 0 : 180);
      sqlite3_bind_double(st, 12, r.output_ma);
      sqlite3_bind_text(st, 13, "mA", 2, SQLITE_STATIC);
      sqlite3_bind_double(st, 14, r.input_g);
      sqlite3_bind_double(st, 15, 0);
      sqlite3_bind_double(st, 16, 0);
      if (sqlite3_step(st) != SQLITE_DONE) {
        state.SkipWithError("baseline insert failed");
        break;
      }
      sqlite3_reset(st);
    }
    sqlite3_exec(db->handle(), "COMMIT", nullptr, nullptr, nullptr);
    sqlite3_finalize(st);
    db.reset();
    const auto t1 = Clock::now();
    cpu_s += process_cpu_s() - c0;
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    fs::remove_all(dir);
  }
  finish(state, "baseline", cpu_s);
}

class RateReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      auto it = r.counters.find("rows_per_s");
      if (it == r.counters.end() || r.iterations == 0) continue;
      const std::string name = r.benchmark_name();
      if (name.find("BM_CsvCheck") == 0) g_rate["check"] = it->second.value;
      if (name.find("BM_CsvImport") == 0) g_rate["import"] = it->second.value;
      if (name.find("BM_RawInsertBaseline") == 0) g_rate["baseline"] = it->second.value;
    }
  }
};

}  // namespace

BENCHMARK(BM_RawInsertBaseline)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_CsvCheck)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_CsvImport)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("CSV: %lld rows, %.1f MB\n", static_cast<long long>(kRows), static_cast<double>(csv_text().size()) / 1e6);
  RateReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const double imp = g_rate["import"], base = g_rate["baseline"];
  std::printf("\ncheck only: %.0f rows/s (parse + validate, no database)\n", g_rate["check"]);
  std::printf("import:     %.0f rows/s, %.2f s for %lld rows (target >= 250000 rows/s)\n", imp,
              imp > 0 ? static_cast<double>(kRows) / imp : 0.0, static_cast<long long>(kRows));
  std::printf("baseline:   %.0f rows/s (raw single-row INSERT of parsed rows, one transaction)\n", base);
  if (base > 0) std::printf("ratio import/baseline: %.2f (target >= 0.5)\n", imp / base);
  std::printf("per CPU-second: check %.0f, import %.0f, baseline %.0f rows; load above the core count "
              "lowers the wall-clock figures, not these\n",
              g_cpu_rate["check"], g_cpu_rate["import"], g_cpu_rate["baseline"]);
  return 0;
}
