// statement.cpp — RAII prepared statement (see ats/db/statement.hpp).
#include "ats/db/statement.hpp"

#include <sqlite3.h>

namespace ats::db {

Error sqlite_error(int rc, std::string_view what, std::string_view detail) {
  ErrorCode code = ErrorCode::internal;
  if (rc == SQLITE_CONSTRAINT_FOREIGNKEY) {
    // A row refers to a run / device / fit that does not exist.
    return Error{ErrorCode::not_found,
                 std::string(what) + ": " + std::string(detail) + " (referenced row does not exist)"};
  }
  switch (rc & 0xff) {
    case SQLITE_CONSTRAINT: code = ErrorCode::constraint; break;
    case SQLITE_BUSY:
    case SQLITE_LOCKED: code = ErrorCode::busy; break;
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_NOTADB:
    case SQLITE_FULL:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_CORRUPT: code = ErrorCode::io; break;
    default: break;
  }
  std::string msg(what);
  if (!detail.empty()) {
    msg += ": ";
    msg += detail;
  }
  return Error{code, std::move(msg)};
}

Result<Statement> Statement::prepare(const Database& db, std::string_view sql) {
  auto r = prepare(db.handle(), sql);
  if (!r) return std::unexpected(Error{r.error().code, r.error().message + " (" + db.path().string() + ")"});
  return r;
}

Result<Statement> Statement::prepare(sqlite3* db, std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) {
    std::string detail = sqlite3_errmsg(db);
    detail += " in SQL: ";
    detail += sql.substr(0, 200);
    return std::unexpected(sqlite_error(rc, "cannot prepare statement", detail));
  }
  return Statement(db, stmt);
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(other.stmt_), status_(std::move(other.status_)) {
  other.stmt_ = nullptr;
}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = other.stmt_;
    status_ = std::move(other.status_);
    other.stmt_ = nullptr;
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::bind(int index, std::int64_t v) { sqlite3_bind_int64(stmt_, index, v); }
void Statement::bind(int index, double v) { sqlite3_bind_double(stmt_, index, v); }
void Statement::bind(int index, std::string_view text) {
  sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
}
void Statement::bind(int index, std::optional<double> v) {
  if (v) sqlite3_bind_double(stmt_, index, *v);
  else sqlite3_bind_null(stmt_, index);
}
void Statement::bind(int index, std::optional<std::int64_t> v) {
  if (v) sqlite3_bind_int64(stmt_, index, *v);
  else sqlite3_bind_null(stmt_, index);
}
void Statement::bind_text_static(int index, std::string_view text) {
  sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_STATIC);
}
void Statement::bind_blob(int index, std::span<const std::uint8_t> bytes) {
  // A zero-length blob must still be a BLOB (not NULL): pass a non-null pointer.
  static const std::uint8_t kEmpty = 0;
  sqlite3_bind_blob(stmt_, index, bytes.empty() ? &kEmpty : bytes.data(),
                    static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
}
void Statement::bind_null(int index) { sqlite3_bind_null(stmt_, index); }

bool Statement::step_row() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) {
    status_ = Status{};
  } else {
    status_ = std::unexpected(sqlite_error(rc, "statement failed", sqlite3_errmsg(db_)));
  }
  return false;
}

Status Statement::run() {
  const int rc = sqlite3_step(stmt_);
  Status result;
  if (rc != SQLITE_DONE && rc != SQLITE_ROW) {
    result = std::unexpected(sqlite_error(rc, "statement failed", sqlite3_errmsg(db_)));
  }
  sqlite3_reset(stmt_);
  status_ = result;
  return result;
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  status_ = Status{};
}

int Statement::column_count() const { return sqlite3_column_count(stmt_); }
bool Statement::column_is_null(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}
std::int64_t Statement::column_int(int col) const { return sqlite3_column_int64(stmt_, col); }
double Statement::column_double(int col) const { return sqlite3_column_double(stmt_, col); }
std::optional<double> Statement::column_optional_double(int col) const {
  if (column_is_null(col)) return std::nullopt;
  return sqlite3_column_double(stmt_, col);
}
std::optional<std::int64_t> Statement::column_optional_int(int col) const {
  if (column_is_null(col)) return std::nullopt;
  return sqlite3_column_int64(stmt_, col);
}
std::string Statement::column_text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  if (p == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(p),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
}
std::string Statement::column_blob_string(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  if (p == nullptr || n <= 0) return {};
  return std::string(static_cast<const char*>(p), static_cast<std::size_t>(n));
}

}  // namespace ats::db
