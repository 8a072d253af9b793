// connection.hpp — one libpq connection to the central PostgreSQL store.
//
// Connection::open(url):
//   1. accepts a libpq URI (postgresql://[user@]host[:port]/db?param=…, or
//      postgresql:///db?host=/socket/dir) or a keyword/value string (service=ats-central);
//   2. refuses a password written into it (ErrorCode::invalid_argument): passwords come
//      from the libpq password file (~/.pgpass or $PGPASSFILE, mode 0600) or a service
//      file (~/.pg_service.conf or $PGSERVICEFILE), never from a command line or a
//      config file that others may read;
//   3. connects (connect_timeout 10 s unless the URL says otherwise), then sets the
//      session's TimeZone to UTC (timestamps go in and out as UTC ISO-8601 text) and
//      application_name to "ats".
// Fails with connection (server unreachable), auth (login refused, no password in the
// password file), invalid_argument (unparsable URL, a password in it).
//
// Rows: query() returns a Rows (an owned PGresult) with text access; every parameter is
// sent as text (nullopt = SQL NULL) and typed by the SQL ($1::bigint, …).
// COPY: copy_in() streams rows that the caller formats with copy_text_field().
//
// Threading: one connection, one thread at a time. Movable, not copyable (owns PGconn).
#pragma once

#include "ats/db/central/error.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct pg_conn;
struct pg_result;

namespace ats::db::central {

/// True when `text` names a central store (a postgresql:// or postgres:// URI) rather
/// than a station's SQLite file.
bool is_central_url(std::string_view text);

/// The URL without anything secret, for messages ("postgresql://st_a@127.0.0.1:5432/ats").
std::string redacted_url(std::string_view url);

/// The result of one statement: rows of text fields.
class Rows {
 public:
  Rows() = default;
  explicit Rows(pg_result* r) : r_(r) {}
  Rows(const Rows&) = delete;             // owns a PGresult
  Rows& operator=(const Rows&) = delete;
  Rows(Rows&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  Rows& operator=(Rows&& o) noexcept;
  ~Rows();

  int size() const;                        ///< number of rows
  bool is_null(int row, int col) const;
  std::string text(int row, int col) const;  ///< "" for NULL
  std::int64_t integer(int row, int col) const;  ///< 0 for NULL
  double real(int row, int col) const;           ///< exact (shortest round-trip) value; 0 for NULL
  std::optional<std::int64_t> opt_integer(int row, int col) const;
  std::optional<double> opt_real(int row, int col) const;
  std::optional<std::string> opt_text(int row, int col) const;
  /// A bytea column (hex output format) as raw bytes.
  std::string bytes(int row, int col) const;
  /// Rows affected by an INSERT/UPDATE/DELETE/COPY.
  std::int64_t affected() const;

 private:
  pg_result* r_ = nullptr;
};

/// A statement parameter in text form; nullopt = NULL.
using Param = std::optional<std::string>;

class Connection {
 public:
  /// Connect (see the file comment).
  [[nodiscard]] static Result<Connection> open(std::string_view url);

  Connection(const Connection&) = delete;  // owns the PGconn
  Connection& operator=(const Connection&) = delete;
  Connection(Connection&& o) noexcept;
  Connection& operator=(Connection&& o) noexcept;
  ~Connection();

  /// "user@host:port/db" of this connection, for messages.
  const std::string& describe() const { return describe_; }
  /// The login role (session user).
  std::string user() const;

  /// Run statements without parameters (several separated by ';' allowed).
  [[nodiscard]] Status exec(std::string_view sql);
  /// Run one statement with text parameters ($1, $2, …); rows when it returns any.
  [[nodiscard]] Result<Rows> query(std::string_view sql, const std::vector<Param>& params = {});

  [[nodiscard]] Status begin() { return exec("BEGIN"); }
  [[nodiscard]] Status commit() { return exec("COMMIT"); }
  /// ROLLBACK, ignoring a broken connection (nothing to roll back then).
  void rollback();

  /// COPY … FROM STDIN: `copy_sql` is the COPY statement; `produce` appends rows in COPY
  /// text format to its buffer and returns false when there are no more. The buffer is
  /// sent in chunks of about 256 KiB. Returns the number of rows the server stored.
  [[nodiscard]] Result<std::int64_t> copy_in(std::string_view copy_sql,
                                             const std::function<bool(std::string& buffer)>& produce);

  /// True while the link is up (PQstatus ok).
  bool alive() const;

  pg_conn* handle() const { return conn_; }

 private:
  Connection(pg_conn* c, std::string describe) : conn_(c), describe_(std::move(describe)) {}
  Error error_from(pg_result* r, std::string_view what) const;
  pg_conn* conn_ = nullptr;
  std::string describe_;
};

// ---- COPY text format (PostgreSQL "text" COPY: tab-separated, \N = NULL) -------------

/// Append `value` escaped for COPY text format (\\, \t, \n, \r); no separator.
void copy_text_field(std::string& out, std::string_view value);
/// Append a double in its shortest round-trip form (std::to_chars), so the server stores
/// the same IEEE value the station had.
void copy_real_field(std::string& out, double value);
void copy_integer_field(std::string& out, std::int64_t value);
/// Append raw bytes as a bytea literal in COPY text format (\\x + hex).
void copy_bytea_field(std::string& out, std::string_view bytes);
inline void copy_null_field(std::string& out) { out += "\\N"; }

/// A double as text for a statement parameter (shortest round-trip form).
std::string real_text(double value);

}  // namespace ats::db::central
