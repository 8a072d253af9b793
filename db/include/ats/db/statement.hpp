// statement.hpp — a prepared SQLite statement with RAII and typed bind/column.
//
// Used by the repositories and readers of ats::db and available to other
// libraries that run their own SELECTs on the views (e.g. reports):
//
//   auto st = Statement::prepare(db, "SELECT name, value FROM run_parameters WHERE run_id = ?");
//   if (!st) return std::unexpected(st.error());
//   st.value().bind(1, run_id);
//   while (st.value().step_row()) { ... st.value().column_text(0) ... }
//   if (!st.value().status()) return std::unexpected(st.value().status().error());
//
// Parameter indexes start at 1 (SQLite convention), column indexes at 0.
// A Statement belongs to the connection (and thread) it was prepared on.
#pragma once

#include "ats/db/database.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

struct sqlite3_stmt;

namespace ats::db {

class Statement {
 public:
  /// Prepare `sql` on `db`. Fails with internal and SQLite's message plus the SQL.
  [[nodiscard]] static Result<Statement> prepare(const Database& db, std::string_view sql);
  /// Same on a raw connection (used by SampleWriter's own connection).
  [[nodiscard]] static Result<Statement> prepare(sqlite3* db, std::string_view sql);

  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  ~Statement();

  // Binding. Text and blobs are copied by SQLite unless the *_static variant is
  // used, which requires the bytes to outlive the next step()/reset().
  void bind(int index, std::int64_t v);
  void bind(int index, int v) { bind(index, static_cast<std::int64_t>(v)); }
  void bind(int index, double v);
  void bind(int index, std::string_view text);
  void bind(int index, const char* text) { bind(index, std::string_view(text)); }
  void bind(int index, std::optional<double> v);
  void bind(int index, std::optional<std::int64_t> v);
  void bind_text_static(int index, std::string_view text);
  void bind_blob(int index, std::span<const std::uint8_t> bytes);
  void bind_null(int index);

  /// Step once. true: a row is available; false: done or failed (see status()).
  bool step_row();
  /// Step a statement that returns no rows. Fails with constraint / busy / internal.
  [[nodiscard]] Status run();
  /// The outcome of the last step (ok while rows remain or after SQLITE_DONE).
  const Status& status() const { return status_; }
  /// Reset to run again; bindings are kept.
  void reset();

  int column_count() const;
  bool column_is_null(int col) const;
  std::int64_t column_int(int col) const;
  double column_double(int col) const;
  std::optional<double> column_optional_double(int col) const;
  std::optional<std::int64_t> column_optional_int(int col) const;
  std::string column_text(int col) const;  ///< "" for NULL
  std::string column_blob_string(int col) const;

  sqlite3_stmt* handle() const { return stmt_; }

 private:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
};

/// Map a SQLite result code and message to an Error (constraint, busy, io, internal).
Error sqlite_error(int rc, std::string_view what, std::string_view detail);

}  // namespace ats::db
