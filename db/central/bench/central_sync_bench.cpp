// central_sync_bench.cpp — the central store at factory scale, on a throw-away
// PostgreSQL 15 server started here (tests/support PgCluster, fsync ON: commits cost
// what they cost on a real server's disk).
//
// Measured in the same run, each printed with its target and baseline ratio:
//   1. sync of 10 050 runs from three `ats trend-gen` stores (3 stations each, different
//      seeds and start dates; 1 run = run + device + 8 parameters = 10 rows): rows/s,
//      runs/s; then the second sync of the same stores (must write nothing): seconds.
//   2. samples: 400 000 readings (20 runs × 4 devices × 5 000) by COPY and by the
//      plain multi-row INSERT baseline (500 rows per statement), into two empty stores:
//      rows/s each and COPY's ratio to INSERT.
//   3. the lot-trend query (parameter_series, lot TLOT-05, bias_tref_g, 1 000 rows) on the
//      standard 10 000-run trend store (200 devices × 50 runs) in SQLite and synced to
//      the central store: median of 30 calls each, and central / SQLite.
#include "ats/db/central/migrations.hpp"
#include "ats/db/central/store_reader.hpp"
#include "ats/db/central/sync.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/db/trend_gen.hpp"
#include "ats/test/pg_cluster.hpp"
#include "ats/test/temp_dir.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

using namespace ats;
namespace central = ats::db::central;

// Targets: a floor's 10 k runs (100 k rows) synced in ≤ 10 s, so a nightly or per-run sync
// is never the bottleneck; COPY is there to beat row inserts: ≥ 2× the multi-row INSERT
// baseline; the lot trend as fast as issue #7 asked of the station's store.
constexpr double kSyncTargetRowsPerS = 10000.0;
constexpr double kCopyTargetRatio = 2.0;
constexpr double kLotQueryTargetMs = 50.0;
constexpr int kQueryRepeats = 30;

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "central_sync_bench: %s\n", what.c_str());
  std::exit(3);
}

template <class T, class E>
T need(std::expected<T, E> r, const char* what) {
  if (!r) die(std::string(what) + ": " + r.error().message);
  if constexpr (!std::is_void_v<T>) return std::move(r.value());
}

central::Connection fresh_store(test::PgCluster& pg, const char* prefix) {
  const std::string name = pg.create_database(prefix);
  auto c = need(central::Connection::open(pg.admin_url(name)), "connect");
  (void)need(central::migrate(c), "migrate");
  return c;
}

db::Database trend_store(const std::filesystem::path& path, int devices, int runs, std::uint64_t seed, const char* start) {
  auto d = need(db::Database::open(path), "open store");
  db::TrendGenOptions o;
  o.devices = devices;
  o.runs_per_device = runs;
  o.seed = seed;
  o.start_utc = start;
  (void)need(db::generate_trend_store(d, o), "trend-gen");
  return d;
}

void bench_runs(test::PgCluster& pg, const test::TempDir& dir) {
  std::vector<db::Database> stores;
  const char* starts[] = {"2026-01-05T08:00:00.000Z", "2026-02-02T08:00:00.000Z", "2026-03-02T08:00:00.000Z"};
  for (int k = 0; k < 3; ++k)
    stores.push_back(trend_store(dir / ("station" + std::to_string(k) + ".db"), 67, 50, 1000 + k, starts[k]));
  central::Connection c = fresh_store(pg, "runs");
  std::int64_t rows = 0;
  int runs = 0;
  const double t0 = now_s();
  for (auto& s : stores) {
    auto r = need(central::sync_store(s, c), "sync");
    rows += r.rows;
    runs += r.runs_new;
  }
  const double dt = now_s() - t0;
  std::printf("sync of %d runs from 3 trend-gen stores: %lld rows in %.2f s = %.0f rows/s, %.0f runs/s "
              "(target >= %.0f rows/s, ratio %.2f)\n",
              runs, static_cast<long long>(rows), dt, rows / dt, runs / dt, kSyncTargetRowsPerS,
              rows / dt / kSyncTargetRowsPerS);
  const double t1 = now_s();
  std::int64_t again = 0;
  for (auto& s : stores) again += need(central::sync_store(s, c), "second sync").rows;
  const double dt2 = now_s() - t1;
  std::printf("second sync of the same stores: %lld rows written in %.2f s (%.2f of the first sync's time)\n",
              static_cast<long long>(again), dt2, dt2 / dt);
}

