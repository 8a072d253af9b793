// csv_import_test.cpp — `ats import` CSV: parsing, validation, mapping and all-or-nothing writes.
#include "ats/db/csv_import.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"

#include "ats/test/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace ats::db {
namespace {

using ::testing::HasSubstr;
using test::TempDir;

const std::filesystem::path kFixtures = std::filesystem::path(ATS_SOURCE_DIR) / "fixtures" / "csv";

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

constexpr std::string_view kHeader = "device,time_s,temp_c,input_g,output[mA]\n";

/// The first issue's text, "" if none.
std::string first_issue(const CsvCheck& c) { return c.issues.empty() ? "" : format_csv_issue("f.csv", c.issues[0]); }

// ---- parsing and validation (no database) -----------------------------------

TEST(CsvCheck, GoodTwoOrientationFixtureChecksCleanWithBothDevices) {
  const std::string text = read_file(kFixtures / "good_two_orientation.csv");
  const CsvCheck c = check_csv(text);
  ASSERT_TRUE(c.ok()) << first_issue(c);
  ASSERT_EQ(c.devices.size(), 2u);
  EXPECT_EQ(c.devices[0].serial, "SN-IMP-001");
  EXPECT_EQ(c.devices[1].serial, "SN-IMP-002");
  EXPECT_EQ(c.devices[0].samples + c.devices[1].samples, c.rows);
  EXPECT_EQ(c.output_unit, "mA");
  EXPECT_EQ(c.station, "ST-EXT-02");
  EXPECT_EQ(c.lot, "L-IMPORT-1");
  EXPECT_EQ(c.started_at_utc, "2026-11-30T08:00:00.000Z");
  EXPECT_EQ(c.content_hash.size(), 16u);
}

TEST(CsvCheck, ColumnsMayComeInAnyOrderAndCase) {
  const CsvCheck c = check_csv("Output[mA], INPUT_G ,device,temp_c,time_s\n1.3,1,SN1,20,0\n1.3,1,SN1,20,10\n");
  ASSERT_TRUE(c.ok()) << first_issue(c);
  EXPECT_EQ(c.rows, 2);
  EXPECT_EQ(c.devices[0].last_time_s, 10.0);
}

TEST(CsvCheck, UnknownColumnIsNamedWithTheAcceptedOnes) {
  const CsvCheck c = check_csv("device,time_s,tmp_c,input_g,output[mA]\nSN1,0,20,1,1.3\n");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.issues[0].line, 1u);
  EXPECT_EQ(c.issues[0].column, "tmp_c");
  EXPECT_THAT(c.issues[0].message, HasSubstr("unknown column; accepted: device, time_s, temp_c"));
}

TEST(CsvCheck, MissingRequiredColumnIsReported) {
  const CsvCheck c = check_csv("device,time_s,temp_c,output[mA]\nSN1,0,20,1.3\n");
  ASSERT_EQ(c.issue_count, 1u);
  EXPECT_EQ(c.issues[0].column, "input_g");
  EXPECT_THAT(c.issues[0].message, HasSubstr("missing required column"));
}

TEST(CsvCheck, DuplicateColumnNamesBothFields) {
  const CsvCheck c = check_csv("device,time_s,temp_c,input_g,TIME_S,output[mA]\nSN1,0,20,1,0,1.3\n");
  ASSERT_EQ(c.issue_count, 1u);
  EXPECT_THAT(c.issues[0].message, HasSubstr("appears twice (fields 2 and 5)"));
}

TEST(CsvCheck, OutputNeedsAnAcceptedUnitInTheHeader) {
  const CsvCheck none = check_csv("device,time_s,temp_c,input_g,output\nSN1,0,20,1,1.3\n");
  ASSERT_EQ(none.issue_count, 1u) << "a unitless output is one issue, not also a missing column";
  EXPECT_THAT(none.issues[0].message, HasSubstr("output[mA] or output[V]"));
  const CsvCheck ua = check_csv("device,time_s,temp_c,input_g,output[uA]\nSN1,0,20,1,1300\n");
  ASSERT_EQ(ua.issue_count, 1u);
  EXPECT_THAT(ua.issues[0].message, HasSubstr("unit 'uA' not accepted"));
}

