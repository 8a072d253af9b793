// connection.cpp — libpq connection, results and COPY (see ats/db/central/connection.hpp).
#include "ats/db/central/connection.hpp"

#include <libpq-fe.h>

#include <charconv>
#include <cstring>
#include <memory>

namespace ats::db::central {
namespace {

constexpr std::size_t kCopyChunkBytes = 256 * 1024;  // one PQputCopyData call: large enough to
                                                     // amortise the call, small enough to stream

// SQLSTATE classes and codes that decide the kind (PostgreSQL Appendix A).
ErrorCode kind_of_sqlstate(std::string_view state) {
  if (state.starts_with("08")) return ErrorCode::connection;     // connection exception
  if (state.starts_with("57P")) return ErrorCode::connection;    // admin / crash shutdown
  if (state.starts_with("28")) return ErrorCode::auth;           // invalid authorization
  if (state == "42501") return ErrorCode::auth;                  // insufficient_privilege
  if (state == "P0001") return ErrorCode::auth;                  // our triggers: not this station's rows
  if (state == "42P01" || state == "42703" || state == "42883") return ErrorCode::schema;  // undefined table/column/function
  if (state.starts_with("23")) return ErrorCode::conflict;       // integrity constraint
  if (state.starts_with("22")) return ErrorCode::invalid_argument;  // data exception (bad date, number)
  return ErrorCode::internal;
}

std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

struct OptionsDeleter {
  void operator()(PQconninfoOption* o) const { PQconninfoFree(o); }
};

std::string describe_conn(PGconn* c) {
  const char* host = PQhost(c);
  std::string h = host != nullptr ? host : "";
  if (h.empty() || h.front() == '/') h = "socket " + h;
  return std::string(PQuser(c)) + "@" + h + ":" + PQport(c) + "/" + PQdb(c);
}

}  // namespace

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::connection: return "connection";
    case ErrorCode::auth: return "auth";
    case ErrorCode::schema: return "schema";
    case ErrorCode::conflict: return "conflict";
    case ErrorCode::invalid_argument: return "invalid_argument";
    case ErrorCode::not_found: return "not_found";
    case ErrorCode::local_store: return "local_store";
    case ErrorCode::internal: return "internal";
  }
  return "internal";
}

db::Error to_db_error(const Error& e) {
  switch (e.code) {
    case ErrorCode::not_found: return {db::ErrorCode::not_found, e.message};
    case ErrorCode::invalid_argument: return {db::ErrorCode::invalid_argument, e.message};
    case ErrorCode::conflict: return {db::ErrorCode::constraint, e.message};
    case ErrorCode::connection:
    case ErrorCode::auth:
    case ErrorCode::schema: return {db::ErrorCode::io, e.message};
    default: return {db::ErrorCode::internal, e.message};
  }
}

Error from_db_error(const db::Error& e) {
  switch (e.code) {
    case db::ErrorCode::not_found: return {ErrorCode::not_found, e.message, {}};
    case db::ErrorCode::invalid_argument: return {ErrorCode::invalid_argument, e.message, {}};
    default: return {ErrorCode::local_store, e.message, {}};
  }
}

bool is_central_url(std::string_view text) {
  return text.starts_with("postgresql://") || text.starts_with("postgres://");
}

std::string redacted_url(std::string_view url) {
  std::string u(url);
  // postgresql://user:secret@host → postgresql://user:***@host
  const auto scheme = u.find("://");
  if (scheme == std::string::npos) return u;
  const auto at = u.find('@', scheme + 3);
  const auto colon = u.find(':', scheme + 3);
  const auto slash = u.find('/', scheme + 3);
  if (at != std::string::npos && colon != std::string::npos && colon < at && (slash == std::string::npos || at < slash))
    u.replace(colon + 1, at - colon - 1, "***");
  for (const char* key : {"password="}) {
    auto p = u.find(key);
    if (p == std::string::npos) continue;
    auto end = u.find('&', p);
    u.replace(p + std::strlen(key), (end == std::string::npos ? u.size() : end) - p - std::strlen(key), "***");
  }
  return u;
}

// ---- Rows ------------------------------------------------------------------------------

Rows& Rows::operator=(Rows&& o) noexcept {
  if (this != &o) {
    if (r_ != nullptr) PQclear(r_);
    r_ = o.r_;
    o.r_ = nullptr;
  }
  return *this;
}

Rows::~Rows() {
  if (r_ != nullptr) PQclear(r_);
}

int Rows::size() const { return r_ != nullptr ? PQntuples(r_) : 0; }
bool Rows::is_null(int row, int col) const { return PQgetisnull(r_, row, col) != 0; }
std::string Rows::text(int row, int col) const {
  return is_null(row, col) ? std::string() : std::string(PQgetvalue(r_, row, col), PQgetlength(r_, row, col));
}

