// leases.cpp — run sessions and the one-owner lease (leases.hpp).
#include "ats/db/leases.hpp"

#include "ats/db/bind_all.hpp"

#include "sql_util.hpp"

#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include <signal.h>
#include <unistd.h>

namespace ats::db {

using detail::in_file;

namespace {

constexpr std::string_view kSessionSelect =
    "SELECT s.run_id, r.guid, s.session, s.pid, s.host, s.process_start, s.started_at, s.heartbeat_at, "
    "s.heartbeat_time_s, s.ended_at, coalesce(s.end_reason, ''), s.chamber_endpoint, s.clock, s.epoch_clock_s, "
    "s.epoch_unix_s, s.first_time_s, s.skipped_samples FROM run_sessions s JOIN runs r ON r.id = s.run_id ";

RunSession read_session(const Statement& st) {
  RunSession s;
  s.run_id = st.column_int(0);
  s.guid = st.column_text(1);
  s.session = static_cast<int>(st.column_int(2));
  s.holder.pid = static_cast<long>(st.column_int(3));
  s.holder.host = st.column_text(4);
  s.holder.process_start = st.column_text(5);
  s.started_at_utc = st.column_text(6);
  s.heartbeat_at_utc = st.column_text(7);
  s.heartbeat_time_s = st.column_optional_double(8);
  if (!st.column_is_null(9)) s.ended_at_utc = st.column_text(9);
  s.end_reason = st.column_text(10);
  s.axis.chamber_endpoint = st.column_text(11);
  s.axis.clock = st.column_text(12);
  s.axis.epoch_clock_s = st.column_optional_double(13);
  s.axis.epoch_unix_s = st.column_optional_double(14);
  s.axis.first_time_s = st.column_optional_double(15);
  s.axis.skipped_samples = st.column_int(16);
  return s;
}

template <class Bind>
Result<std::vector<RunSession>> query_sessions(Database& db, std::string_view tail, Bind bind) {
  return detail::query_rows<RunSession>(db, std::string(kSessionSelect) + std::string(tail), "read run_sessions", bind,
                                        read_session);
}

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

/// Field 22 (starttime, clock ticks since boot) of /proc/<pid>/stat; "" when unreadable.
std::string start_tick(long pid) {
  const std::string stat = first_line("/proc/" + std::to_string(pid) + "/stat");
  // The command name (field 2) is in parentheses and may hold blanks: count from the last ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return "";
  std::istringstream rest(stat.substr(close + 1));
  std::string field;
  for (int i = 3; i <= 22 && (rest >> field); ++i) {
    if (i == 22) return field;
  }
  return "";
}

std::string process_start_of(long pid) {
  const std::string tick = start_tick(pid);
  if (tick.empty()) return "";
  return first_line("/proc/sys/kernel/random/boot_id") + "/" + tick;
}

/// Field 3 (state) of /proc/<pid>/stat; 0 when unreadable.
char process_state(long pid) {
  const std::string stat = first_line("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  return close == std::string::npos || close + 2 >= stat.size() ? 0 : stat[close + 2];
}

/// A process that can still act: it exists and is not a zombie (dead, waiting to be reaped).
bool process_exists(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  return process_state(pid) != 'Z';
}

std::string age_text(double seconds) {
  char b[48];
  if (!std::isfinite(seconds)) return "unknown";
  std::snprintf(b, sizeof b, "%.1f s ago", std::max(0.0, seconds));
  return b;
}

/// UPDATE the open session `session` of run `run_id` (not ended): `set` is the SET list,
/// with ?1 the time now (UTC, ISO 8601) and ?2 `value`. A failure names `what`.
template <class Value>
Status update_open_session(Database& db, RowId run_id, int session, std::string_view set, Value value,
                           std::string_view what) {
  auto st = Statement::prepare(db, "UPDATE run_sessions SET " + std::string(set) +
                                       " WHERE run_id = ?3 AND session = ?4 AND ended_at IS NULL");
  if (!st) return std::unexpected(st.error());
  bind_all(st.value(), utc_now_iso8601(), value, run_id, session);
  if (auto s = st.value().run(); !s) return std::unexpected(in_file(db, what, s.error()));
  return {};
}
}  // namespace

ProcessIdentity process_identity(long pid) {
  ProcessIdentity p;
  p.pid = pid;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0) p.host = host;
  p.process_start = process_start_of(p.pid);
  return p;
}

ProcessIdentity this_process() { return process_identity(static_cast<long>(::getpid())); }

double unix_now_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::optional<double> parse_utc_iso8601(std::string_view text) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0, ms = 0;
  const std::string t(text);
  if (std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ", &y, &mo, &d, &h, &mi, &s, &ms) != 7) return std::nullopt;
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = s;
  const std::time_t secs = ::timegm(&tm);
  if (secs == static_cast<std::time_t>(-1)) return std::nullopt;
  return static_cast<double>(secs) + ms / 1000.0;
}

bool lease_is_stale(const RunSession& s, double now_unix_s, double stale_after_s) {
  if (s.ended_at_utc) return true;
  if (s.holder.host == this_process().host) {
    if (!process_exists(s.holder.pid)) return true;
    // Same pid, other process: the holder died and its pid was given to another.
    if (!s.holder.process_start.empty()) {
      const std::string now_start = process_start_of(s.holder.pid);
      if (!now_start.empty() && now_start != s.holder.process_start) return true;
    }
    return false;
  }
  const auto beat = parse_utc_iso8601(s.heartbeat_at_utc);
  return !beat || now_unix_s - *beat > stale_after_s;
}

std::string describe_holder(const RunSession& s, double now_unix_s) {
  const auto beat = parse_utc_iso8601(s.heartbeat_at_utc);
  return "pid " + std::to_string(s.holder.pid) + " on host " + s.holder.host + " (session " +
         std::to_string(s.session) + " since " + s.started_at_utc + ", heartbeat " +
         age_text(beat ? now_unix_s - *beat : NAN) + ")";
}

Result<AcquiredLease> acquire_run_lease(Database& db, const NewSession& n, double stale_after_s) {
  // BEGIN IMMEDIATE: two processes racing for one lease are serialised by the
  // write lock, and the unique index ux_run_sessions_lease backs it up.
  if (auto st = db.begin(); !st) return std::unexpected(in_file(db, "acquire lease", st.error()));
  auto fail = [&](Error e) -> Result<AcquiredLease> {
    (void)db.rollback();
    return std::unexpected(std::move(e));
  };
  auto exists = Statement::prepare(db, "SELECT guid FROM runs WHERE id = ?");
  if (!exists) return fail(exists.error());
  exists.value().bind(1, n.run_id);
  if (!exists.value().step_row())
    return fail(Error{ErrorCode::not_found, db.path().string() + ": no run with id " + std::to_string(n.run_id)});
  const std::string guid = exists.value().column_text(0);
  exists.value().reset();

  auto held = active_lease(db, n.run_id);
  if (!held) return fail(held.error());
  AcquiredLease out;
  const double now = unix_now_s();
  if (held.value()) {
    const RunSession& h = *held.value();
    if (!lease_is_stale(h, now, stale_after_s))
      return fail(Error{ErrorCode::held, "run " + guid + " is held by " + describe_holder(h, now)});
    auto end = Statement::prepare(db, "UPDATE run_sessions SET ended_at = ?, end_reason = ? WHERE run_id = ? AND session = ?");
    if (!end) return fail(end.error());
    end.value().bind(1, utc_now_iso8601());
    end.value().bind(2, "taken over by pid " + std::to_string(n.holder.pid) + " on host " + n.holder.host +
                            ": holder gone");
    end.value().bind(3, n.run_id);
    end.value().bind(4, h.session);
    if (auto st = end.value().run(); !st) return fail(in_file(db, "end stale lease", st.error()));
    out.taken_over = h;
  }
  auto next = Statement::prepare(db, "SELECT coalesce(max(session), 0) + 1 FROM run_sessions WHERE run_id = ?");
  if (!next) return fail(next.error());
  next.value().bind(1, n.run_id);
  if (!next.value().step_row()) return fail(in_file(db, "number session", next.value().status().error()));
  out.session = static_cast<int>(next.value().column_int(0));
  next.value().reset();

  auto ins = Statement::prepare(
      db, "INSERT INTO run_sessions(run_id, session, pid, host, process_start, started_at, heartbeat_at, "
          "heartbeat_time_s, chamber_endpoint, clock, epoch_clock_s, epoch_unix_s, first_time_s, skipped_samples) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!ins) return fail(ins.error());
  const std::string at = utc_now_iso8601();
  Statement& s = ins.value();
  s.bind(1, n.run_id);
  s.bind(2, out.session);
  s.bind(3, static_cast<std::int64_t>(n.holder.pid));
  s.bind(4, n.holder.host);
  s.bind(5, n.holder.process_start);
  s.bind(6, at);
  s.bind(7, at);
  s.bind(8, n.axis.first_time_s);
  s.bind(9, n.axis.chamber_endpoint);
  s.bind(10, n.axis.clock);
  s.bind(11, n.axis.epoch_clock_s);
  s.bind(12, n.axis.epoch_unix_s);
  s.bind(13, n.axis.first_time_s);
  s.bind(14, static_cast<std::int64_t>(n.axis.skipped_samples));
  if (auto st = s.run(); !st) return fail(in_file(db, "start session of run " + guid, st.error()));
  if (auto st = db.commit(); !st) return fail(in_file(db, "acquire lease", st.error()));
  return out;
}

Status renew_run_lease(Database& db, RowId run_id, int session, std::optional<double> run_time_s) {
  if (auto s = update_open_session(db, run_id, session, "heartbeat_at = ?1, heartbeat_time_s = coalesce(?2, heartbeat_time_s)",
                                    run_time_s, "renew lease");
      !s)
    return s;
  if (db.changes() == 0)
    return std::unexpected(Error{ErrorCode::held, db.path().string() + ": session " + std::to_string(session) +
                                                      " of run " + std::to_string(run_id) + " no longer holds the lease"});
  return {};
}

Status record_session_time_axis(Database& db, RowId run_id, int session, const SessionTimeAxis& a) {
  auto st = Statement::prepare(
      db, "UPDATE run_sessions SET chamber_endpoint = ?, clock = ?, epoch_clock_s = ?, epoch_unix_s = ?, "
          "first_time_s = ?, heartbeat_time_s = ?, skipped_samples = ? WHERE run_id = ? AND session = ?");
  if (!st) return std::unexpected(st.error());
  Statement& s = st.value();
  // first_time_s twice: the session's start is also its first heartbeat time.
  bind_all(s, a.chamber_endpoint, a.clock, a.epoch_clock_s, a.epoch_unix_s, a.first_time_s, a.first_time_s,
           a.skipped_samples, run_id, session);
  if (auto r = s.run(); !r) return std::unexpected(in_file(db, "record session time axis", r.error()));
  if (db.changes() == 0)
    return std::unexpected(Error{ErrorCode::not_found, db.path().string() + ": no session " + std::to_string(session) +
                                                           " of run " + std::to_string(run_id)});
  return {};
}

Status end_run_lease(Database& db, RowId run_id, int session, std::string_view reason) {
  return update_open_session(db, run_id, session, "ended_at = ?1, end_reason = ?2", reason, "end lease");
}

Result<std::vector<RunSession>> run_sessions(Database& db, RowId run_id) {
  return query_sessions(db, "WHERE s.run_id = ? ORDER BY s.session", [&](Statement& st) { st.bind(1, run_id); });
}

Result<std::vector<RunSession>> active_leases(Database& db) {
  return query_sessions(db, "WHERE s.ended_at IS NULL ORDER BY s.run_id", [](Statement&) {});
}

Result<std::optional<RunSession>> active_lease(Database& db, RowId run_id) {
  auto held = query_sessions(db, "WHERE s.run_id = ? AND s.ended_at IS NULL", [&](Statement& st) { st.bind(1, run_id); });
  if (!held) return std::unexpected(held.error());
  if (held.value().empty()) return std::optional<RunSession>{};
  return std::optional<RunSession>(std::move(held.value().front()));
}

}  // namespace ats::db