TEST(CsvCheck, NonNumericValueNamesLineColumnAndTextFound) {
  const std::string text = std::string(kHeader) + "SN1,0,20,1,1.3\nSN1,10,warm,1,1.3\n";
  const CsvCheck c = check_csv(text);
  ASSERT_EQ(c.issue_count, 1u);
  EXPECT_EQ(format_csv_issue("f.csv", c.issues[0]),
            "f.csv:3: column 'temp_c': expected a finite number, a temperature in degC, got \"warm\"");
}

TEST(CsvCheck, NonFiniteAndEmptyValuesAreRefused) {
  const std::string text = std::string(kHeader) + "SN1,0,20,1,nan\nSN1,10,20,inf,1.3\nSN1,20,,1,1.3\n";
  const CsvCheck c = check_csv(text);
  ASSERT_EQ(c.issue_count, 3u);
  EXPECT_EQ(c.issues[0].line, 2u);
  EXPECT_EQ(c.issues[0].column, "output[mA]");
  EXPECT_EQ(c.issues[1].column, "input_g");
  EXPECT_THAT(c.issues[2].message, HasSubstr("got an empty field"));
}

TEST(CsvCheck, TimeMustIncreasePerDeviceButDevicesMayInterleave) {
  const std::string ok = std::string(kHeader) + "A,0,20,1,1.3\nB,0,20,1,1.3\nA,5,20,1,1.3\nB,5,20,1,1.3\n";
  EXPECT_TRUE(check_csv(ok).ok());
  const std::string bad = std::string(kHeader) + "A,0,20,1,1.3\nB,9,20,1,1.3\nA,5,20,1,1.3\nA,5,20,1,1.3\n";
  const CsvCheck c = check_csv(bad);
  ASSERT_EQ(c.issue_count, 1u);
  EXPECT_EQ(c.issues[0].line, 5u);
  EXPECT_THAT(c.issues[0].message, HasSubstr("expected a time after 5 s (line 4, the previous row of device A)"));
}

TEST(CsvCheck, AccelerationBeyondThePhysicalLimitIsRefused) {
  const CsvCheck c = check_csv(std::string(kHeader) + "A,0,20,9.81,12.7\n");
  ASSERT_EQ(c.issue_count, 1u);
  EXPECT_THAT(c.issues[0].message, HasSubstr("expected an acceleration in g in [-1.5, 1.5], got \"9.81\""));
}

TEST(CsvCheck, EmptyFileAndHeaderWithoutRowsAreRefused) {
  EXPECT_THAT(first_issue(check_csv("")), HasSubstr("empty file"));
  EXPECT_THAT(first_issue(check_csv("# station: X\n\n")), HasSubstr("no header line"));
  EXPECT_THAT(first_issue(check_csv(std::string(kHeader))), HasSubstr("no data rows after the header (line 1)"));
}

TEST(CsvCheck, WrongFieldCountNamesBothCounts) {
  const CsvCheck c = check_csv(std::string(kHeader) + "A,0,20,1\n");
  ASSERT_EQ(c.issue_count, 1u);
  EXPECT_THAT(c.issues[0].message, HasSubstr("expected 5 fields as in the header (line 1), got 4"));
}