std::int64_t Rows::integer(int row, int col) const {
  if (is_null(row, col)) return 0;
  const char* v = PQgetvalue(r_, row, col);
  std::int64_t out = 0;
  std::from_chars(v, v + PQgetlength(r_, row, col), out);
  return out;
}

double Rows::real(int row, int col) const {
  if (is_null(row, col)) return 0.0;
  const char* v = PQgetvalue(r_, row, col);
  double out = 0.0;
  std::from_chars(v, v + PQgetlength(r_, row, col), out);
  return out;
}

std::optional<std::int64_t> Rows::opt_integer(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return integer(row, col);
}
std::optional<double> Rows::opt_real(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return real(row, col);
}
std::optional<std::string> Rows::opt_text(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return text(row, col);
}

std::string Rows::bytes(int row, int col) const {
  if (is_null(row, col)) return {};
  std::size_t n = 0;
  unsigned char* raw = PQunescapeBytea(reinterpret_cast<const unsigned char*>(PQgetvalue(r_, row, col)), &n);
  if (raw == nullptr) return {};
  std::string out(reinterpret_cast<const char*>(raw), n);
  PQfreemem(raw);
  return out;
}

std::int64_t Rows::affected() const {
  if (r_ == nullptr) return 0;
  const char* t = PQcmdTuples(r_);
  std::int64_t n = 0;
  std::from_chars(t, t + std::strlen(t), n);
  return n;
}

// ---- Connection ------------------------------------------------------------------------

Result<Connection> Connection::open(std::string_view url) {
  const std::string u(url);
  char* perr = nullptr;
  std::unique_ptr<PQconninfoOption, OptionsDeleter> opts(PQconninfoParse(u.c_str(), &perr));
  if (!opts) {
    std::string why = perr != nullptr ? one_line(perr) : "out of memory";
    PQfreemem(perr);
    return std::unexpected(Error{ErrorCode::invalid_argument, redacted_url(u) + ": not a PostgreSQL URL: " + why, {}});
  }
  for (PQconninfoOption* o = opts.get(); o->keyword != nullptr; ++o) {
    if (std::strcmp(o->keyword, "password") == 0 && o->val != nullptr && *o->val != '\0') {
      return std::unexpected(Error{
          ErrorCode::invalid_argument,
          redacted_url(u) + ": the URL carries a password; passwords never go on a command line or into a "
                            "config file: put it in the libpq password file (~/.pgpass or $PGPASSFILE, mode 0600) "
                            "or use a service file (service=NAME, ~/.pg_service.conf or $PGSERVICEFILE)",
          {}});
    }
  }
  // Defaults first: anything the URL says overrides them (expand_dbname).
  const char* keys[] = {"connect_timeout", "application_name", "dbname", nullptr};
  const char* vals[] = {"10", "ats", u.c_str(), nullptr};
  PGconn* c = PQconnectdbParams(keys, vals, 1);
  if (c == nullptr) return std::unexpected(Error{ErrorCode::internal, "libpq: out of memory", {}});
  if (PQstatus(c) != CONNECTION_OK) {
    const std::string msg = one_line(PQerrorMessage(c));
    const bool needs_password = PQconnectionNeedsPassword(c) != 0;
    PQfinish(c);
    if (needs_password) {
      return std::unexpected(Error{ErrorCode::auth,
                                   redacted_url(u) + ": the server asks for a password and none was found: put "
                                                     "it in ~/.pgpass or the file $PGPASSFILE names (mode 0600), "
                                                     "or in a service file (" + msg + ")",
                                   "28P01"});
    }
    ErrorCode code = ErrorCode::connection;
    if (msg.find("authentication failed") != std::string::npos ||
        (msg.find("role") != std::string::npos && msg.find("does not exist") != std::string::npos) ||
        msg.find("no pg_hba.conf entry") != std::string::npos || msg.find("not permitted to log in") != std::string::npos)
      code = ErrorCode::auth;
    else if (msg.find("database") != std::string::npos && msg.find("does not exist") != std::string::npos)
      code = ErrorCode::schema;
    return std::unexpected(Error{code, redacted_url(u) + ": cannot connect: " + msg, {}});
  }
  Connection conn(c, describe_conn(c));
  // UTC in and out; shortest-exact float output (PostgreSQL ≥ 12 with extra_float_digits > 0).
  if (auto s = conn.exec("SET TIME ZONE 'UTC'; SET extra_float_digits = 3; SET client_encoding = 'UTF8'; SET client_min_messages = warning"); !s)
    return std::unexpected(s.error());
  return conn;
}

Connection::Connection(Connection&& o) noexcept : conn_(o.conn_), describe_(std::move(o.describe_)) {
  o.conn_ = nullptr;
}

Connection& Connection::operator=(Connection&& o) noexcept {
  if (this != &o) {
    if (conn_ != nullptr) PQfinish(conn_);
    conn_ = o.conn_;
    describe_ = std::move(o.describe_);
    o.conn_ = nullptr;
  }
  return *this;
}

