// central_e2e_test.cpp — the factory's central store end to end, with `ats` as a child
// process and a throw-away PostgreSQL 15 server (tests/support PgCluster):
//   three virtual rigs, three stations, short plans run with `ats run --sync`, fitted and
//   synced, then a cross-station `ats trend --compare station`, a device report and an
//   export read from the central store; the same runs give the same SPC figures from
//   the station file and from the central store; a sync killed mid-way and rerun; the
//   server stopped during a sync; a conflict refused.
// Each test starts its own server (about a second). The longer ones say why they are
// long: three rig runs with their fits (~13 s on a loaded 2-core machine), and the kill /
// outage tests, which need a sync still running when they cut it (~6 transactions of
// 4 000 samples each: ~8 s).
#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/station/rig/sim_scanner_server.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"
#include "ats/test/pg_cluster.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace fs = std::filesystem;
using namespace ats;

namespace central_e2e {

constexpr auto kCommandLimit = std::chrono::seconds(240);  // any one `ats` call on a loaded machine

/// A central store on a private server with station logins st1..st3 (stations ST-1..3),
/// an engineer login and an exporter login, their passwords in `pgpass`.
struct Factory {
  test::PgCluster server;
  test::TempDir dir{"ats-factory"};
  std::string db;
  fs::path pgpass;
  Factory() : db(server.create_database("factory")), pgpass(dir / "pgpass") {
    const test::Ran init = ats({"central", "init", "--db", admin()});
    EXPECT_EQ(init.code, 0) << init.out << init.err;
    for (int k = 1; k <= 3; ++k) grant("st" + std::to_string(k), {"--station", "ST-" + std::to_string(k)});
    grant("eng", {"--engineer"});
    grant("fw", {"--exporter"});
  }
  void grant(const std::string& login, std::vector<std::string> how) {
    std::vector<std::string> args{"central", "grant", login, "--db", admin()};
    args.insert(args.end(), how.begin(), how.end());
    const test::Ran r = ats(args);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    server.set_password(login, "secret-" + login, pgpass);
  }
  std::string admin() const { return server.admin_url(db); }
  std::string url(const std::string& login) const { return server.tcp_url(db, login); }
  /// `ats ARGS` with this factory's password file.
  test::Ran ats(const std::vector<std::string>& args, const fs::path& cwd = {}) const {
    test::SpawnOptions o;
    o.env = {"PGPASSFILE=" + pgpass.string()};
    if (!cwd.empty()) o.cwd = cwd;
    return test::run_ats(args, o, kCommandLimit);
  }
  test::Child spawn(const std::vector<std::string>& args, const fs::path& out) const {
    test::SpawnOptions o;
    o.env = {"PGPASSFILE=" + pgpass.string()};
    o.stdout_path = out;
    o.merge_stderr = true;
    return test::Child::spawn_ats(args, o);
  }
  std::string text(const std::string& sql) const { return server.query_text(db, sql); }
};

/// A station store with `runs` finished runs of station ST-1, each with 2 devices and
/// `samples` readings per device (values a function of the indexes).
void fill_station(const fs::path& path, int runs, int samples) {
  db::Database d = db::Database::open(path).value();
  const db::RowId a = db::upsert_device(d, {"K-1", "QA-3000", "LOT-K"}).value();
  const db::RowId b = db::upsert_device(d, {"K-2", "QA-3000", "LOT-K"}).value();
  ASSERT_TRUE(d.begin());
  auto ins = db::Statement::prepare(d, "INSERT INTO samples (run_id, seq, device_id, time_s, raw_value, raw_unit) "
                                       "VALUES (?, ?, ?, ?, ?, 'V')");
  for (int r = 0; r < runs; ++r) {
    db::NewRun nr;
    nr.station = "ST-1";
    char start[40];
    std::snprintf(start, sizeof start, "2026-06-%02dT08:00:00.000Z", 1 + r % 28);
    nr.started_at_utc = start;
    const db::RowId run = db::create_run(d, nr).value().id;
    for (db::RowId dev : {a, b}) ASSERT_TRUE(db::add_run_device(d, {run, dev, std::nullopt, std::nullopt, std::nullopt}));
    for (int k = 0; k < 2 * samples; ++k) {
      ins.value().bind(1, run);
      ins.value().bind(2, static_cast<std::int64_t>(k));
      ins.value().bind(3, k % 2 ? b : a);
      ins.value().bind(4, 0.5 * k);
      ins.value().bind(5, 1.25 + 1e-9 * k);
      ASSERT_TRUE(ins.value().run());
      ins.value().reset();
    }
    ASSERT_TRUE(db::set_run_status(d, run, db::RunStatus::completed));
  }
  ASSERT_TRUE(d.commit());
}

/// Central runs whose stored sample count differs from what they hold: a partial run.
std::string partial_runs(const Factory& f) {
  return f.text("SELECT count(*) FROM runs r WHERE r.sample_count <> (SELECT count(*) FROM samples s WHERE s.run_id = r.id)");
}

/// Waits until `out` holds `n` lines of type "sync_run" (or the child ends).
bool wait_for_synced_runs(test::Child& child, const fs::path& out, std::size_t n) {
  const auto until = std::chrono::steady_clock::now() + kCommandLimit;
  while (std::chrono::steady_clock::now() < until && child.running()) {
    if (test::json_lines_where(test::read_file(out), "type", "sync_run").size() >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(CentralEndToEnd, ThreeStationsOnThreeRigsSyncAndAnEngineerComparesThemOnTheCentralStore) {
  Factory f;
  test::TempDir work("ats-stations");
  for (int k = 1; k <= 3; ++k) {
    const std::string st = "ST-" + std::to_string(k);
    const fs::path dir = work / st;
    fs::create_directories(dir);
    const fs::path plan = test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", [&](std::string& t) {
      test::replace_all(t, "id = \"TS-E2E\"", "id = \"" + st + "\"");
      test::replace_all(t, "E2E-000", "S" + std::to_string(k) + "-000");
    });
    auto rig = test::start_rig(plan);
    ASSERT_TRUE(rig);
    const fs::path db = dir / "station.db";
    // ST-1 asks on the command line; ST-2 and ST-3 have it in their station config.
    test::write_file(dir / "station.toml", "[central]\nurl = \"" + f.url("st" + std::to_string(k)) + "\"\n" +
                                               (k == 1 ? "" : "sync_after_run = true\n"));
    std::vector<std::string> args{"run", plan.string(), "--db", db.string(), "--chamber", rig->endpoints().chamber};
    if (k == 1) args.insert(args.end(), {"--sync", "--sync-to", f.url("st1")});
    const test::Ran run = f.ats(args, dir);
    ASSERT_EQ(run.code, 0) << run.out << run.err;
    EXPECT_NE(run.out.find("runs: 1 new"), std::string::npos) << run.out;
    for (const char* dev : {"-0001", "-0002"}) {
      const test::Ran fit = f.ats({"fit", "--device", "S" + std::to_string(k) + dev, "--db", db.string()});
      ASSERT_EQ(fit.code, 0) << fit.out << fit.err;
    }
    // The station config names the central store: `ats sync` needs no URL.
    const test::Ran sync = f.ats({"sync", "--db", db.string(), "--json"}, dir);
    ASSERT_EQ(sync.code, 0) << sync.out << sync.err;
    auto summary = test::last_json_line_where(sync.out, "type", "sync_summary");
    ASSERT_TRUE(summary) << sync.out;
    EXPECT_EQ((*summary)["runs_present"], 1);
    EXPECT_EQ((*summary)["fits_new"], 2);
    EXPECT_EQ((*summary)["parameter_runs_new"], 1);
  }
  EXPECT_EQ(f.text("SELECT string_agg(name, ',' ORDER BY name) FROM stations"), "ST-1,ST-2,ST-3");
  EXPECT_EQ(f.text("SELECT count(*) FROM runs"), "3");
  EXPECT_EQ(partial_runs(f), "0");
  // Each run carried its instruments (chamber, scanner, positioner), synced by the station logins.
  EXPECT_EQ(f.text("SELECT count(*) FROM run_instruments"), "9");
  EXPECT_EQ(f.text("SELECT count(DISTINCT run_id) FROM run_instruments WHERE role = 'scanner' AND identity = '" +
                   station::SimScannerOptions{}.identity + "'"),
            "3");

  // A quality engineer, read-only, across the stations.
  const test::Ran cmp = f.ats({"trend", "--compare", "station", "--param", "bias_tref_g", "--db", f.url("eng"), "--json"});
  ASSERT_EQ(cmp.code, 0) << cmp.out << cmp.err;
  const auto doc = nlohmann::json::parse(cmp.out);
  ASSERT_EQ(doc["groups"].size(), 3u) << cmp.out;
  for (const auto& g : doc["groups"]) EXPECT_EQ(g["devices"], 2) << g.dump();
  EXPECT_EQ(doc["groups"][0]["group"], "ST-1");
  EXPECT_TRUE(doc["test"].contains("p_value"));

  // Any unit's history and current coefficients, wherever it was tested.
  const fs::path report = work / "device-S2-0001.html";
  const test::Ran rep = f.ats({"report", "--device", "S2-0001", "--db", f.url("eng"), "-o", report.string()});
  ASSERT_EQ(rep.code, 0) << rep.out << rep.err;
  EXPECT_NE(test::read_file(report).find("ST-2"), std::string::npos);
  const fs::path from_central = work / "S3-0001-central.json", from_station = work / "S3-0001-station.json";
  const test::Ran exp = f.ats({"export", "--device", "S3-0001", "--format", "json", "--db", f.url("fw"), "-o",
                               from_central.string(), "--by", "firmware"});
  ASSERT_EQ(exp.code, 0) << exp.out << exp.err;
  EXPECT_EQ(f.text("SELECT count(*) FROM coefficient_sets WHERE exported_by = 'firmware' AND station_id IS NULL"), "1");
  const test::Ran local = f.ats({"export", "--device", "S3-0001", "--format", "json", "--db",
                                 (work / "ST-3" / "station.db").string(), "-o", from_station.string()});
  ASSERT_EQ(local.code, 0) << local.out << local.err;
  auto a = nlohmann::json::parse(test::read_file(from_central)), b = nlohmann::json::parse(test::read_file(from_station));
  for (const char* key : {"fit_id", "created_unix_s"}) {  // each store numbers its fits; the export time is now
    a.erase(key);
    b.erase(key);
  }
  EXPECT_EQ(a, b) << "the same coefficients and fit identity from either store";
  // The engineer cannot record an export: read-only.
  const test::Ran denied = f.ats({"export", "--device", "S3-0001", "--format", "json", "--db", f.url("eng"), "-o",
                                  (work / "x.json").string()});
  EXPECT_EQ(denied.code, 3) << denied.out << denied.err;
  EXPECT_NE(denied.err.find("permission denied"), std::string::npos) << denied.err;
  EXPECT_FALSE(fs::exists(work / "x.json")) << "nothing written when the export cannot be recorded";
}

TEST(CentralEndToEnd, TheSameRunsGiveTheSameSpcFiguresFromTheStationFileAndTheCentralStore) {
  Factory f;
  test::TempDir work("ats-spc");
  const fs::path db = work / "trend.db";
  const test::Ran gen = f.ats({"trend-gen", "--db", db.string(), "--devices", "16", "--runs", "20", "--lots", "3",
                               "--stations", "3", "--step-run-min", "8", "--step-run-max", "14"});
  ASSERT_EQ(gen.code, 0) << gen.out << gen.err;
  const test::Ran sync = f.ats({"sync", "--db", db.string(), "--to", f.admin()});
  ASSERT_EQ(sync.code, 0) << sync.out << sync.err;
  auto without_ids = [](nlohmann::json d) {
    for (auto& p : d["points"]) p.erase("run_id");  // each store numbers its runs
    return d;
  };
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"trend", "--lot", "TLOT-02", "--param", "bias_tref_g", "--json"},
           {"trend", "--device", "TG-0005", "--param", "sf_tref", "--json"},
           {"trend", "--station", "TST-1", "--param", "residual_rms_ug", "--since", "2026-01-07", "--json"},
           {"trend", "--compare", "station", "--param", "bias_tref_g", "--json"},
           {"trend", "--compare", "lot", "--param", "sf_tref", "--station", "TST-2", "--json"}}) {
    auto from = [&](const std::string& store) {
      auto a = args;
      a.insert(a.end(), {"--db", store});
      return f.ats(a);
    };
    const test::Ran lite = from(db.string()), pg = from(f.url("eng"));
    ASSERT_EQ(lite.code, 0) << lite.err;
    ASSERT_EQ(pg.code, 0) << pg.err;
    EXPECT_EQ(without_ids(nlohmann::json::parse(lite.out)), without_ids(nlohmann::json::parse(pg.out))) << args[1];
  }
}

