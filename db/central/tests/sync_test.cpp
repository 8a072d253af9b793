// sync_test.cpp — `ats sync`'s engine against a real PostgreSQL 15 server: every carried
// table arrives whole and exact, a second sync writes nothing, changed or conflicting
// data is refused and never overwritten, refits replace parameters, samples land in
// their month's partition, and the multi-row INSERT baseline stores the same rows.
#include "ats/db/central/sync.hpp"
#include "central_fixture.hpp"

#include <gtest/gtest.h>

#include <map>

namespace ats::db::central {
namespace sync_test {

using testing::CentralDb;
using testing::StationSpec;
using testing::StationStore;
using testing::sync;

std::string refusals(const SyncReport& r) {
  std::string out;
  for (const auto& x : r.refusals) out += x.what + " " + x.key + ": " + x.reason + "\n";
  return out;
}

/// Every sample of the station store as "guid seq device-serial field…" with reals in
/// shortest round-trip text, and the same from the central store.
std::vector<std::string> local_samples(Database& db) {
  std::vector<std::string> out;
  auto st = Statement::prepare(db, "SELECT r.guid, s.seq, d.serial, s.time_s, s.fixture_temp_c, s.dut_temp_c, "
                                   "s.raw_value, s.raw_unit FROM samples s JOIN runs r ON r.id = s.run_id "
                                   "JOIN devices d ON d.id = s.device_id ORDER BY r.guid, s.seq");
  while (st.value().step_row()) {
    const auto& s = st.value();
    std::string row = s.column_text(0) + " " + std::to_string(s.column_int(1)) + " " + s.column_text(2);
    for (int c : {3, 4, 5, 6}) row += " " + (s.column_is_null(c) ? std::string("NULL") : real_text(s.column_double(c)));
    out.push_back(row + " " + s.column_text(7));
  }
  return out;
}

std::vector<std::string> central_samples(const CentralDb& c) {
  Connection conn = c.connect();
  auto rows = conn.query("SELECT r.guid::text, s.seq, d.serial, s.time_s, s.fixture_temp_c, s.dut_temp_c, s.raw_value, "
                         "s.raw_unit FROM samples s JOIN runs r ON r.id = s.run_id JOIN devices d ON d.id = s.device_id "
                         "ORDER BY r.guid, s.seq");
  std::vector<std::string> out;
  const Rows& x = rows.value();
  for (int i = 0; i < x.size(); ++i) {
    std::string row = x.text(i, 0) + " " + x.text(i, 1) + " " + x.text(i, 2);
    for (int col : {3, 4, 5, 6}) row += " " + (x.is_null(i, col) ? std::string("NULL") : real_text(x.real(i, col)));
    out.push_back(row + " " + x.text(i, 7));
  }
  return out;
}

TEST(Sync, AFirstSyncCarriesEveryTableWholeAndExact) {
  CentralDb central;
  StationStore st;
  const SyncReport r = sync(st, central);
  EXPECT_TRUE(r.refusals.empty()) << refusals(r);
  EXPECT_EQ(r.runs_new, 3);
  EXPECT_EQ(r.sample_rows, 3 * 2 * 50);
  EXPECT_EQ(r.fits_new, 2);
  EXPECT_EQ(r.parameter_runs_new, 3);
  EXPECT_EQ(r.exports_new, 2);
  const std::map<std::string, long long> expected{{"stations", 1}, {"lots", 1},        {"devices", 2},
                                                  {"runs", 3},     {"run_devices", 6}, {"samples", 300},
                                                  {"chamber_log", 30}, {"events", 6},  {"fits", 2},
                                                  {"fit_runs", 6}, {"run_parameters", 12}, {"coefficient_sets", 2}};
  for (const auto& [table, n] : expected) EXPECT_EQ(central.count(table), n) << table;
  // Bit for bit: reals compared through their shortest exact text, NULLs kept.
  EXPECT_EQ(local_samples(st.db), central_samples(central));
  // Text with tabs, backslashes and newlines, timestamps, blobs.
  EXPECT_EQ(central.text("SELECT operator || '|' || notes FROM runs ORDER BY started_at LIMIT 1"),
            "op\ttab\\slash|line one\nline two");
  EXPECT_EQ(central.text("SELECT ats_iso(started_at) FROM runs ORDER BY started_at LIMIT 1"), "2026-03-30T08:00:00.000Z");
  EXPECT_EQ(central.text("SELECT encode(blob, 'hex') FROM coefficient_sets LIMIT 1"), "000102ff5c09");
  EXPECT_EQ(central.text("SELECT crc32 FROM coefficient_sets LIMIT 1"), std::to_string(0xDEADBEEFu));
  EXPECT_EQ(central.text("SELECT count(*) FROM events WHERE message = 'a note with \\ and \t'"), "3");
}

TEST(Sync, ASecondSyncRecognisesEverythingAndWritesNothing) {
  CentralDb central;
  StationStore st;
  (void)sync(st, central);
  const std::string before = central.text("SELECT string_agg(n::text, ',') FROM (SELECT count(*) AS n FROM samples "
                                          "UNION ALL SELECT count(*) FROM runs UNION ALL SELECT count(*) FROM run_parameters) x");
  const SyncReport again = sync(st, central);
  EXPECT_TRUE(again.refusals.empty()) << refusals(again);
  EXPECT_EQ(again.runs_new, 0);
  EXPECT_EQ(again.runs_present, 3);
  EXPECT_EQ(again.fits_present, 2);
  EXPECT_EQ(again.exports_present, 2);
  EXPECT_EQ(again.rows, 0);
  EXPECT_EQ(before, central.text("SELECT string_agg(n::text, ',') FROM (SELECT count(*) AS n FROM samples "
                                 "UNION ALL SELECT count(*) FROM runs UNION ALL SELECT count(*) FROM run_parameters) x"));
}

TEST(Sync, ARunChangedAfterItsSyncIsRefusedWithTheFieldAndNotOverwritten) {
  CentralDb central;
  StationStore st;
  (void)sync(st, central);
  ASSERT_TRUE(st.db.exec("UPDATE runs SET notes = 'edited' WHERE id = " + std::to_string(st.runs[0])));
  ASSERT_TRUE(st.db.exec("DELETE FROM samples WHERE run_id = " + std::to_string(st.runs[1]) + " AND seq = 7"));
  const SyncReport r = sync(st, central);
  ASSERT_EQ(r.refusals.size(), 2u) << refusals(r);
  EXPECT_EQ(r.runs_refused, 2);
  EXPECT_NE(r.refusals[0].reason.find("notes: station 'edited', central 'line one\nline two'"), std::string::npos)
      << refusals(r);
  EXPECT_NE(r.refusals[1].reason.find("samples: station 99, central 100"), std::string::npos) << refusals(r);
  EXPECT_EQ(central.text("SELECT count(*) FROM runs WHERE notes = 'edited'"), "0");
  EXPECT_EQ(central.count("samples"), 300);
}

TEST(Sync, ASerialKnownWithAnotherModelIsRefusedWithItsRunsAndTheRestSyncs) {
  CentralDb central;
  StationStore a;
  (void)sync(a, central);
  StationSpec b_spec;
  b_spec.station = "ST-B";
  b_spec.serial_prefix = "B-";
  StationStore b(b_spec);
  // B also holds A-1, as another model: a mislabelled unit or a typo, never merged.
  ASSERT_TRUE(upsert_device(b.db, {"A-1", "QA-9000", "LOT-1"}));
  NewRun nr;
  nr.station = "ST-B";
  nr.started_at_utc = "2026-05-02T08:00:00.000Z";
  const RowId odd = create_run(b.db, nr).value().id;
  ASSERT_TRUE(add_run_device(b.db, RunDevice{odd, find_device(b.db, "A-1").value().id, 0, 101, 1000.0}));
  ASSERT_TRUE(set_run_status(b.db, odd, RunStatus::completed));
  const SyncReport r = sync(b, central);
  ASSERT_GE(r.refusals.size(), 2u) << refusals(r);
  EXPECT_EQ(r.refusals[0].what, "device");
  EXPECT_NE(r.refusals[0].reason.find("another model: station 'QA-9000', central 'QA-3000'"), std::string::npos)
      << refusals(r);
  EXPECT_EQ(r.runs_refused, 1);
  EXPECT_EQ(r.runs_new, 3) << "B's own runs still sync";
  EXPECT_EQ(central.text("SELECT model FROM devices WHERE serial = 'A-1'"), "QA-3000");
}

TEST(Sync, UnfinishedRunsWaitAndInterruptedOnesSyncWhenAsked) {
  CentralDb central;
  StationStore st;
  ASSERT_TRUE(set_run_status(st.db, st.runs[0], RunStatus::running));
  ASSERT_TRUE(set_run_status(st.db, st.runs[1], RunStatus::interrupted));
  SyncReport r = sync(st, central);
  EXPECT_EQ(r.runs_unfinished, 2);
  EXPECT_EQ(r.runs_new, 1);
  EXPECT_EQ(r.fits_waiting, 2) << "each fit used all three runs";
  SyncOptions o;
  o.include_interrupted = true;
  r = sync(st, central, o);
  EXPECT_EQ(r.runs_unfinished, 1);
  EXPECT_EQ(r.runs_new, 1);
  EXPECT_EQ(central.count("runs"), 2);
}

TEST(Sync, ARefitReplacesTheRunsParametersButTheSameFitWithOtherValuesIsRefused) {
  CentralDb central;
  StationStore st;
  (void)sync(st, central);
  // Same fit, another value: refused.
  ASSERT_TRUE(st.db.exec("UPDATE run_parameters SET value = value * 2 WHERE name = 'sf_tref' AND run_id = " +
                         std::to_string(st.runs[2])));
  SyncReport r = sync(st, central);
  ASSERT_EQ(r.refusals.size(), 2u) << refusals(r);
  EXPECT_EQ(r.refusals[0].what, "parameters");
  EXPECT_NE(r.refusals[0].reason.find("sf_tref: value: station"), std::string::npos) << refusals(r);
  // A new fit of device 1 whose parameters replace the old ones for every run: followed.
  const RowId dev = find_device(st.db, "A-1").value().id;
  NewFit f;
  f.model = "poly3_bias_sf";
  f.result_json = R"({"refit":true})";
  f.device_id = dev;
  f.created_at_utc = "2026-04-20T10:00:00.000Z";
  const RowId fit = insert_fit(st.db, f, st.runs).value();
  ASSERT_TRUE(st.db.exec("UPDATE run_parameters SET fit_id = " + std::to_string(fit) + ", value = value + 1e-6 " +
                         "WHERE device_id = " + std::to_string(dev)));
  r = sync(st, central);
  EXPECT_EQ(r.fits_new, 1);
  EXPECT_EQ(r.parameter_runs_replaced, 3) << refusals(r);
  EXPECT_EQ(central.text("SELECT count(*) FROM run_parameters p JOIN fits f ON f.id = p.fit_id "
                         "WHERE f.result_json = '{\"refit\":true}'"),
            "6");
  EXPECT_EQ(central.count("fits"), 3) << "the earlier fit stays";
}

TEST(Sync, SamplesLandInThePartitionOfTheMonthTheirRunStarted) {
  CentralDb central;
  StationStore st;  // runs start 2026-03-30, 03-31, 04-01
  (void)sync(st, central);
  EXPECT_EQ(central.text("SELECT string_agg(c.relname, ',' ORDER BY c.relname) FROM pg_inherits i "
                         "JOIN pg_class c ON c.oid = i.inhrelid WHERE i.inhparent = 'samples'::regclass"),
            "samples_2026_03,samples_2026_04");
  EXPECT_EQ(central.count("samples_2026_03"), 200);
  EXPECT_EQ(central.count("samples_2026_04"), 100);
}

TEST(Sync, TheMultiRowInsertBaselineStoresTheSameRowsAsCopy) {
  CentralDb by_copy, by_insert;
  StationStore st;
  (void)sync(st, by_copy);
  SyncOptions o;
  o.loader = SampleLoader::insert;
  o.insert_rows_per_statement = 7;  // several statements per run, the last one short
  const SyncReport r = sync(st, by_insert, o);
  EXPECT_EQ(r.sample_rows, 300);
  EXPECT_EQ(central_samples(by_copy), central_samples(by_insert));
}

TEST(Sync, AStoreWithoutTheCentralSchemaIsRefusedWithTheCommandToRun) {
  const std::string name = testing::cluster().create_database("bare");
  auto c = Connection::open(testing::cluster().admin_url(name));
  ASSERT_TRUE(c);
  StationStore st;
  auto r = sync_store(st.db, c.value());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::schema);
  EXPECT_NE(r.error().message.find("central schema version 0, this ats needs"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("ats central init"), std::string::npos);
}

}  // namespace sync_test
}  // namespace ats::db::central
