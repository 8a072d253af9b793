// database_test.cpp — open, migrations, version checks, pragmas, default path.
#include "ats/db/database.hpp"
#include "ats/db/migrations.hpp"
#include "ats/db/repository.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>

namespace ats::db {
namespace {

using test::TempDir;

int raw_user_version(const std::filesystem::path& p) {
  auto v = read_schema_version(p);
  EXPECT_TRUE(v) << (v ? "" : v.error().message);
  return v ? v.value() : -1;
}

void set_raw_user_version(const std::filesystem::path& p, int version) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(p.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, ("PRAGMA user_version = " + std::to_string(version)).c_str(), nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
}

TEST(Database, OpeningAMissingFileCreatesItsDirectoriesAndMigratesToTheCurrentSchema) {
  TempDir dir;
  const auto path = dir / "nested/deeper/ats.db";
  auto db = Database::open(path);
  ASSERT_TRUE(db) << db.error().message;
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(db.value().schema_version(), kSchemaVersion);
  EXPECT_EQ(db.value().query_int("PRAGMA user_version").value(), kSchemaVersion);
  for (const char* table : {"stations", "lots", "devices", "runs", "run_devices", "samples",
                            "chamber_log", "events", "fits", "fit_runs", "coefficient_sets",
                            "run_parameters", "schema_migrations"}) {
    EXPECT_EQ(db.value()
                  .query_int(std::string("SELECT count(*) FROM sqlite_master WHERE type='table' AND name='") +
                             table + "'")
                  .value(),
              1)
        << table;
  }
  EXPECT_GE(db.value().query_int("SELECT count(*) FROM sqlite_master WHERE type='view' AND name LIKE 'v\\_%' ESCAPE '\\'").value(), 5);
  EXPECT_EQ(db.value().query_int("SELECT count(*) FROM schema_migrations").value(), kSchemaVersion);
}

TEST(Database, ReopeningAnExistingFileKeepsItsDataAndAppliesNoMigrationTwice) {
  TempDir dir;
  const auto path = dir / "ats.db";
  {
    auto db = Database::open(path);
    ASSERT_TRUE(db) << db.error().message;
    ASSERT_TRUE(upsert_station(db.value(), "ST-1"));
  }
  auto again = Database::open(path);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again.value().schema_version(), kSchemaVersion);
  EXPECT_EQ(again.value().query_int("SELECT count(*) FROM stations WHERE name = 'ST-1'").value(), 1);
  EXPECT_EQ(again.value().query_int("SELECT count(*) FROM schema_migrations").value(), kSchemaVersion);
}

TEST(Database, OpenSetsWalModeSynchronousNormalAndForeignKeys) {
  TempDir dir;
  auto db = Database::open(dir / "ats.db");
  ASSERT_TRUE(db) << db.error().message;
  auto st = db.value().query_int("SELECT count(*) FROM pragma_journal_mode WHERE journal_mode = 'wal'");
  EXPECT_EQ(st.value(), 1);
  EXPECT_EQ(db.value().query_int("PRAGMA synchronous").value(), 1);  // 1 = NORMAL
  EXPECT_EQ(db.value().query_int("PRAGMA foreign_keys").value(), 1);
}

TEST(Database, AFileFromANewerSchemaIsRefusedNamingTheFileItsVersionAndTheSupportedOne) {
  TempDir dir;
  const auto path = dir / "future.db";
  { ASSERT_TRUE(Database::open(path)); }
  const int future = kSchemaVersion + 6;
  set_raw_user_version(path, future);

  auto db = Database::open(path);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code, ErrorCode::schema_too_new);
  const std::string& msg = db.error().message;
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("version " + std::to_string(future)), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::string("supports (").append(std::to_string(kSchemaVersion))), std::string::npos) << msg;
  EXPECT_EQ(raw_user_version(path), future) << "a refused file must not be modified";
}

TEST(Database, AFailingMigrationLeavesTheFileAtThePreviousVersionWithNoPartialChanges) {
  TempDir dir;
  const auto path = dir / "ats.db";
  { ASSERT_TRUE(Database::open(path)); }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  const Migration broken[] = {
      schema_migrations()[0],
      Migration{kSchemaVersion + 1, "half-good migration",
                "CREATE TABLE partial_table(a INTEGER); ALTER TABLE runs ADD COLUMN x; "
                "CREATE TABLE broken("},  // syntax error after two good statements
  };
  auto r = apply_migrations(raw, path, broken);
  sqlite3_close(raw);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("migration to schema version " + std::to_string(kSchemaVersion + 1)),
            std::string::npos)
      << r.error().message;
  EXPECT_EQ(raw_user_version(path), kSchemaVersion);
  auto db = Database::open(path);
  ASSERT_TRUE(db) << db.error().message;
  EXPECT_EQ(db.value().query_int("SELECT count(*) FROM sqlite_master WHERE name = 'partial_table'").value(), 0);
  EXPECT_EQ(db.value().query_int("SELECT count(*) FROM pragma_table_info('runs') WHERE name = 'x'").value(), 0);
}

TEST(Database, AFileThatIsNotADatabaseIsRefusedWithAnIoErrorNamingIt) {
  TempDir dir;
  const auto path = dir / "notes.txt";
  std::ofstream(path) << "this is a text file, not an SQLite database, long enough to have a header\n"
                      << std::string(200, 'x');
  auto db = Database::open(path);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code, ErrorCode::io);
  EXPECT_NE(db.error().message.find(path.string()), std::string::npos) << db.error().message;
}

TEST(Database, ReadOnlyOpenOfAnOlderFileIsRefusedInsteadOfMigrating) {
  TempDir dir;
  const auto path = dir / "old.db";
  { ASSERT_TRUE(Database::open(path)); }
  set_raw_user_version(path, 0);
  OpenOptions ro;
  ro.read_only = true;
  auto db = Database::open(path, ro);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(raw_user_version(path), 0);
}

TEST(Database, DefaultPathIsAtsDbFromTheEnvironmentElseOutAtsDb) {
  const char* saved = std::getenv("ATS_DB");
  const std::string saved_value = saved ? saved : "";
  ::setenv("ATS_DB", "/data/station.db", 1);
  EXPECT_EQ(default_database_path(), std::filesystem::path("/data/station.db"));
  ::setenv("ATS_DB", "", 1);
  EXPECT_EQ(default_database_path(), std::filesystem::path("out/ats.db"));
  ::unsetenv("ATS_DB");
  EXPECT_EQ(default_database_path(), std::filesystem::path("out/ats.db"));
  if (saved) ::setenv("ATS_DB", saved_value.c_str(), 1);
}

TEST(Database, UtcTimestampsAreIso8601WithMillisecondsAndZ) {
  const std::string t = utc_now_iso8601();
  ASSERT_EQ(t.size(), 24u) << t;  // YYYY-MM-DDTHH:MM:SS.mmmZ
  EXPECT_EQ(t[4], '-');
  EXPECT_EQ(t[10], 'T');
  EXPECT_EQ(t[19], '.');
  EXPECT_EQ(t.back(), 'Z');
}

}  // namespace
}  // namespace ats::db
