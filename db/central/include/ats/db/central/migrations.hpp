// migrations.hpp — the central schema's versions and how they are applied.
//
// The central store keeps its own version line, apart from the station's SQLite one:
// table schema_migrations(version, description, applied_at, software_version,
// applied_by). Migration N takes the store from N-1 to N inside ONE transaction
// (PostgreSQL DDL is transactional) holding an advisory lock, together with its row in
// schema_migrations, so a failure or a cut connection leaves the store at N-1 and two
// `ats central init` at once apply each migration once.
// Who migrates: the store's owner (it creates tables, functions and, once per cluster,
// the group roles ats_station / ats_engineer / ats_exporter, so it needs CREATEROLE the
// first time). Stations and engineers never migrate: they refuse a store that is not at
// kCentralSchemaVersion (ErrorCode::schema, naming both versions and the command to run).
#pragma once

#include "ats/db/central/connection.hpp"
#include "ats/db/central/error.hpp"

#include <span>
#include <string_view>

namespace ats::db::central {

/// Central schema version this build reads and writes.
inline constexpr int kCentralSchemaVersion = 2;

struct CentralMigration {
  int version;                   ///< schema version after this migration
  std::string_view description;  ///< one line, stored in schema_migrations
  std::string_view sql;          ///< statements (no BEGIN/COMMIT inside)
};

/// The migrations of this build, versions 1..kCentralSchemaVersion in order.
std::span<const CentralMigration> central_migrations();

/// The store's version: 0 when it has no schema_migrations table yet.
[[nodiscard]] Result<int> schema_version(Connection& c);

/// Apply every migration above the store's version, in order, each atomically.
/// Returns the resulting version. Fails with schema (the store is newer than this
/// build), auth (the login may not create tables / roles), or the server's error
/// naming the migration; the store stays at the last complete version.
[[nodiscard]] Result<int> migrate(Connection& c, std::span<const CentralMigration> migrations = central_migrations());

/// ok when the store is at kCentralSchemaVersion; schema otherwise ("… has central schema
/// version 0, this ats needs 1: run `ats central init --db URL` as the store's owner").
[[nodiscard]] Status require_schema(Connection& c);

}  // namespace ats::db::central
