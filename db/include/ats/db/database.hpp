// database.hpp — one SQLite connection to an ATS store, opened and migrated.
//
// Database::open(path):
//   1. creates the parent directories of `path` if they are missing;
//   2. opens (or creates) the file; refuses a file whose `PRAGMA user_version`
//      is above kSchemaVersion (written by a newer ATS) with ErrorCode::schema_too_new;
//   3. applies the missing migrations in order, each in its own transaction
//      together with its `PRAGMA user_version = N` (a crash mid-migration leaves
//      the previous version intact);
//   4. sets journal_mode=WAL, synchronous=NORMAL, foreign_keys=ON, a 5 s busy
//      timeout and a 64 MiB page cache on this connection.
//
// Threading: a Database is ONE connection, opened without SQLite's per-call
// mutex. Use it from one thread at a time; every thread that needs the store
// opens its own Database (SampleWriter does so internally). Movable, not copyable:
// the object owns the connection handle.
#pragma once

#include "ats/db/error.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

struct sqlite3;

namespace ats::db {

/// Schema version this build reads and writes (PRAGMA user_version).
inline constexpr int kSchemaVersion = 6;

struct OpenOptions {
  /// Apply missing migrations. When false, a file older than kSchemaVersion is
  /// refused with ErrorCode::invalid_argument (used by read-only tools).
  bool migrate = true;
  /// Open read-only (no migration, no file creation). Implies migrate = false.
  bool read_only = false;
  /// How long to wait for another connection's write lock before ErrorCode::busy.
  int busy_timeout_ms = 5000;
  /// Page cache of this connection, KiB.
  int cache_kib = 64 * 1024;
};

class Database {
 public:
  /// Open, create and migrate the store at `path` (see the file comment).
  /// Fails with: io (cannot create directories / open / not a database),
  /// schema_too_new (user_version > kSchemaVersion; the message names the file,
  /// its version and the supported one), internal (a migration failed; the
  /// file is left at the last complete version).
  [[nodiscard]] static Result<Database> open(const std::filesystem::path& path, const OpenOptions& options = {});

  Database(const Database&) = delete;             // owns a connection handle
  Database& operator=(const Database&) = delete;
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  ~Database();

  /// The file this connection is open on.
  const std::filesystem::path& path() const { return path_; }
  /// PRAGMA user_version after open (== kSchemaVersion when migrated).
  int schema_version() const { return schema_version_; }

  /// Run one or more SQL statements without results. Fails with the SQLite
  /// message and the file name.
  [[nodiscard]] Status exec(std::string_view sql);
  /// Run `sql` returning a single integer (first column of the first row).
  [[nodiscard]] Result<std::int64_t> query_int(std::string_view sql);

  /// Rows changed by the last INSERT/UPDATE/DELETE on this connection.
  int changes() const;

  /// BEGIN IMMEDIATE / COMMIT / ROLLBACK helpers for callers that group writes.
  [[nodiscard]] Status begin();
  [[nodiscard]] Status commit();
  [[nodiscard]] Status rollback();

  /// The raw connection, for Statement and for code that runs its own SQL
  /// (reports). Do not close it; do not hand it to another thread.
  sqlite3* handle() const { return db_; }

  /// An Error for the connection's last failure, prefixed with `what` and the file name.
  Error last_error(std::string_view what) const;

 private:
  Database(sqlite3* db, std::filesystem::path path, int version)
      : db_(db), path_(std::move(path)), schema_version_(version) {}
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
  int schema_version_ = 0;
};

/// The file every `ats` command uses when --db is not given: the environment
/// variable ATS_DB if set and not empty, else "out/ats.db" relative to the
/// current directory.
std::filesystem::path default_database_path();

/// Read a file's PRAGMA user_version without migrating it (0 for a new/empty file).
/// Fails with io when the file cannot be opened or is not a database.
[[nodiscard]] Result<int> read_schema_version(const std::filesystem::path& path);

/// Current UTC time as ISO-8601 with milliseconds, e.g. "2026-12-13T18:20:00.123Z".
std::string utc_now_iso8601();

}  // namespace ats::db