Connection::~Connection() {
  if (conn_ != nullptr) PQfinish(conn_);
}

std::string Connection::user() const { return conn_ != nullptr ? PQuser(conn_) : ""; }
bool Connection::alive() const { return conn_ != nullptr && PQstatus(conn_) == CONNECTION_OK; }

Error Connection::error_from(pg_result* r, std::string_view what) const {
  std::string state;
  std::string msg;
  if (r != nullptr) {
    if (const char* s = PQresultErrorField(r, PG_DIAG_SQLSTATE)) state = s;
    if (const char* m = PQresultErrorField(r, PG_DIAG_MESSAGE_PRIMARY)) msg = m;
    if (const char* d = PQresultErrorField(r, PG_DIAG_MESSAGE_DETAIL)) msg += std::string(" (") + d + ")";
  }
  if (msg.empty()) msg = one_line(PQerrorMessage(conn_));
  ErrorCode code = state.empty() ? ErrorCode::internal : kind_of_sqlstate(state);
  if (PQstatus(conn_) != CONNECTION_OK) code = ErrorCode::connection;
  std::string text = describe_ + ": " + std::string(what) + ": " + one_line(msg);
  if (!state.empty()) text += " [SQLSTATE " + state + "]";
  if (code == ErrorCode::connection) text += "; the server is unreachable or went away, run the command again when it is back";
  return Error{code, text, state};
}

Status Connection::exec(std::string_view sql) {
  PGresult* r = PQexec(conn_, std::string(sql).c_str());
  const ExecStatusType st = PQresultStatus(r);
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) {
    PQclear(r);
    return {};
  }
  Error e = error_from(r, sql.substr(0, 60));
  PQclear(r);
  return std::unexpected(e);
}

Result<Rows> Connection::query(std::string_view sql, const std::vector<Param>& params) {
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const auto& p : params) values.push_back(p ? p->c_str() : nullptr);
  PGresult* r = PQexecParams(conn_, std::string(sql).c_str(), static_cast<int>(params.size()), nullptr,
                             values.data(), nullptr, nullptr, 0);
  const ExecStatusType st = PQresultStatus(r);
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return Rows(r);
  Error e = error_from(r, sql.substr(0, 60));
  PQclear(r);
  return std::unexpected(e);
}

void Connection::rollback() {
  if (alive()) PQclear(PQexec(conn_, "ROLLBACK"));
}

Result<std::int64_t> Connection::copy_in(std::string_view copy_sql,
                                         const std::function<bool(std::string& buffer)>& produce) {
  PGresult* start = PQexec(conn_, std::string(copy_sql).c_str());
  if (PQresultStatus(start) != PGRES_COPY_IN) {
    Error e = error_from(start, copy_sql.substr(0, 60));
    PQclear(start);
    return std::unexpected(e);
  }
  PQclear(start);
  std::string buf;
  buf.reserve(kCopyChunkBytes + 4096);
  bool more = true;
  bool sent_ok = true;
  while (more && sent_ok) {
    more = produce(buf);
    if (buf.size() >= kCopyChunkBytes || (!more && !buf.empty())) {
      sent_ok = PQputCopyData(conn_, buf.data(), static_cast<int>(buf.size())) == 1;
      buf.clear();
    }
  }
  if (sent_ok) sent_ok = PQputCopyEnd(conn_, nullptr) == 1;
  std::optional<Error> failure;
  std::int64_t rows = 0;
  while (PGresult* r = PQgetResult(conn_)) {
    if (PQresultStatus(r) == PGRES_COMMAND_OK) {
      const char* t = PQcmdTuples(r);
      std::from_chars(t, t + std::strlen(t), rows);
    } else if (!failure) {
      failure = error_from(r, copy_sql.substr(0, 60));
    }
    PQclear(r);
    if (PQstatus(conn_) != CONNECTION_OK) break;
  }
  if (!sent_ok && !failure) failure = error_from(nullptr, copy_sql.substr(0, 60));
  if (failure) return std::unexpected(*failure);
  return rows;
}

// ---- COPY text format ------------------------------------------------------------------

void copy_text_field(std::string& out, std::string_view value) {
  for (char c : value) {
    switch (c) {
      case '\\': out += "\\\\"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      default: out += c;
    }
  }
}

void copy_real_field(std::string& out, double value) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, end);
}

void copy_integer_field(std::string& out, std::int64_t value) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, end);
}

void copy_bytea_field(std::string& out, std::string_view bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += "\\\\x";
  for (unsigned char b : bytes) {
    out += kHex[b >> 4];
    out += kHex[b & 0xF];
  }
}

std::string real_text(double value) {
  std::string s;
  copy_real_field(s, value);
  return s;
}

}  // namespace ats::db::central
