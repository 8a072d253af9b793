// leases.hpp — one owner per run: run sessions and the lease (schema v4,
// table run_sessions, docs/schema.md "Run sessions and leases").
//
// Every process that drives a run opens a SESSION (1 = the process that
// started the run, 2 = its first resume, ...). The session whose ended_at is
// NULL holds the run's LEASE: no other process may drive the run while it is
// held by a live process. The holder refreshes heartbeat_at every few seconds
// (renew_run_lease) and ends the session when it stops (end_run_lease).
//
// A lease is STALE when its holder is gone:
//   same host:  no process with that pid (or only its zombie), or one whose
//               start identity (boot id + start tick from /proc) differs —
//               the pid was reused;
//   other host: heartbeat older than `stale_after_s` (no way to ask the host).
// acquire_run_lease takes a stale lease over (the old session is ended with
// end_reason "taken over: ...") and refuses a live one with ErrorCode::held
// and a message naming the holder's pid, host, start and last heartbeat.
//
// Everything here is readable by another process at any time (the web UI
// re-attaches to runs still leased): active_leases(), or the rows of run_sessions with ended_at NULL.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::db {

/// Default for stale_after_s: a holder on another host that has not renewed
/// for this long is presumed gone (heartbeats come every ~2 s).
inline constexpr double kLeaseStaleAfter_s = 60.0;

/// Who is asking, as stored in the session row.
struct ProcessIdentity {
  long pid = 0;
  std::string host;
  std::string process_start;  ///< "<boot id>/<start tick>" on Linux, "" when unknown
};

/// This process: getpid(), gethostname(), /proc/sys/kernel/random/boot_id and
/// field 22 of /proc/self/stat.
ProcessIdentity this_process();
/// Process `pid` of this host as this_process() would describe it; process_start
/// is "" when the process does not exist (or /proc cannot be read).
ProcessIdentity process_identity(long pid);

/// A session's place on the run's one time axis: what it learns once its
/// links are open (its clock, where run time 0 is on it, where it starts and
/// what the interruption before it left out) and the endpoint it used.
struct SessionTimeAxis {
  std::string chamber_endpoint;             ///< e.g. "tcp://127.0.0.1:15020 unit 1" (a resume reuses it)
  std::string clock;                        ///< "real", "rig-stepped", "rig-scaled xN"
  std::optional<double> epoch_clock_s;      ///< the session clock's reading at run time 0, s
  std::optional<double> epoch_unix_s;       ///< UTC (Unix s) at run time 0 (wall-clock sessions)
  std::optional<double> first_time_s;       ///< run time at the session's start, s
  std::int64_t skipped_samples = 0;         ///< grid samples left out by the interruption before it
};

/// One row of run_sessions (with the run's GUID).
struct RunSession {
  RowId run_id = 0;
  std::string guid;
  int session = 0;
  ProcessIdentity holder;
  std::string started_at_utc;
  std::string heartbeat_at_utc;
  std::optional<double> heartbeat_time_s;   ///< run time at the last heartbeat, s
  std::optional<std::string> ended_at_utc;  ///< nullopt while the lease is held
  std::string end_reason;
  SessionTimeAxis axis;                     ///< its clock and where it stands on the run's time axis
};

/// What a new session records when it takes the lease.
struct NewSession {
  RowId run_id = 0;
  ProcessIdentity holder;  ///< usually this_process()
  SessionTimeAxis axis;    ///< as far as known when the lease is taken (record_session_time_axis completes it)
};

struct AcquiredLease {
  int session = 0;                       ///< the new session's number
  std::optional<RunSession> taken_over;  ///< the stale session this one replaced, if any
};

/// True when the process that holds `s` is gone (see the file comment).
/// `now_unix_s` is the present UTC time; heartbeats are compared with it.
bool lease_is_stale(const RunSession& s, double now_unix_s, double stale_after_s = kLeaseStaleAfter_s);

/// Start a session of `run.run_id` holding its lease, in one write
/// transaction: refuses (ErrorCode::held, naming pid, host, start and heartbeat
/// age) when a live process holds it; takes a stale one over. not_found when
/// the run does not exist; busy/io/internal as the store fails. Opens its own
/// transaction: do not call it inside one.
[[nodiscard]] Result<AcquiredLease> acquire_run_lease(Database& db, const NewSession& run,
                                                      double stale_after_s = kLeaseStaleAfter_s);

/// Refresh the heartbeat of a held lease (heartbeat_at = now, heartbeat_time_s).
/// ErrorCode::held when the session no longer holds the lease (taken over).
[[nodiscard]] Status renew_run_lease(Database& db, RowId run_id, int session, std::optional<double> run_time_s);


/// Store `axis` in the session row (also as heartbeat_time_s = first_time_s).
/// not_found when the session does not exist.
[[nodiscard]] Status record_session_time_axis(Database& db, RowId run_id, int session, const SessionTimeAxis& axis);

/// End a session: ended_at = now, end_reason. Idempotent for an ended session.
[[nodiscard]] Status end_run_lease(Database& db, RowId run_id, int session, std::string_view reason);

/// Every session of a run, oldest first.
[[nodiscard]] Result<std::vector<RunSession>> run_sessions(Database& db, RowId run_id);

/// Every lease held now (ended_at NULL), by run id: what `ats serve` re-attaches
/// to. Includes stale ones; lease_is_stale() tells them apart.
[[nodiscard]] Result<std::vector<RunSession>> active_leases(Database& db);

/// The lease of one run held now (its session with ended_at NULL), nullopt when
/// none is; stale or not (lease_is_stale()). busy/io/internal as the store fails.
[[nodiscard]] Result<std::optional<RunSession>> active_lease(Database& db, RowId run_id);

/// "pid 1234 on host bench-3 (since 2026-…Z, heartbeat 1.2 s ago)".
std::string describe_holder(const RunSession& s, double now_unix_s);

/// The present UTC time, Unix seconds (with sub-second resolution).
double unix_now_s();
/// Parse the ISO-8601 UTC form utc_now_iso8601() writes; nullopt otherwise.
std::optional<double> parse_utc_iso8601(std::string_view text);

}  // namespace ats::db
