// migrations.cpp — central schema versions (see ats/db/central/migrations.hpp).
#include "ats/db/central/migrations.hpp"

#include "ats/version.h"

#include <array>
#include <string>

namespace ats::db::central {
namespace {

constexpr std::string_view kCentralV1 =
#include "central_v1.sql.inc"
    ;

constexpr std::string_view kCentralV2 =
#include "central_v2.sql.inc"
    ;

constexpr std::array kMigrations{
    CentralMigration{1, "central store: stations, lots, devices, runs, samples by month, events, fits, "
                        "exports, parameters, logins, roles, the station views",
                     kCentralV1},
    CentralMigration{2, "traceability: run instruments (identity, endpoint, asset, calibration), firmware loads",
                     kCentralV2},
};
static_assert(kMigrations.size() == static_cast<std::size_t>(kCentralSchemaVersion),
              "one migration per central schema version");

// Any constant: the key of the advisory lock that serialises migrations of one store.
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(1853244417)";

constexpr const char* kCreateMigrations =
    "CREATE TABLE IF NOT EXISTS schema_migrations ("
    " version integer PRIMARY KEY, description text NOT NULL,"
    " applied_at timestamptz NOT NULL DEFAULT now(), software_version text NOT NULL,"
    " applied_by name NOT NULL DEFAULT session_user)";

}  // namespace

std::span<const CentralMigration> central_migrations() { return kMigrations; }

Result<int> schema_version(Connection& c) {
  auto exists = c.query("SELECT to_regclass('schema_migrations') IS NOT NULL");
  if (!exists) return std::unexpected(exists.error());
  if (exists.value().text(0, 0) != "t") return 0;
  auto v = c.query("SELECT coalesce(max(version), 0) FROM schema_migrations");
  if (!v) return std::unexpected(v.error());
  return static_cast<int>(v.value().integer(0, 0));
}

Result<int> migrate(Connection& c, std::span<const CentralMigration> migrations) {
  int version = 0;
  for (const CentralMigration& m : migrations) {
    const std::string what = "central migration " + std::to_string(m.version);
    if (auto s = c.begin(); !s) return std::unexpected(s.error());
    auto fail = [&](Error e) -> Result<int> {
      c.rollback();
      e.message = c.describe() + ": " + what + " failed: " + e.message;
      return std::unexpected(std::move(e));
    };
    if (auto s = c.exec(kMigrationLock); !s) return fail(s.error());
    if (auto s = c.exec(kCreateMigrations); !s) return fail(s.error());
    auto current = schema_version(c);
    if (!current) return fail(current.error());
    version = current.value();
    if (version >= m.version) {
      c.rollback();
      continue;
    }
    if (auto s = c.exec(m.sql); !s) return fail(s.error());
    auto row = c.query("INSERT INTO schema_migrations(version, description, software_version) VALUES ($1::integer, $2, $3)",
                       {std::to_string(m.version), std::string(m.description), std::string(ats_software_version())});
    if (!row) return fail(row.error());
    if (auto s = c.commit(); !s) return fail(s.error());
    version = m.version;
  }
  if (version > kCentralSchemaVersion) {
    return std::unexpected(Error{ErrorCode::schema,
                                 c.describe() + ": central schema version " + std::to_string(version) +
                                     " is newer than this ats (" + std::to_string(kCentralSchemaVersion) +
                                     "): use a newer ats",
                                 {}});
  }
  return version;
}

Status require_schema(Connection& c) {
  auto v = schema_version(c);
  if (!v) return std::unexpected(v.error());
  if (v.value() == kCentralSchemaVersion) return {};
  const std::string have = std::to_string(v.value()), need = std::to_string(kCentralSchemaVersion);
  if (v.value() > kCentralSchemaVersion)
    return std::unexpected(Error{ErrorCode::schema,
                                 c.describe() + ": central schema version " + have + " is newer than this ats (" +
                                     need + "): use a newer ats",
                                 {}});
  return std::unexpected(Error{ErrorCode::schema,
                               c.describe() + ": central schema version " + have + ", this ats needs " + need +
                                   ": run `ats central init --db URL` as the store's owner",
                               {}});
}

}  // namespace ats::db::central
