// End-to-end: `ats run --station FILE` on the virtual rig (in this process, stepped
// time). The run's instruments are recorded in run_instruments with the identity
// each reported (the rig scanner's and positioner's *IDN? answers) and its endpoint;
// an instrument of the station file past its calibration due date refuses the run
// before anything is driven, and --allow-expired-calibration lets the same run go
// on, recorded on the row and in an event.
#include "ats/db/database.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/run_instruments.hpp"
#include "ats/db/statement.hpp"
#include "ats/station/plan/station_file.hpp"
#include "ats/station/rig/rig.hpp"
#include "ats/station/rig/sim_positioner_server.hpp"
#include "ats/station/rig/sim_scanner_server.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/run_store.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using namespace ats;

namespace run_instruments_e2e {

// Wall time any one `ats run` of e2e-short.toml may take before the test gives up.
constexpr auto kRunLimit = std::chrono::seconds(240);

fs::path write_plan(const fs::path& dir) {
  return test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e");
}

/// A station file whose scanner is the rig's (by the serial its *IDN? reports), due on `due`.
fs::path write_station(const fs::path& dir, const std::string& due, const std::string& scanner_serial) {
  const fs::path p = dir / "station.toml";
  test::write_file(p, "[station]\nid = \"RIG-1\"\n\n"
                      "[[instrument]]\nrole = \"scanner\"\nasset = \"AT-0042\"\nserial = \"" + scanner_serial +
                      "\"\nmodel = \"SIM-SCANNER\"\ncalibration_due = " + due + "\nchannels = [101, 102, 103, 104]\n\n"
                      "[[instrument]]\nrole = \"chamber\"\nasset = \"CH-7\"\ncalibration_due = 2999-12-31\n"
                      "sensors = [\"air\", \"product\"]\n");
  return p;
}

test::Ran run(const fs::path& plan, const fs::path& db, const fs::path& station, const station::VirtualRig& rig,
              const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"run",       plan.string(), "--db", db.string(), "--json", "--chamber",
                                rig.endpoints().chamber, "--station", station.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return test::run_ats(args, {}, kRunLimit);
}

std::vector<db::RunInstrument> rows_of(const fs::path& db_path, db::RowId run_id) {
  auto db = db::Database::open(db_path);
  EXPECT_TRUE(db) << db.error().message;
  auto rows = db::run_instruments_for_run(db.value(), run_id);
  EXPECT_TRUE(rows) << rows.error().message;
  return rows.value_or(std::vector<db::RunInstrument>{});
}

const db::RunInstrument* role(const std::vector<db::RunInstrument>& rows, const std::string& r) {
  for (const auto& row : rows)
    if (row.role == r) return &row;
  return nullptr;
}

std::int64_t count(const fs::path& db_path, const std::string& sql) {
  auto db = db::Database::open(db_path);
  EXPECT_TRUE(db);
  auto n = db.value().query_int(sql);
  EXPECT_TRUE(n) << sql;
  return n.value_or(-1);
}

TEST(RunInstrumentsEndToEnd, ARunRecordsTheScannersIdnAndEveryEndpointAndMatchesTheStationFileBySerial) {
  test::TempDir dir("ats-instr");
  const fs::path plan = write_plan(dir.path());
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  const std::string scanner_idn = station::SimScannerOptions{}.identity;
  const std::string positioner_idn = station::SimPositionerOptions{}.identity;
  const fs::path db = dir / "ats.db";
  const auto r = run(plan, db, write_station(dir.path(), "2999-12-31", station::identity_serial(scanner_idn)), *rig,
                     {"--operator", "dana"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;

  const test::StoredRun s = test::read_stored_run(db);
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_EQ(s.run.operator_name, "dana") << "--operator wins over the plan's [station] operator";
  const auto rows = rows_of(db, s.run.id);
  ASSERT_EQ(rows.size(), 3u) << "chamber, scanner, positioner";
  const auto* scanner = role(rows, "scanner");
  ASSERT_NE(scanner, nullptr);
  EXPECT_EQ(scanner->identity, scanner_idn) << "what the rig's scanner answered to *IDN?";
  EXPECT_EQ(scanner->serial, station::identity_serial(scanner_idn));
  EXPECT_NE(scanner->endpoint.find(rig->endpoints().scanner), std::string::npos) << scanner->endpoint;
  EXPECT_EQ(scanner->asset, "AT-0042");
  EXPECT_EQ(scanner->matched_by, "serial");
  EXPECT_EQ(scanner->calibration, "ok");
  EXPECT_EQ(scanner->calibration_due, "2999-12-31");
  EXPECT_EQ(scanner->time_s, 0.0);
  const auto* positioner = role(rows, "positioner");
  ASSERT_NE(positioner, nullptr);
  EXPECT_EQ(positioner->identity, positioner_idn);
  EXPECT_NE(positioner->endpoint.find(rig->endpoints().positioner), std::string::npos) << positioner->endpoint;
  EXPECT_EQ(positioner->matched_by, "none") << "the station file names no positioner";
  EXPECT_FALSE(positioner->asset.has_value());
  const auto* chamber = role(rows, "chamber");
  ASSERT_NE(chamber, nullptr);
  EXPECT_NE(chamber->endpoint.find(":" + std::to_string(rig->endpoints().chamber_port)), std::string::npos)
      << chamber->endpoint;
  EXPECT_EQ(chamber->asset, "CH-7") << "the only chamber of the file, matched by role";
  EXPECT_EQ(chamber->matched_by, "role");
  EXPECT_TRUE(s.has_event(db::EventKind::warning, "instruments: the positioner at")) << s.event_dump();
}

TEST(RunInstrumentsEndToEnd, AnExpiredCalibrationRefusesTheRunBeforeAnythingIsDrivenAndTheFlagAllowsItRecorded) {
  test::TempDir dir("ats-instr");
  const fs::path plan = write_plan(dir.path());
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  const std::string serial = station::identity_serial(station::SimScannerOptions{}.identity);
  const fs::path station_file = write_station(dir.path(), "2001-02-03", serial);
  const fs::path db = dir / "ats.db";
  const double sim_before_s = rig->sim_time_s();
  const double setpoint_before_c = rig->chamber_server().with_model([](auto& m) { return m.setpoint_c(); });

  const auto refused = run(plan, db, station_file, *rig);
  EXPECT_EQ(refused.code, 1) << refused.out << refused.err;
  for (const char* part : {"calibration expired", "scanner asset AT-0042", "due 2001-02-03", "--allow-expired-calibration"})
    EXPECT_NE(refused.err.find(part), std::string::npos) << part << "\n" << refused.err;
  // Nothing driven: no scan read, no setpoint written, the chamber not started, no time stepped.
  EXPECT_EQ(rig->scanner_server().reads_served(), 0);
  EXPECT_EQ(rig->sim_time_s(), sim_before_s);
  EXPECT_EQ(rig->chamber_server().with_model([](auto& m) { return m.setpoint_c(); }), setpoint_before_c);
  EXPECT_FALSE(rig->chamber_server().with_model([](auto& m) { return m.running(); }));
  // Nothing stored but what says why: the aborted run, its refusal and its instruments.
  const test::StoredRun s = test::read_stored_run(db);
  EXPECT_EQ(s.run.status, db::RunStatus::aborted);
  EXPECT_TRUE(s.samples.empty());
  EXPECT_TRUE(s.chamber_log.empty());
  ASSERT_EQ(s.events.size(), 1u) << s.event_dump();
  EXPECT_TRUE(s.has_event(db::EventKind::fault, "refused: calibration expired")) << s.event_dump();
  const auto refused_rows = rows_of(db, s.run.id);
  const auto* scanner = role(refused_rows, "scanner");
  ASSERT_NE(scanner, nullptr);
  EXPECT_EQ(scanner->calibration, "expired");
  EXPECT_FALSE(scanner->expired_allowed);

  const auto allowed = run(plan, db, station_file, *rig, {"--allow-expired-calibration"});
  ASSERT_EQ(allowed.code, 0) << allowed.out << allowed.err;
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs WHERE status = 'completed'"), 1);
  const db::RowId run_id = count(db, "SELECT id FROM runs WHERE status = 'completed'");
  const auto rows = rows_of(db, run_id);
  scanner = role(rows, "scanner");
  ASSERT_NE(scanner, nullptr);
  EXPECT_EQ(scanner->calibration, "expired");
  EXPECT_TRUE(scanner->expired_allowed);
  EXPECT_EQ(count(db, "SELECT count(*) FROM events WHERE run_id = " + std::to_string(run_id) +
                          " AND kind = 'warning' AND message LIKE 'calibration expired, run allowed by "
                          "--allow-expired-calibration: the scanner asset AT-0042%'"),
            1);
}

}  // namespace run_instruments_e2e