TEST(CsvCheck, VoltsNeedALoadFromMetadataOptionOrColumn) {
  const std::string body = "device,time_s,temp_c,input_g,output[V]\nA,0,20,1,0.325\n";
  EXPECT_THAT(first_issue(check_csv(body)), HasSubstr("readings in V need the load resistor"));
  const CsvCheck meta = check_csv("# load_ohm: 250\n" + body);
  ASSERT_TRUE(meta.ok()) << first_issue(meta);
  EXPECT_EQ(meta.devices[0].load_ohm, 250.0);
  CsvImportOptions opt;
  opt.load_ohm = 249.5;
  EXPECT_EQ(check_csv("# load_ohm: 250\n" + body, opt).devices[0].load_ohm, 249.5) << "the option overrides";
  const CsvCheck col = check_csv("# load_ohm: 250\ndevice,time_s,temp_c,input_g,output[V],load_ohm\nA,0,20,1,0.3,251\n", opt);
  ASSERT_TRUE(col.ok()) << first_issue(col);
  EXPECT_EQ(col.devices[0].load_ohm, 251.0) << "the column wins";
}

TEST(CsvCheck, IssuesAreCappedButAllCounted) {
  std::string text(kHeader);
  for (int i = 0; i < 30; ++i) text += "A," + std::to_string(i) + ",hot,1,1.3\n";
  const CsvCheck c = check_csv(text);
  EXPECT_EQ(c.issue_count, 30u);
  EXPECT_EQ(c.issues.size(), kCsvDefaultMaxIssues);
  EXPECT_EQ(c.issues.back().line, 21u) << "the first ones, in line order";
}

TEST(CsvCheck, MetadataTypoIsAnErrorAndFreeCommentsAreKept) {
  const std::string rows = std::string(kHeader) + "A,0,20,1,1.3\n";
  EXPECT_THAT(first_issue(check_csv("# opertor: ivanova\n" + rows)), HasSubstr("did you mean 'operator'"));
  const CsvCheck c = check_csv("# exported by LabVIEW 2019: v3\n# broken: nothing\n#\n" + rows);
  ASSERT_TRUE(c.ok()) << first_issue(c);
  EXPECT_EQ(c.comments, (std::vector<std::string>{"exported by LabVIEW 2019: v3", "broken: nothing"}));
}

TEST(CsvCheck, QuotedFieldsCrlfAndByteOrderMarkAreRead) {
  const CsvCheck c = check_csv("\xEF\xBB\xBF\"device\",time_s,temp_c,input_g,output[mA]\r\n\"SN,1 \"\"x\"\"\",0,20,1,1.3\r\n");
  ASSERT_TRUE(c.ok()) << first_issue(c);
  EXPECT_EQ(c.devices[0].serial, "SN,1 \"x\"");
}

TEST(CsvCheck, OptionsOverrideMetadata) {
  CsvImportOptions opt;
  opt.station = "ST-9";
  opt.lot = "L-9";
  const CsvCheck c = check_csv("# station: ST-1\n# lot: L-1\n# model: M-1\n" + std::string(kHeader) + "A,0,20,1,1.3\n", opt);
  EXPECT_EQ(c.station, "ST-9");
  EXPECT_EQ(c.lot, "L-9");
  EXPECT_EQ(c.model, "M-1");
}

TEST(CsvCheck, StartedAtMustBeUtcIso8601) {
  const std::string rows = std::string(kHeader) + "A,0,20,1,1.3\n";
  EXPECT_THAT(first_issue(check_csv("# started_at: 30.11.2026 08:00\n" + rows)),
              HasSubstr("expected UTC ISO-8601"));
  EXPECT_FALSE(check_csv("# started_at: 2026-02-30T08:00:00Z\n" + rows).ok()) << "no 30 February";
  EXPECT_FALSE(check_csv("# started_at: 2026-11-30T08:00:00+03:00\n" + rows).ok()) << "UTC only";
  EXPECT_EQ(check_csv("# started_at: 2026-11-30T08:00:00.25+00:00\n" + rows).started_at_utc,
            "2026-11-30T08:00:00.250Z");
}

/// Each broken fixture: the line and column of its first issue, and a phrase of the message.
struct BrokenCase {
  const char* file;
  std::size_t line;
  const char* column;
  const char* phrase;
};