TEST(CentralEndToEnd, ASyncKilledMidwayLeavesNoPartialRunAndTheRerunCompletesWithoutDuplicates) {
  Factory f;
  test::TempDir work("ats-kill");
  const fs::path db = work / "station.db";
  // 4 000 rows a run: three runs a transaction (SyncOptions::rows_per_transaction 10 000), so
  // the sync commits six times and the kills land between and inside transactions.
  constexpr int kRuns = 16, kSamplesPerDevice = 2000;
  fill_station(db, kRuns, kSamplesPerDevice);
  int synced_before = 0;
  for (std::size_t kill_after : {3u, 6u}) {  // sync_run lines: after the 1st and the 2nd commit
    const fs::path out = work / ("sync-" + std::to_string(kill_after) + ".txt");
    test::Child c = f.spawn({"sync", "--db", db.string(), "--to", f.url("st1"), "--json"}, out);
    ASSERT_TRUE(wait_for_synced_runs(c, out, kill_after)) << test::read_file(out);
    c.signal(SIGKILL);  // mid-way: usually inside the next run's COPY
    EXPECT_EQ(c.wait(), -SIGKILL);
    const int now = std::stoi(f.text("SELECT count(*) FROM runs"));
    EXPECT_GE(now, synced_before + static_cast<int>(kill_after));
    EXPECT_LT(now, kRuns) << "the kill came before the end";
    EXPECT_EQ(partial_runs(f), "0") << "every central run holds all its samples";
    synced_before = now;
  }
  const test::Ran rerun = f.ats({"sync", "--db", db.string(), "--to", f.url("st1"), "--json"});
  ASSERT_EQ(rerun.code, 0) << rerun.out << rerun.err;
  auto s = test::last_json_line_where(rerun.out, "type", "sync_summary");
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)["runs_present"], synced_before);
  EXPECT_EQ((*s)["runs_new"], kRuns - synced_before);
  EXPECT_EQ(f.text("SELECT count(*) FROM runs"), std::to_string(kRuns));
  EXPECT_EQ(f.text("SELECT count(*) FROM samples"), std::to_string(kRuns * 2 * kSamplesPerDevice));
  EXPECT_EQ(f.text("SELECT count(*) FROM (SELECT run_id, seq FROM samples GROUP BY 1, 2 HAVING count(*) > 1) d"), "0");
  EXPECT_EQ(partial_runs(f), "0");
}

