// database.cpp — open, configure and migrate one connection (see ats/db/database.hpp).
#include "ats/db/database.hpp"

#include "ats/db/migrations.hpp"
#include "ats/db/statement.hpp"

#include <sqlite3.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <system_error>

namespace ats::db {
namespace {

Error open_error(sqlite3* db, int rc, const std::filesystem::path& path, std::string_view what) {
  std::string detail = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  Error e = sqlite_error(rc, path.string() + ": " + std::string(what), detail);
  if ((rc & 0xff) == SQLITE_NOTADB) e.code = ErrorCode::io;
  return e;
}

Result<int> read_user_version(sqlite3* db, const std::filesystem::path& path) {
  sqlite3_stmt* st = nullptr;
  int rc = sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_step(st);
  if (rc != SQLITE_ROW) {
    Error e = open_error(db, rc, path, "cannot read schema version (is it an SQLite database?)");
    sqlite3_finalize(st);
    return std::unexpected(std::move(e));
  }
  const int v = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  return v;
}

Status exec_raw(sqlite3* db, const std::filesystem::path& path, const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return {};
  std::string detail = err != nullptr ? err : sqlite3_errmsg(db);
  sqlite3_free(err);
  return std::unexpected(sqlite_error(rc, path.string() + ": " + sql, detail));
}

}  // namespace

Result<Database> Database::open(const std::filesystem::path& path, const OpenOptions& options) {
  if (path.empty()) return std::unexpected(Error{ErrorCode::invalid_argument, "database path is empty"});
  if (!options.read_only && path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) {
      return std::unexpected(Error{ErrorCode::io, path.string() + ": cannot create directory " +
                                                      path.parent_path().string() + ": " + ec.message()});
    }
  }
  const int flags = (options.read_only ? SQLITE_OPEN_READONLY
                                       : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)) |
                    SQLITE_OPEN_NOMUTEX;
  sqlite3* raw = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  if (rc != SQLITE_OK) {
    Error e = open_error(raw, rc, path, "cannot open database");
    sqlite3_close(raw);
    return std::unexpected(std::move(e));
  }
  Database db(raw, path, 0);  // closes the handle on every early return below
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);

  auto version = read_user_version(raw, path);
  if (!version) return std::unexpected(version.error());
  if (version.value() > kSchemaVersion) {
    return std::unexpected(Error{ErrorCode::schema_too_new,
                                 path.string() + ": schema version " + std::to_string(version.value()) +
                                     " is newer than the newest this build of ats supports (" +
                                     std::to_string(kSchemaVersion) +
                                     "); open it with a newer ats, this one will not modify it"});
  }

  if (!options.read_only) {
    // 16 KiB pages for a new file (ignored for an existing one, which keeps
    // its page size): measured 15-25 % less CPU per ingested sample than the
    // 4 KiB default (fewer pages, WAL frames and B-tree splits per row). Must
    // come before journal_mode=WAL, after which the page size is fixed.
    if (auto s = exec_raw(raw, path, "PRAGMA page_size=16384"); !s) return std::unexpected(s.error());
    // journal_mode returns the resulting mode; anything but "wal" means the
    // file system refused it and the crash guarantees would not hold.
    sqlite3_stmt* st = nullptr;
    rc = sqlite3_prepare_v2(raw, "PRAGMA journal_mode=WAL", -1, &st, nullptr);
    if (rc == SQLITE_OK) rc = sqlite3_step(st);
    std::string mode = rc == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(st, 0))
                                        : std::string();
    sqlite3_finalize(st);
    if (mode != "wal") {
      if (rc != SQLITE_ROW) return std::unexpected(open_error(raw, rc, path, "cannot set journal_mode=WAL"));
      return std::unexpected(Error{ErrorCode::io,
                                   path.string() + ": journal_mode=WAL refused (got '" + mode + "')"});
    }
  }
  const std::string pragmas = "PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON; "
                              "PRAGMA cache_size=-" + std::to_string(options.cache_kib) + ";";
  if (auto s = exec_raw(raw, path, pragmas); !s) return std::unexpected(s.error());

  int current = version.value();
  if (current < kSchemaVersion) {
    if (!options.migrate || options.read_only) {
      return std::unexpected(Error{ErrorCode::invalid_argument,
                                   path.string() + ": schema version " + std::to_string(current) +
                                       " is older than " + std::to_string(kSchemaVersion) +
                                       " and migration was not requested (run `ats db init`)"});
    }
    auto migrated = apply_migrations(raw, path, schema_migrations());
    if (!migrated) return std::unexpected(migrated.error());
    current = migrated.value();
  }
  db.schema_version_ = current;
  return db;
}

Database::Database(Database&& other) noexcept
    : db_(other.db_), path_(std::move(other.path_)), schema_version_(other.schema_version_) {
  other.db_ = nullptr;
}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    db_ = other.db_;
    path_ = std::move(other.path_);
    schema_version_ = other.schema_version_;
    other.db_ = nullptr;
  }
  return *this;
}

Database::~Database() { sqlite3_close_v2(db_); }

Status Database::exec(std::string_view sql) { return exec_raw(db_, path_, std::string(sql)); }

Result<std::int64_t> Database::query_int(std::string_view sql) {
  auto st = Statement::prepare(*this, sql);
  if (!st) return std::unexpected(st.error());
  if (!st.value().step_row()) {
    if (!st.value().status()) {
      return std::unexpected(Error{st.value().status().error().code,
                                   path_.string() + ": " + st.value().status().error().message});
    }
    return std::unexpected(Error{ErrorCode::not_found, path_.string() + ": no row from: " + std::string(sql)});
  }
  return st.value().column_int(0);
}

int Database::changes() const { return sqlite3_changes(db_); }

Status Database::begin() { return exec("BEGIN IMMEDIATE"); }
Status Database::commit() { return exec("COMMIT"); }
Status Database::rollback() { return exec("ROLLBACK"); }

Error Database::last_error(std::string_view what) const {
  return sqlite_error(sqlite3_extended_errcode(db_), path_.string() + ": " + std::string(what),
                      sqlite3_errmsg(db_));
}

std::filesystem::path default_database_path() {
  const char* env = std::getenv("ATS_DB");
  if (env != nullptr && *env != '\0') return std::filesystem::path(env);
  return std::filesystem::path("out") / "ats.db";
}

Result<int> read_schema_version(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return std::unexpected(Error{ErrorCode::io, path.string() + ": no such file"});
  }
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  if (rc != SQLITE_OK) {
    Error e = open_error(raw, rc, path, "cannot open database");
    sqlite3_close(raw);
    return std::unexpected(std::move(e));
  }
  auto v = read_user_version(raw, path);
  sqlite3_close(raw);
  return v;
}

std::string utc_now_iso8601() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t t = system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

}  // namespace ats::db