class CsvBrokenFixture : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(CsvBrokenFixture, IsRefusedAtTheRightLineAndColumn) {
  const BrokenCase& k = GetParam();
  const CsvCheck c = check_csv(read_file(kFixtures / "broken" / k.file));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.issues[0].line, k.line) << first_issue(c);
  EXPECT_EQ(c.issues[0].column, k.column) << first_issue(c);
  EXPECT_THAT(c.issues[0].message, HasSubstr(k.phrase));
}

INSTANTIATE_TEST_SUITE_P(
    EveryErrorKind, CsvBrokenFixture,
    ::testing::Values(BrokenCase{"unknown_column.csv", 2, "tmp_c", "unknown column"},
                      BrokenCase{"missing_column.csv", 2, "input_g", "missing required column"},
                      BrokenCase{"duplicate_column.csv", 2, "time_s", "appears twice"},
                      BrokenCase{"output_without_unit.csv", 2, "output", "needs its unit"},
                      BrokenCase{"output_bad_unit.csv", 2, "output[uA]", "not accepted"},
                      BrokenCase{"non_numeric.csv", 5, "temp_c", "got \"warm\""},
                      BrokenCase{"non_finite.csv", 4, "output[mA]", "got \"nan\""},
                      BrokenCase{"time_not_increasing.csv", 6, "time_s", "expected a time after 20 s"},
                      BrokenCase{"input_out_of_range.csv", 4, "input_g", "[-1.5, 1.5]"},
                      BrokenCase{"empty.csv", 0, "", "empty file"},
                      BrokenCase{"header_only.csv", 0, "", "no data rows"},
                      BrokenCase{"wrong_field_count.csv", 4, "", "expected 5 fields"},
                      BrokenCase{"volts_without_load.csv", 2, "output[V]", "need the load resistor"},
                      BrokenCase{"bad_started_at.csv", 2, "", "UTC ISO-8601"},
                      BrokenCase{"unknown_metadata.csv", 2, "", "did you mean 'operator'"},
                      BrokenCase{"load_changes.csv", 4, "load_ohm", "same load of 250 ohm as line 3"},
                      BrokenCase{"many_errors.csv", 3, "temp_c", "got \"hot\""}));

// ---- writing (one transaction) ------------------------------------------------

/// Row counts of every table an import touches, and the devices' model/lot: equal
/// snapshots before and after mean the store was left untouched.
std::vector<std::string> store_snapshot(Database& db) {
  std::vector<std::string> out;
  for (const char* t : {"stations", "lots", "devices", "runs", "run_devices", "samples", "events"}) {
    out.push_back(std::string(t) + "=" + std::to_string(db.query_int(std::string("SELECT count(*) FROM ") + t).value()));
  }
  auto st = Statement::prepare(db, "SELECT serial, model, coalesce(lot_id, 0) FROM devices ORDER BY id");
  while (st.value().step_row()) {
    out.push_back(st.value().column_text(0) + "/" + st.value().column_text(1) + "/" +
                  std::to_string(st.value().column_int(2)));
  }
  return out;
}

struct CsvStore : ::testing::Test {
  TempDir dir;
  Database db = Database::open(dir / "ats.db").value();
  const std::string good = read_file(kFixtures / "good_two_orientation.csv");
};

