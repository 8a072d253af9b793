// trend_bench.cpp — latency of `ats trend` queries on a generated store of
// 10 000 runs (200 devices × 50 runs, 10 lots, 3 stations, 8 parameters per run:
// ats::db::generate_trend_store, written into a temp dir at start-up).
//
// Measured in the same run:
//   device series  parameter_series(device, bias_tref_g): 50 rows
//   lot series     parameter_series(lot, bias_tref_g):    1 000 rows
//   station series parameter_series(station, bias_tref_g): ~3 333 rows
//   baseline       SELECT count(*) of the same device's rows (index lookup, no join)
//   view           the same device series through the plain view v_parameter_series
// Target (issue #7): device and lot queries ≤ 50 ms.
#include "ats/db/statement.hpp"
#include "ats/db/trend.hpp"
#include "ats/db/trend_gen.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

namespace {

constexpr double kTargetMs = 50.0;  // issue #7: per-device and per-lot ≤ 50 ms

std::optional<ats::db::Database> g_db;
std::filesystem::path g_dir;

ats::db::TrendQuery query(ats::db::TrendScope scope, const char* key) {
  ats::db::TrendQuery q;
  q.scope = scope;
  q.key = key;
  q.parameter = "bias_tref_g";
  return q;
}

std::size_t run_series(ats::db::TrendScope scope, const char* key) {
  auto r = ats::db::parameter_series(*g_db, query(scope, key));
  if (!r) {
    std::fprintf(stderr, "%s\n", r.error().message.c_str());
    std::exit(3);
  }
  return r.value().size();
}

std::size_t run_sql(const char* sql) {
  auto st = ats::db::Statement::prepare(*g_db, sql);
  if (!st) std::exit(3);
  std::size_t n = 0;
  while (st.value().step_row()) ++n;
  return n;
}

constexpr const char* kBaselineSql =
    "SELECT count(*) FROM run_parameters WHERE device_id = 100 AND name = 'bias_tref_g'";
constexpr const char* kViewSql =
    "SELECT run_id, value, sigma, run_index FROM v_parameter_series WHERE serial = 'TG-0100' "
    "AND parameter = 'bias_tref_g' ORDER BY run_index";

void BM_DeviceSeries(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(run_series(ats::db::TrendScope::device, "TG-0100"));
}
void BM_LotSeries(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(run_series(ats::db::TrendScope::lot, "TLOT-05"));
}
void BM_StationSeries(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(run_series(ats::db::TrendScope::station, "TST-2"));
}
void BM_BaselineCount(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(run_sql(kBaselineSql));
}
void BM_ViewDeviceSeries(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(run_sql(kViewSql));
}
BENCHMARK(BM_DeviceSeries)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LotSeries)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StationSeries)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineCount)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ViewDeviceSeries)->Unit(benchmark::kMillisecond)->Iterations(5);

// Median wall time of `reps` calls, ms.
double median_ms(int reps, const std::function<void()>& fn) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  g_dir = std::filesystem::temp_directory_path() /
          ("ats_trend_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(g_dir);
  auto opened = ats::db::Database::open(g_dir / "trend.db");
  if (!opened) {
    std::fprintf(stderr, "%s\n", opened.error().message.c_str());
    return 3;
  }
  g_db.emplace(std::move(opened.value()));
  auto gen = ats::db::generate_trend_store(*g_db, {});
  if (!gen) {
    std::fprintf(stderr, "%s\n", gen.error().message.c_str());
    return 3;
  }
  std::printf("generated %d runs, %d parameter rows in %.2f s (%s)\n", gen.value().runs,
              gen.value().parameter_rows, gen.value().seconds, (g_dir / "trend.db").c_str());

  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();

  constexpr int kReps = 51;
  const double dev_ms = median_ms(kReps, [] { run_series(ats::db::TrendScope::device, "TG-0100"); });
  const double lot_ms = median_ms(kReps, [] { run_series(ats::db::TrendScope::lot, "TLOT-05"); });
  const double sta_ms = median_ms(kReps, [] { run_series(ats::db::TrendScope::station, "TST-2"); });
  const double base_ms = median_ms(kReps, [] { run_sql(kBaselineSql); });
  const double view_ms = median_ms(5, [] { run_sql(kViewSql); });
  std::printf("\ntrend query latency on %d runs (median of %d):\n", gen.value().runs, kReps);
  std::printf("  device  (50 rows)    %8.3f ms  target <= %.0f ms: %s\n", dev_ms, kTargetMs,
              dev_ms <= kTargetMs ? "yes" : "NO");
  std::printf("  lot     (1000 rows)  %8.3f ms  target <= %.0f ms: %s\n", lot_ms, kTargetMs,
              lot_ms <= kTargetMs ? "yes" : "NO");
  std::printf("  station (%zu rows)  %8.3f ms\n",
              run_series(ats::db::TrendScope::station, "TST-2"), sta_ms);
  std::printf("  baseline count(*) of the device's rows %8.3f ms -> device query / baseline = %.1f\n",
              base_ms, dev_ms / base_ms);
  std::printf("  plain view v_parameter_series, same device %8.3f ms -> view / device query = %.1f\n",
              view_ms, view_ms / dev_ms);
  g_db.reset();
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
  return 0;
}
