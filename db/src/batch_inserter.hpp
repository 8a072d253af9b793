// batch_inserter.hpp — internal: the queue format between SampleWriter::push()
// and the writer thread, and the writer of one batch in one transaction.
//
// Used by SampleWriter and by nothing else. Samples are queued as fixed-size
// QueuedSample rows in SampleChunk blocks (no heap per sample: raw_unit becomes
// an index into the writer's unit table). The inserter hands a whole batch of
// chunks to SQLite in ONE statement,
//
//   INSERT INTO samples(...) SELECT ... FROM ats_sample_batch
//
// where ats_sample_batch is an eponymous virtual table on the writer's own
// connection that reads the chunks in place (no bind calls, one step per
// batch: measured 25-35 % less CPU per row than 64-row multi-VALUES INSERTs).
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"
#include "ats/db/statement.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_set>
#include <vector>

namespace ats::db::detail {

/// One Sample as queued: the same values, raw_unit as an index into the unit
/// table. Plain data (no initialisers) so that a new chunk is not zeroed twice.
struct QueuedSample {
  RowId run_id;
  RowId device_id;
  std::int64_t seq;
  double time_s;
  double setpoint_c;
  double air_temp_c;
  double fixture_temp_c;  ///< valid if has_fixture_temp
  double dut_temp_c;      ///< valid if has_dut_temp
  double position_deg;
  double raw_value;
  std::int32_t cycle;
  std::int32_t segment;
  std::uint16_t unit;  ///< index into the writer's unit table
  bool has_fixture_temp;
  bool has_dut_temp;
};
static_assert(sizeof(QueuedSample) == 96);

/// A block of queued samples, filled front to back by push(); rows[0, size)
/// are valid.
struct SampleChunk {
  /// 2048 x 96 B = 192 KiB: few chunks per batch, small enough to recycle.
  static constexpr std::size_t kCapacity = 2048;
  std::size_t size = 0;
  std::array<QueuedSample, kCapacity> rows;  // not initialised (see new_touched_chunk)
};

/// A chunk whose pages are resident: one byte per 4 KiB page is written here
/// (the kernel zero-fills the page on that first touch), so that filling it
/// later does not page-fault; no full memset on top of the kernel's.
inline std::unique_ptr<SampleChunk> new_touched_chunk() {
  auto c = std::make_unique_for_overwrite<SampleChunk>();
  c->size = 0;
  auto* bytes = reinterpret_cast<volatile unsigned char*>(c->rows.data());
  constexpr std::size_t kPage = 4096;
  for (std::size_t i = 0; i < sizeof c->rows; i += kPage) bytes[i] = 0;
  bytes[sizeof c->rows - 1] = 0;
  return c;
}

using ChunkList = std::vector<std::unique_ptr<SampleChunk>>;

/// What the virtual table reads during one INSERT ... SELECT (owned by the
/// connection's module, stable address). Position of the row being produced is
/// kept so that an error names the sample that failed.
struct BatchFeed {
  const ChunkList* chunks = nullptr;
  const std::vector<std::string>* units = nullptr;
  std::size_t chunk = 0;  ///< current chunk of the running statement
  std::size_t row = 0;    ///< current row in it
};

class BatchInserter {
 public:
  /// Registers the ats_sample_batch module on `db` and prepares the statements.
  [[nodiscard]] static Result<BatchInserter> create(Database& db);

  /// BEGIN IMMEDIATE; insert all samples of `chunks` (in order) and `chamber`;
  /// COMMIT. `units` resolves QueuedSample::unit. On failure the transaction is
  /// rolled back and the Error names the file and the sample that failed.
  [[nodiscard]] Status write(const ChunkList& chunks, const std::vector<std::string>& units,
                             std::span<const ChamberLogEntry> chamber);

 private:
  BatchInserter(Database& db, BatchFeed* feed, Statement samples, Statement chamber, Statement pair)
      : db_(&db), feed_(feed), samples_(std::move(samples)), chamber_(std::move(chamber)),
        pair_(std::move(pair)) {}
  [[nodiscard]] Status register_pairs(const ChunkList& chunks);
  [[nodiscard]] Status insert_samples(const ChunkList& chunks, const std::vector<std::string>& units);

  struct PairHash {
    std::size_t operator()(const std::pair<RowId, RowId>& p) const noexcept {
      return std::hash<RowId>()(p.first * 1000003 ^ p.second);
    }
  };

  Database* db_;
  BatchFeed* feed_;  // owned by the module registered on db_ (freed when it closes)
  Statement samples_;
  Statement chamber_;
  Statement pair_;
  std::unordered_set<std::pair<RowId, RowId>, PairHash> known_pairs_;
  // The last pairs seen (all also in known_pairs_), replaced round-robin.
  std::array<std::pair<RowId, RowId>, 16> recent_pairs_ = filled_pairs();
  std::size_t next_recent_ = 0;
  void remember_recent(const std::pair<RowId, RowId>& key) {
    recent_pairs_[next_recent_] = key;
    next_recent_ = (next_recent_ + 1) % recent_pairs_.size();
  }
  static std::array<std::pair<RowId, RowId>, 16> filled_pairs() {
    std::array<std::pair<RowId, RowId>, 16> a;
    a.fill({-1, -1});  // no real row id is negative
    return a;
  }
};

}  // namespace ats::db::detail
