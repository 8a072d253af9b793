// migrations.hpp — the ordered list of schema migrations and how they are applied.
//
// Migration N takes a file from user_version N-1 to N. apply_migrations() runs
// each missing one inside BEGIN IMMEDIATE … COMMIT together with
// `PRAGMA user_version = N` and a row in schema_migrations, so a failure (or a
// crash) mid-migration leaves the file at version N-1, unchanged.
// Database::open() calls this with schema_migrations(); tests call it with their
// own lists to check atomicity.
#pragma once

#include "ats/db/error.hpp"

#include <filesystem>
#include <span>
#include <string_view>

struct sqlite3;

namespace ats::db {

struct Migration {
  int version;                   ///< user_version after this migration
  std::string_view description;  ///< one line, stored in schema_migrations
  std::string_view sql;          ///< statements to run (no BEGIN/COMMIT inside)
};

/// The migrations of this build, versions 1..kSchemaVersion in order.
std::span<const Migration> schema_migrations();

/// Apply every migration in `migrations` whose version is above the file's
/// current user_version, in order, each atomically. `path` is only used in
/// messages. Returns the resulting user_version. Fails with internal naming
/// the file and the migration version; the file stays at the last good version.
[[nodiscard]] Result<int> apply_migrations(sqlite3* db, const std::filesystem::path& path,
                                           std::span<const Migration> migrations);

}  // namespace ats::db
