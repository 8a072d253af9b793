// run_store.hpp — what a store holds about one run after `ats run`: the run
// record, its samples, chamber log, events and sessions, and the file's
// integrity check; with helpers the run tests share.
#pragma once

#include "ats/db/leases.hpp"
#include "ats/db/records.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ats::test {

struct StoredRun {
  db::RunRecord run;
  std::vector<db::Sample> samples;
  std::vector<db::ChamberLogEntry> chamber_log;
  std::vector<db::EventRecord> events;
  std::vector<db::RunSession> sessions;
  std::string integrity;  ///< PRAGMA integrity_check: "ok"
  std::size_t run_count = 0;

  /// An event of `kind` whose message starts with `prefix`.
  bool has_event(db::EventKind kind, const std::string& prefix) const;
  /// The first such event, or null.
  const db::EventRecord* find_event(db::EventKind kind, const std::string& prefix) const;
  /// Every event, one line each: "time_s kind message".
  std::string event_dump() const;
  /// Sample index k = seq / readings_per_sample → number of readings stored for it.
  std::map<std::int64_t, int> readings_per_tick(std::int64_t readings_per_sample) const;
};

/// Read the only run of the store at `db_path` (read-only). Records a
/// GoogleTest failure when the store cannot be opened or holds no run.
StoredRun read_stored_run(const std::filesystem::path& db_path);

/// Wait (polling a read-only connection) until `count_sql` (a query giving
/// one integer, e.g. "SELECT count(*) FROM samples") gives at least `at_least`;
/// false after `limit`.
bool wait_for_count(const std::filesystem::path& db_path, const std::string& count_sql, std::int64_t at_least,
                    std::chrono::milliseconds limit);

}  // namespace ats::test
