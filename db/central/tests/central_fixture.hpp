// central_fixture.hpp — what the central store's tests share: one throw-away PostgreSQL
// server per test process (tests/support PgCluster), a fresh migrated database per test,
// and a station store with runs whose every value is a known function of its indexes.
#pragma once

#include "ats/db/central/connection.hpp"
#include "ats/db/central/migrations.hpp"
#include "ats/db/central/sync.hpp"
#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/test/pg_cluster.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ats::db::central::testing {

/// The process's server, started on first use and stopped at exit.
inline test::PgCluster& cluster() {
  static std::unique_ptr<test::PgCluster> c = std::make_unique<test::PgCluster>();
  return *c;
}

/// A fresh database migrated to kCentralSchemaVersion; `url` connects as the superuser.
struct CentralDb {
  std::string name;
  std::string url;
  CentralDb() {
    name = cluster().create_database("central");
    url = cluster().admin_url(name);
    auto c = Connection::open(url);
    if (!c) throw std::runtime_error(c.error().message);
    auto v = migrate(c.value());
    if (!v) throw std::runtime_error(v.error().message);
  }
  Connection connect() const {
    auto c = Connection::open(url);
    if (!c) throw std::runtime_error(c.error().message);
    return std::move(c.value());
  }
  std::string text(const std::string& sql) const { return cluster().query_text(name, sql); }
  long long count(const std::string& table) const { return std::stoll(text("SELECT count(*) FROM " + table)); }
};

/// Shape of a generated station store.
struct StationSpec {
  std::string station = "ST-A";
  std::string serial_prefix = "A-";
  std::string lot = "LOT-1";
  std::string model = "QA-3000";
  int runs = 3;
  int devices = 2;
  int samples_per_device = 50;
  std::string first_start = "2026-03-30T08:00:00.000Z";  ///< runs start a day apart from here
};

/// The value, or a test-setup failure (throws) with the store's message.
template <class E>
void check(const std::expected<void, E>& s) {
  if (!s) throw std::runtime_error(s.error().message);
}
template <class T, class E>
T check(std::expected<T, E> r) {
  if (!r) throw std::runtime_error(r.error().message);
  return std::move(r.value());
}

/// Run r (0-based) of the spec starts at first_start + r days (same time of day).
inline std::string run_start(const StationSpec& s, int r) {
  int y = 0, m = 0, d = 0;
  std::sscanf(s.first_start.c_str(), "%d-%d-%d", &y, &m, &d);
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = m - 1;
  tm.tm_mday = d + r;
  const std::time_t t = ::timegm(&tm);
  std::tm out{};
  ::gmtime_r(&t, &out);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d%s", out.tm_year + 1900, out.tm_mon + 1, out.tm_mday,
                s.first_start.substr(10).c_str());
  return buf;
}