TEST_F(CsvStore, ImportWritesOneCompletedImportRunWithEverySample) {
  const auto r = import_csv(db, kFixtures / "good_two_orientation.csv");
  ASSERT_TRUE(r.ok()) << (r.check.issues.empty() ? "" : r.check.issues[0].message)
                      << (r.store_error ? r.store_error->message : "");
  const auto run = find_run(db, r.run.id).value();
  EXPECT_EQ(run.guid, r.run.guid);
  EXPECT_EQ(run.status, RunStatus::completed);
  EXPECT_EQ(run.station, "ST-EXT-02");
  EXPECT_EQ(run.operator_name, "generator");
  EXPECT_EQ(run.started_at_utc, "2026-11-30T08:00:00.000Z");
  EXPECT_THAT(run.plan_toml, HasSubstr("content_fnv1a64 = \"" + r.check.content_hash + "\""));
  auto src = Statement::prepare(db, "SELECT source, source_file, ended_at FROM runs WHERE id = ?").value();
  src.bind(1, r.run.id);
  ASSERT_TRUE(src.step_row());
  EXPECT_EQ(src.column_text(0), "import");
  EXPECT_EQ(src.column_text(1), (kFixtures / "good_two_orientation.csv").string());
  // ended_at = started_at + the last time_s of the file (13801 s = 3 h 50 min 1 s).
  EXPECT_EQ(src.column_text(2), "2026-11-30T11:50:01.000Z");
  EXPECT_EQ(db.query_int("SELECT count(*) FROM samples WHERE run_id = " + std::to_string(r.run.id)).value(), r.check.rows);
  EXPECT_EQ(list_run_devices(db, r.run.id).value().size(), 2u);
  EXPECT_EQ(find_device(db, "SN-IMP-002").value().lot, "L-IMPORT-1");
  EXPECT_EQ(find_device(db, "SN-IMP-002").value().model, "QA-SIM");
  EXPECT_EQ(db.query_int("SELECT min(seq) FROM samples").value(), 0);
  EXPECT_EQ(db.query_int("SELECT max(seq) FROM samples").value(), r.check.rows - 1);
}

TEST_F(CsvStore, EachColumnLandsInItsSamplesColumn) {
  const std::string text =
      "device,output[mA],time_s,temp_c,case_temp_c,input_g,pendulous_g,output_axis_g,position,setpoint_c,"
      "air_temp_c,cycle,segment\nSN-M,1.25,12.5,21.5,20.5,0.5,0.866,0.01,60,25,24,2,3\n";
  const auto r = import_csv_text(db, text, "m.csv");
  ASSERT_TRUE(r.ok()) << first_issue(r.check);
  auto st = Statement::prepare(db, "SELECT time_s, dut_temp_c, fixture_temp_c, input_g, pendulous_g, output_axis_g, "
                                   "position_deg, setpoint_c, air_temp_c, cycle, segment, raw_value, raw_unit, "
                                   "device_id FROM samples").value();
  ASSERT_TRUE(st.step_row());
  const std::vector<double> expected{12.5, 21.5, 20.5, 0.5, 0.866, 0.01, 60, 25, 24, 2, 3, 1.25};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(st.column_double(i), expected[static_cast<std::size_t>(i)]) << "column " << i;
  EXPECT_EQ(st.column_text(12), "mA");
  EXPECT_EQ(st.column_int(13), find_device(db, "SN-M").value().id);
}

TEST_F(CsvStore, AbsentOptionalColumnsAreStoredAsDocumented) {
  const auto r = import_csv_text(db, std::string(kHeader) + "SN-A,0,20,-1,-1.3\n", "a.csv");
  ASSERT_TRUE(r.ok()) << first_issue(r.check);
  auto st = Statement::prepare(db, "SELECT fixture_temp_c IS NULL, pendulous_g, output_axis_g, position_deg IS NULL, "
                                   "setpoint_c IS NULL, air_temp_c IS NULL, cycle, segment, input_g FROM samples").value();
  ASSERT_TRUE(st.step_row());
  EXPECT_EQ(st.column_int(0), 1) << "case_temp_c absent -> fixture_temp_c NULL";
  EXPECT_EQ(st.column_double(1), 0.0) << "pendulous_g absent -> 0";
  EXPECT_FALSE(st.column_is_null(1));
  EXPECT_EQ(st.column_double(2), 0.0) << "output_axis_g absent -> 0";
  EXPECT_EQ(st.column_int(3), 1) << "position absent -> NULL";
  EXPECT_EQ(st.column_int(4), 1);
  EXPECT_EQ(st.column_int(5), 1);
  EXPECT_EQ(st.column_int(6), 0);
  EXPECT_EQ(st.column_int(7), 0);
  EXPECT_EQ(st.column_double(8), -1.0);
}