void bench_samples(test::PgCluster& pg, const test::TempDir& dir) {
  constexpr int kRuns = 20, kDevices = 4, kPerDevice = 5000;
  auto d = need(db::Database::open(dir / "samples.db"), "open");
  std::vector<db::RowId> devs;
  for (int k = 0; k < kDevices; ++k) devs.push_back(need(db::upsert_device(d, {"SMP-" + std::to_string(k), "QA-3000", "L"}), "device"));
  (void)need(d.begin(), "begin");
  auto ins = need(db::Statement::prepare(d, "INSERT INTO samples (run_id, seq, device_id, time_s, setpoint_c, air_temp_c, "
                                            "fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit) "
                                            "VALUES (?,?,?,?,?,?,?,?,?,?,'V')"),
                  "prepare");
  for (int r = 0; r < kRuns; ++r) {
    db::NewRun nr;
    nr.station = "ST-S";
    const db::RowId run = need(db::create_run(d, nr), "run").id;
    for (auto dv : devs) (void)need(db::add_run_device(d, {run, dv, std::nullopt, std::nullopt, std::nullopt}), "rd");
    for (int k = 0; k < kPerDevice * kDevices; ++k) {
      ins.bind(1, run);
      ins.bind(2, static_cast<std::int64_t>(k));
      ins.bind(3, devs[static_cast<std::size_t>(k % kDevices)]);
      ins.bind(4, 2.0 * (k / kDevices));
      const double t = 20.0 + 1e-3 * k;
      ins.bind(5, t);
      ins.bind(6, t - 0.3);
      ins.bind(7, std::optional<double>(t - 0.9));
      ins.bind(8, std::optional<double>(t - 1.1));
      ins.bind(9, (k / kDevices) % 2 ? 180.0 : 0.0);
      ins.bind(10, 1.3 + 1e-7 * k);
      (void)need(ins.run(), "sample");
      ins.reset();
    }
    (void)need(db::set_run_status(d, run, db::RunStatus::completed), "status");
  }
  (void)need(d.commit(), "commit");
  double rate[2] = {0, 0};
  const central::SampleLoader loaders[] = {central::SampleLoader::copy, central::SampleLoader::insert};
  for (int k = 0; k < 2; ++k) {
    central::Connection c = fresh_store(pg, k == 0 ? "copy" : "insert");
    central::SyncOptions o;
    o.loader = loaders[k];
    auto r = need(central::sync_store(d, c, o), "sync samples");
    rate[k] = static_cast<double>(r.sample_rows) / r.sample_seconds;
    std::printf("samples by %-17s %lld rows in %.2f s = %.0f rows/s\n", k == 0 ? "COPY:" : "multi-row INSERT:",
                static_cast<long long>(r.sample_rows), r.sample_seconds, rate[k]);
  }
  std::printf("COPY / multi-row INSERT baseline: %.2fx (target >= %.1fx, ratio %.2f)\n", rate[0] / rate[1],
              kCopyTargetRatio, rate[0] / rate[1] / kCopyTargetRatio);
}

double median_ms(db::StoreReader& r, const db::TrendQuery& q) {
  std::vector<double> ms;
  for (int i = 0; i < kQueryRepeats; ++i) {
    const double t0 = now_s();
    auto s = need(r.parameter_series(q), "lot trend");
    ms.push_back((now_s() - t0) * 1e3);
    if (s.size() != 1000) die("lot trend: expected 1000 rows, got " + std::to_string(s.size()));
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

void bench_lot_query(test::PgCluster& pg, const test::TempDir& dir) {
  db::Database d = trend_store(dir / "trend10k.db", 200, 50, 20261213, "2026-01-05T08:00:00.000Z");
  const std::string name = pg.create_database("trend");
  {
    auto c = need(central::Connection::open(pg.admin_url(name)), "connect");
    (void)need(central::migrate(c), "migrate");
    (void)need(central::sync_store(d, c), "sync trend store");
    (void)need(c.exec("ANALYZE"), "analyze");
  }
  db::TrendQuery q;
  q.scope = db::TrendScope::lot;
  q.key = "TLOT-05";
  q.parameter = "bias_tref_g";
  db::SqliteStoreReader lite(d);
  central::CentralStoreReader pgr(need(central::Connection::open(pg.admin_url(name)), "connect"));
  const double a = median_ms(lite, q), b = median_ms(pgr, q);
  std::printf("lot trend (1000 rows of 10000 runs), median of %d: SQLite %.2f ms, central %.2f ms "
              "(central / SQLite %.2f; target <= %.0f ms, central ratio %.2f)\n",
              kQueryRepeats, a, b, b / a, kLotQueryTargetMs, b / kLotQueryTargetMs);
}

}  // namespace

int main() {
  test::TempDir dir("ats-central-bench");
  test::PgCluster pg(test::PgClusterOptions{.durable = true});
  std::printf("central store bench: PostgreSQL 15 on 127.0.0.1:%d (fsync on)\n", pg.port());
  bench_runs(pg, dir);
  bench_samples(pg, dir);
  bench_lot_query(pg, dir);
  return 0;
}
