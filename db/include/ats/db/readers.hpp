// readers.hpp — reading samples and the chamber log back (fit, report, resume).
//
// All readers see only committed data (WAL snapshot at the start of the call),
// so they can run on their own Database while a SampleWriter is writing.
// Ordering is always by seq (per-run numbering, see records.hpp).
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace ats::db {

/// Samples of a run ordered by seq; only those of `device_id` when given.
/// An unknown run gives an empty vector (not an error).
[[nodiscard]] Result<std::vector<Sample>> read_samples(Database& db, RowId run_id,
                                                       std::optional<RowId> device_id = std::nullopt);

/// Stream samples of a run ordered by seq without holding them all in memory.
/// `visit` returns false to stop early. Fails only on SQLite errors.
[[nodiscard]] Status for_each_sample(Database& db, RowId run_id, std::optional<RowId> device_id,
                                     const std::function<bool(const Sample&)>& visit);

/// Number of committed samples of a run (all devices).
[[nodiscard]] Result<std::int64_t> count_samples(Database& db, RowId run_id);

/// The last committed sample position of a run (largest seq and its time_s),
/// nullopt when the run has no samples. A resumed run continues at seq + 1.
[[nodiscard]] Result<std::optional<SamplePosition>> last_sample(Database& db, RowId run_id);

/// How far a run's stored rows reach (for resuming without meeting any of them again).
struct RunExtent {
  std::optional<double> last_sample_time_s;  ///< latest samples.time_s
  std::optional<double> last_chamber_log_s;  ///< latest chamber_log.time_s
  std::optional<double> last_event_s;        ///< latest events.time_s
  std::int64_t chamber_log_rows = 0;         ///< one per sample the station took
  std::optional<SamplePosition> last_sample; ///< largest seq and its time_s
  /// The latest of the three times (0 when nothing is stored), s.
  double last_time_s() const;
};

/// The extent of run `run_id`'s samples, chamber log and events (empty for an unknown run).
[[nodiscard]] Result<RunExtent> run_extent(Database& db, RowId run_id);

/// Chamber log of a run ordered by time_s.
[[nodiscard]] Result<std::vector<ChamberLogEntry>> read_chamber_log(Database& db, RowId run_id);

}  // namespace ats::db