TEST(CsvCheck, ATemperatureIsNeededTheDeviceSensorOrTheCase) {
  // neither temp_c nor case_temp_c: refused, naming both
  const CsvCheck none = check_csv("device,time_s,input_g,output[mA]\nSN1,0,1,1.3\n");
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(first_issue(none), HasSubstr("temp_c or case_temp_c"));
  // the case temperature alone is a run whose lag the fit finds
  const CsvCheck case_only = check_csv("device,time_s,case_temp_c,input_g,output[mA]\nSN1,0,20,1,1.3\n");
  ASSERT_TRUE(case_only.ok()) << first_issue(case_only);
  EXPECT_EQ(case_only.temperature_source, "case");
  EXPECT_EQ(check_csv(std::string(kHeader) + "SN1,0,20,1,1.3\n").temperature_source, "device_sensor");
}

TEST(CsvCheck, TemperatureSourceMetadataSaysWhatTempCIsAndIsChecked) {
  const CsvCheck c = check_csv("# temperature_source: case\n" + std::string(kHeader) + "SN1,0,20,1,1.3\n");
  ASSERT_TRUE(c.ok()) << first_issue(c);
  EXPECT_EQ(c.temperature_source, "case");
  const CsvCheck both = check_csv("# temperature_source: case\ndevice,time_s,temp_c,case_temp_c,input_g,output[mA]\n"
                                  "SN1,0,20,20,1,1.3\n");
  ASSERT_FALSE(both.ok());
  EXPECT_THAT(first_issue(both), HasSubstr("in one column, temp_c or case_temp_c, not both"));
  const CsvCheck bad = check_csv("# temperature_source: fixture\n" + std::string(kHeader) + "SN1,0,20,1,1.3\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(first_issue(bad), HasSubstr("expected device_sensor"));
}

TEST_F(CsvStore, ACaseTemperatureIsStoredAsTheFixtureTemperatureWithNoDeviceSensor) {
  // GIVEN the case temperature as case_temp_c, and in another file as temp_c marked case
  const auto a = import_csv_text(db, "device,time_s,case_temp_c,input_g,output[mA]\nSN-C1,0,21.5,1,1.3\n", "a.csv");
  const auto b = import_csv_text(
      db, "# temperature_source: case\ndevice,time_s,temp_c,input_g,output[mA]\nSN-C2,0,22.5,1,1.3\n", "b.csv");
  ASSERT_TRUE(a.ok() && b.ok()) << first_issue(a.check) << first_issue(b.check);
  // THEN both land in fixture_temp_c, dut_temp_c stays NULL (the fit lags the case), and
  // the run's snapshot says which temperature the file had
  auto st = Statement::prepare(db, "SELECT dut_temp_c IS NULL, fixture_temp_c FROM samples ORDER BY run_id").value();
  for (double expected : {21.5, 22.5}) {
    ASSERT_TRUE(st.step_row());
    EXPECT_EQ(st.column_int(0), 1);
    EXPECT_EQ(st.column_double(1), expected);
  }
  EXPECT_THAT(find_run(db, b.run.id).value().plan_toml, HasSubstr("temperature_source = \"case\""));
}

TEST_F(CsvStore, VoltsAreKeptAsReadWithTheLoadInRunDevices) {
  const auto r = import_csv(db, kFixtures / "good_volts.csv");
  ASSERT_TRUE(r.ok()) << first_issue(r.check);
  const auto rds = list_run_devices(db, r.run.id).value();
  ASSERT_EQ(rds.size(), 1u);
  EXPECT_EQ(rds[0].load_ohm, 250.0);
  EXPECT_EQ(db.query_int("SELECT count(*) FROM samples WHERE raw_unit = 'V' AND raw_value BETWEEN 0.3 AND 0.35").value(),
            db.query_int("SELECT count(*) FROM samples WHERE input_g = 1").value())
      << "+1 g readings near 1.3 mA/g x 250 ohm = 0.325 V, not converted";
}

TEST_F(CsvStore, OneBadRowAtTheEndImportsNothingAndLeavesTheStoreUntouched) {
  ASSERT_TRUE(import_csv_text(db, std::string(kHeader) + "SN-OLD,0,20,1,1.3\n", "old.csv").ok());
  const auto before = store_snapshot(db);
  CsvImportOptions opt;
  opt.model = "CHANGED";  // would update SN-OLD's model if anything were written
  const auto r = import_csv_text(db, good + "SN-OLD,99999,20,20,1,0,0,oops\n", "late_error.csv", opt);
  EXPECT_EQ(r.failure, CsvImportFailure::bad_input);
  ASSERT_EQ(r.check.issue_count, 1u);
  EXPECT_EQ(r.check.issues[0].line, static_cast<std::size_t>(std::count(good.begin(), good.end(), '\n') + 1));
  EXPECT_EQ(r.check.issues[0].column, "output[mA]");
  EXPECT_EQ(store_snapshot(db), before);
}

TEST_F(CsvStore, AFailureWhileWritingRollsEverythingBack) {
  ASSERT_TRUE(import_csv_text(db, std::string(kHeader) + "SN-OLD,0,20,1,1.3\n", "old.csv").ok());
  const auto before = store_snapshot(db);
  // The database refuses the 500th sample (seq 499) of the next import, deep inside the transaction.
  ASSERT_TRUE(db.exec("CREATE TRIGGER fail_mid_import BEFORE INSERT ON samples WHEN NEW.seq = 499 "
                      "BEGIN SELECT RAISE(ABORT, 'injected failure'); END"));
  CsvImportOptions opt;
  opt.lot = "L-NEW";
  const auto r = import_csv_text(db, good, "good.csv", opt);
  ASSERT_EQ(r.failure, CsvImportFailure::store);
  EXPECT_THAT(r.store_error->message, HasSubstr("injected failure"));
  EXPECT_THAT(r.store_error->message, HasSubstr("seq"));
  ASSERT_TRUE(db.exec("DROP TRIGGER fail_mid_import"));
  EXPECT_EQ(store_snapshot(db), before);
  EXPECT_EQ(db.query_int("SELECT count(*) FROM lots WHERE name = 'L-NEW'").value(), 0);
  EXPECT_TRUE(import_csv_text(db, good, "good.csv").ok()) << "the connection is usable afterwards";
}

TEST_F(CsvStore, TheSameContentIsNotImportedTwiceEvenFromAnotherPath) {
  const auto first = import_csv_text(db, good, "a/good.csv");
  ASSERT_TRUE(first.ok());
  const auto before = store_snapshot(db);
  const auto again = import_csv_text(db, good, "b/copy.csv");
  ASSERT_EQ(again.failure, CsvImportFailure::duplicate);
  ASSERT_TRUE(again.existing.has_value());
  EXPECT_EQ(again.existing->guid, first.run.guid);
  EXPECT_THAT(again.check.issues[0].message, HasSubstr("already imported as run " + std::to_string(first.run.id)));
  EXPECT_EQ(store_snapshot(db), before);
  EXPECT_TRUE(import_csv_text(db, good + "SN-IMP-001,99999,20,20,1,0,0,1.3\n", "c.csv").ok()) << "other content imports";
}

TEST_F(CsvStore, AMissingFileIsUnreadable) {
  const auto r = import_csv(db, dir / "nope.csv");
  EXPECT_EQ(r.failure, CsvImportFailure::unreadable);
  EXPECT_THAT(r.check.issues[0].message, HasSubstr("no such file"));
}

}  // namespace
}  // namespace ats::db