/// Fill `db` with `spec.runs` completed runs: each with every device, samples
/// (raw_value = 1.25 + 1e-7·seq + device index, exact in binary to the last bit only
/// as a double: what the sync must keep bit for bit), a chamber log, two events, one
/// fit per device over all runs with per-run parameters, and one export per device.
/// Returns the run ids.
inline std::vector<RowId> make_station_store(Database& db, const StationSpec& spec) {
  std::vector<RowId> devices, runs;
  for (int d = 0; d < spec.devices; ++d)
    devices.push_back(check(upsert_device(db, {spec.serial_prefix + std::to_string(d + 1), spec.model, spec.lot})));
  check(db.begin());
  for (int r = 0; r < spec.runs; ++r) {
    NewRun nr;
    nr.station = spec.station;
    nr.operator_name = "op\ttab\\slash";  // COPY escapes
    nr.plan_toml = "[station]\nid = \"" + spec.station + "\"\n";
    nr.started_at_utc = run_start(spec, r);
    nr.notes = "line one\nline two";
    const RowId run = check(create_run(db, nr)).id;
    runs.push_back(run);
    for (std::size_t d = 0; d < devices.size(); ++d)
      check(add_run_device(db, RunDevice{run, devices[d], static_cast<std::int64_t>(d), 101 + 2 * static_cast<std::int64_t>(d), 1000.0}));
    auto ins = check(Statement::prepare(
        db, "INSERT INTO samples (run_id, seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, "
            "fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)"));
    std::int64_t seq = 0;
    for (int k = 0; k < spec.samples_per_device; ++k)
      for (std::size_t d = 0; d < devices.size(); ++d, ++seq) {
        ins.bind(1, run);
        ins.bind(2, seq);
        ins.bind(3, devices[d]);
        ins.bind(4, 2.0 * k);
        ins.bind(5, 0);
        ins.bind(6, k / 10);
        ins.bind(7, 20.0 + 0.1 * k);
        ins.bind(8, 20.0 + 0.1 * k - 0.3);
        ins.bind(9, std::optional<double>(20.0 + 0.1 * k - 1.0 / 3.0));
        ins.bind(10, k % 3 == 0 ? std::optional<double>() : std::optional<double>(20.0 + 0.1 * k - 0.7));
        ins.bind(11, (k % 2) * 180.0);
        ins.bind(12, 1.25 + 1e-7 * static_cast<double>(seq) + static_cast<double>(d));
        ins.bind(13, "V");
        check(ins.run());
        ins.reset();
      }
    auto log = check(Statement::prepare(
        db, "INSERT INTO chamber_log (run_id, time_s, setpoint_c, air_temp_c, product_temp_c) VALUES (?,?,?,?,?)"));
    for (int k = 0; k < spec.samples_per_device; k += 5) {
      log.bind(1, run);
      log.bind(2, 2.0 * k);
      log.bind(3, std::optional<double>(20.0 + 0.1 * k));
      log.bind(4, std::optional<double>(20.0 + 0.1 * k - 0.3));
      log.bind(5, std::optional<double>());
      check(log.run());
      log.reset();
    }
    check(add_event(db, NewEvent{run, 0.0, EventKind::state, "running: started", R"({"k": 1})"}));
    check(add_event(db, NewEvent{run, 1.5, EventKind::info, "a note with \\ and \t", ""}));
    check(set_run_status(db, run, RunStatus::completed, run_start(spec, r).substr(0, 11) + "12:00:00.000Z"));
  }
  check(db.commit());
  for (std::size_t d = 0; d < devices.size(); ++d) {
    NewFit f;
    f.model = "poly3_bias_sf";
    f.result_json = R"({"device":")" + spec.serial_prefix + std::to_string(d + 1) + R"(","k":[1.5e-05,0.1]})";
    f.device_id = devices[d];
    f.created_at_utc = "2026-04-10T10:00:0" + std::to_string(d) + ".250Z";
    const RowId fit = check(insert_fit(db, f, runs));
    std::vector<RunParameter> params;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const double x = static_cast<double>(r) + 10.0 * static_cast<double>(d);
      params.push_back({runs[r], devices[d], "bias_tref_g", 1e-3 + 1.7e-6 * x + 3e-6 * std::sin(x), 2e-6, "g", fit});
      params.push_back({runs[r], devices[d], "sf_tref", 1.3 * (1.0 + 2e-5 * std::cos(3.0 * x)), 6.5e-6, "mA/g", fit});
    }
    check(put_run_parameters(db, params));
    NewCoefficientSet c;
    c.fit_id = fit;
    c.device_id = devices[d];
    c.format = "ats-coef-v1-bin";
    c.blob = std::string("\x00\x01\x02\xff\x5c\x09", 6);
    c.exported_by = "tester";
    c.exported_at_utc = "2026-04-11T09:00:00.000Z";
    c.crc32 = 0xDEADBEEF;
    check(insert_coefficient_set(db, c));
  }
  return runs;
}

/// A station store made by make_station_store(spec) in a temporary folder of its own
/// (file station.db); `runs` are its run ids.
struct StationStore {
  test::TempDir dir{"ats-station"};
  Database db;
  std::vector<RowId> runs;
  explicit StationStore(const StationSpec& spec = {})
      : db(Database::open(dir / "station.db").value()), runs(make_station_store(db, spec)) {}
};

/// `s` synced into `c` over a fresh connection as the owner; a failed sync fails the
/// test (EXPECT, with its message) and gives an empty report.
inline SyncReport sync(StationStore& s, const CentralDb& c, const SyncOptions& o = {}) {
  Connection conn = c.connect();
  auto r = sync_store(s.db, conn, o);
  EXPECT_TRUE(r) << r.error().message;
  return r ? r.value() : SyncReport{};
}

}  // namespace ats::db::central::testing
