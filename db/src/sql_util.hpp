// sql_util.hpp — internal helpers shared by the repository sources.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/statement.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ats::db::detail {

/// Prefix an error with the database file and the table/operation.
inline Error in_file(const Database& db, std::string_view what, const Error& e) {
  return Error{e.code, db.path().string() + ": " + std::string(what) + ": " + e.message};
}

/// Every row of `sql`, each made a T by `row(const Statement&)`, in the order the query
/// gives; `bind(Statement&)` binds its parameters first. Fails with the error of
/// Statement::prepare as it is, or, when a step fails, with in_file(db, what, SQLite's error).
template <class T, class Bind, class Row>
Result<std::vector<T>> query_rows(const Database& db, std::string_view sql, std::string_view what, Bind&& bind,
                                  Row&& row) {
  auto st = Statement::prepare(db, sql);
  if (!st) return std::unexpected(st.error());
  bind(st.value());
  std::vector<T> out;
  while (st.value().step_row()) out.push_back(row(std::as_const(st.value())));
  if (!st.value().status()) return std::unexpected(in_file(db, what, st.value().status().error()));
  return out;
}

/// The id `upsert(name)` finds or adds for a named row (a lot, a station), or nullopt
/// (SQL NULL: no row) when `name` is empty. Fails with upsert's error.
template <class Upsert>
Result<std::optional<RowId>> id_unless_empty(std::string_view name, Upsert&& upsert) {
  if (name.empty()) return std::optional<RowId>{};
  auto id = upsert(name);
  if (!id) return std::unexpected(id.error());
  return std::optional<RowId>{id.value()};
}

/// SAVEPOINT that rolls back unless release() succeeded. Works inside or
/// outside a caller's transaction.
class Savepoint {
 public:
  explicit Savepoint(Database& db) : db_(db) { status_ = db_.exec("SAVEPOINT ats_op"); }
  Savepoint(const Savepoint&) = delete;
  Savepoint& operator=(const Savepoint&) = delete;
  ~Savepoint() {
    if (active()) (void)db_.exec("ROLLBACK TO ats_op; RELEASE ats_op");
  }
  const Status& status() const { return status_; }
  [[nodiscard]] Status release() {
    Status s = db_.exec("RELEASE ats_op");
    if (s) released_ = true;
    return s;
  }

 private:
  bool active() const { return status_.has_value() && !released_; }
  Database& db_;
  Status status_;
  bool released_ = false;
};

/// true if `text` is valid JSON according to SQLite's json_valid().
bool json_valid(Database& db, std::string_view text);

}  // namespace ats::db::detail