TEST(CentralEndToEnd, TheServerStoppedDuringASyncFailsItCleanlyAndTheRerunCompletes) {
  Factory f;
  test::TempDir work("ats-outage");
  const fs::path db = work / "station.db";
  constexpr int kRuns = 12, kSamplesPerDevice = 2000;
  fill_station(db, kRuns, kSamplesPerDevice);
  const fs::path out = work / "sync.txt";
  test::Child c = f.spawn({"sync", "--db", db.string(), "--to", f.url("st1"), "--json"}, out);
  ASSERT_TRUE(wait_for_synced_runs(c, out, 1)) << test::read_file(out);
  f.server.stop();  // the network outage: the server is gone mid-sync
  const int code = c.wait(kCommandLimit);
  const std::string text = test::read_file(out);
  EXPECT_EQ(code, 3) << text;
  EXPECT_NE(text.find("unreachable or went away"), std::string::npos) << text;
  EXPECT_NE(text.find("run `ats sync` again"), std::string::npos) << text;
  f.server.start();
  EXPECT_EQ(partial_runs(f), "0");
  const test::Ran rerun = f.ats({"sync", "--db", db.string(), "--to", f.url("st1")});
  ASSERT_EQ(rerun.code, 0) << rerun.out << rerun.err;
  EXPECT_EQ(f.text("SELECT count(*) FROM runs"), std::to_string(kRuns));
  EXPECT_EQ(f.text("SELECT count(*) FROM samples"), std::to_string(kRuns * 2 * kSamplesPerDevice));
  EXPECT_EQ(partial_runs(f), "0");
}

