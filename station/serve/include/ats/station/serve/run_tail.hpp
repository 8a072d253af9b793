// run_tail.hpp — what a run added to the database since the last look.
//
// The station process commits its samples and chamber log at least every second
// (SampleWriter, WAL) and its events at once; a reader on its own connection sees
// whatever is committed. RunTail remembers how far it has read (largest chamber_log
// time_s, samples seq, events id of the run) and returns only what is newer, in
// order, at most `max_rows` rows of each table per call, plus the run's status.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <optional>
#include <vector>

namespace ats::station::serve {

struct RunDelta {
  std::vector<db::ChamberLogEntry> chamber;  ///< by time_s
  std::vector<db::Sample> samples;           ///< by seq
  std::vector<db::EventRecord> events;       ///< by id
  db::RunStatus status = db::RunStatus::running;
  bool more = false;  ///< a table had more than max_rows new rows: call again
};

class RunTail {
 public:
  explicit RunTail(db::RowId run_id) : run_id_(run_id) {}
  /// New rows since the last call. Fails with the store's error (the next call
  /// continues from the same place); not_found when the run does not exist.
  [[nodiscard]] db::Result<RunDelta> poll(db::Database& db, std::size_t max_rows = 20000);
  db::RowId run_id() const { return run_id_; }

 private:
  db::RowId run_id_;
  std::optional<double> chamber_time_s_;
  std::int64_t sample_seq_ = -1;
  db::RowId event_id_ = 0;
};

}  // namespace ats::station::serve
