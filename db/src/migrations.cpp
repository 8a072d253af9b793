// migrations.cpp — schema migrations keyed on PRAGMA user_version.
#include "ats/version.h"
#include "ats/db/migrations.hpp"

#include "ats/db/database.hpp"
#include "ats/db/statement.hpp"

#include <sqlite3.h>

#include <array>
#include <string>

namespace ats::db {
namespace {

constexpr std::string_view kSchemaV1 =
#include "schema_v1.sql.inc"
    ;

constexpr std::string_view kSchemaV2 =
#include "schema_v2.sql.inc"
    ;

constexpr std::string_view kSchemaV3 =
#include "schema_v3.sql.inc"
    ;

constexpr std::string_view kSchemaV4 =
#include "schema_v4.sql.inc"
    ;

constexpr std::string_view kSchemaV5 =
#include "schema_v5.sql.inc"
    ;

constexpr std::string_view kSchemaV6 =
#include "schema_v6.sql.inc"
    ;

constexpr std::array kMigrations{
    Migration{1, "initial schema: stations, lots, devices, runs, samples, events, fits, views",
              kSchemaV1},
    Migration{2, "samples input/pendulous/output-axis g, run source, fit device, export crc",
              kSchemaV2},
    Migration{3, "trend/SPC views (series, moving range, I-MR, lot/station summaries), indexes",
              kSchemaV3},
    Migration{4, "run sessions: one lease per run (pid, host, heartbeat), the time axis of each resume",
              kSchemaV4},
    Migration{5, "fit lineage: request key, incomplete mark, calibrated range, pins",
              kSchemaV5},
    Migration{6, "traceability: run instruments (identity, endpoint, asset, calibration), firmware loads",
              kSchemaV6},
};
static_assert(kMigrations.size() == static_cast<std::size_t>(kSchemaVersion),
              "one migration per schema version");

Status exec(sqlite3* db, const std::string& sql, const std::string& what) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return {};
  std::string detail = err != nullptr ? err : sqlite3_errmsg(db);
  sqlite3_free(err);
  return std::unexpected(sqlite_error(rc, what, detail));
}

Result<int> user_version(sqlite3* db, const std::filesystem::path& path) {
  auto st = Statement::prepare(db, "PRAGMA user_version");
  if (!st) return std::unexpected(Error{st.error().code, path.string() + ": " + st.error().message});
  if (!st.value().step_row()) {
    return std::unexpected(Error{ErrorCode::io, path.string() + ": cannot read user_version: " +
                                                    st.value().status().error().message});
  }
  return static_cast<int>(st.value().column_int(0));
}

}  // namespace

std::span<const Migration> schema_migrations() { return kMigrations; }

Result<int> apply_migrations(sqlite3* db, const std::filesystem::path& path,
                             std::span<const Migration> migrations) {
  auto current = user_version(db, path);
  if (!current) return current;
  int version = current.value();
  for (const Migration& m : migrations) {
    if (m.version <= version) continue;
    const std::string what =
        path.string() + ": migration to schema version " + std::to_string(m.version) + " failed";
    if (auto s = exec(db, "BEGIN IMMEDIATE", what); !s) return std::unexpected(s.error());
    // Re-read inside the write lock: another process may have migrated meanwhile.
    auto locked = user_version(db, path);
    if (!locked) {
      (void)exec(db, "ROLLBACK", what);
      return locked;
    }
    if (locked.value() >= m.version) {
      (void)exec(db, "ROLLBACK", what);
      version = locked.value();
      continue;
    }
    Status s = exec(db, std::string(m.sql), what);
    if (s) s = exec(db, "PRAGMA user_version = " + std::to_string(m.version), what);
    if (s) {
      auto ins = Statement::prepare(
          db, "INSERT INTO schema_migrations(version, description, applied_at, software_version) "
              "VALUES (?, ?, ?, ?)");
      if (!ins) {
        s = std::unexpected(Error{ins.error().code, what + ": " + ins.error().message});
      } else {
        ins.value().bind(1, m.version);
        ins.value().bind(2, m.description);
        ins.value().bind(3, utc_now_iso8601());
        ins.value().bind(4, ats_software_version());
        s = ins.value().run();
        if (!s) s = std::unexpected(Error{s.error().code, what + ": " + s.error().message});
      }
    }
    if (s) s = exec(db, "COMMIT", what);
    if (!s) {
      (void)exec(db, "ROLLBACK", what);
      return std::unexpected(s.error());
    }
    version = m.version;
  }
  return version;
}

}  // namespace ats::db