TEST(CentralEndToEnd, ARunChangedAfterItsSyncIsRefusedWithTheReasonAndExitCodeOne) {
  Factory f;
  test::TempDir work("ats-conflict");
  const fs::path db = work / "station.db";
  fill_station(db, 2, 10);
  ASSERT_EQ(f.ats({"sync", "--db", db.string(), "--to", f.url("st1")}).code, 0);
  {
    db::Database d = db::Database::open(db).value();
    ASSERT_TRUE(d.exec("UPDATE runs SET operator = 'someone else' WHERE id = 1"));
  }
  const std::string guid = [&] {
    db::Database d = db::Database::open(db).value();
    return db::find_run(d, 1).value().guid;
  }();
  const test::Ran r = f.ats({"sync", "--db", db.string(), "--to", f.url("st1")});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("refused run " + guid + ": the central store has this GUID with other content: operator: "
                       "station 'someone else', central ''"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("runs: 0 new, 1 already central, 0 not finished (left for a later sync), 1 refused"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(f.text("SELECT count(*) FROM runs WHERE operator = 'someone else'"), "0");
}

}  // namespace central_e2e

namespace central_e2e {

TEST(CentralEndToEnd, ABadCentralSectionOrNoUrlIsRefusedWithTheFileLineAndWhatToGive) {
  test::TempDir work("ats-config");
  const fs::path db = work / "station.db";
  ASSERT_TRUE(db::Database::open(db));
  test::write_file(work / "bad.toml", "[central]\nuri = \"postgresql://st1@central/ats\"\n");
  test::Ran r = test::run_ats({"sync", "--db", db.string(), "--station-config", (work / "bad.toml").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.toml:2: [central] key 'uri': unknown (expected url, sync_after_run)"), std::string::npos)
      << r.err;
  test::write_file(work / "flag.toml", "[central]\nurl = \"postgresql://st1@central/ats\"\nsync_after_run = \"yes\"\n");
  r = test::run_ats({"sync", "--db", db.string(), "--station-config", (work / "flag.toml").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("flag.toml:3: [central] key 'sync_after_run': expected true or false"), std::string::npos) << r.err;
  test::SpawnOptions o;
  o.cwd = work.path();  // no station.toml here
  o.env = {"ATS_STATION_CONFIG"};  // and none named by the environment
  r = test::run_ats({"sync", "--db", db.string()}, o);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no central store: give --to postgresql://"), std::string::npos) << r.err;
}

}  // namespace central_e2e
