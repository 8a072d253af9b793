// batch_inserter.hpp — internal: writes one batch of samples in one transaction.
//
// Used by SampleWriter's thread and by nothing else. Holds the prepared
// statements of one connection: a 64-row multi-VALUES INSERT for the bulk of a
// batch, a 1-row INSERT for the tail, the chamber-log INSERT and the
// run_devices registration.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"
#include "ats/db/statement.hpp"

#include <span>
#include <unordered_set>

namespace ats::db::detail {

class BatchInserter {
 public:
  /// Rows per multi-row INSERT: 64 x 13 parameters = 832 < SQLITE_MAX_VARIABLE_NUMBER.
  static constexpr int kRowsPerStatement = 64;
  static constexpr int kColumns = 13;

  static Result<BatchInserter> create(Database& db);

  /// BEGIN IMMEDIATE; insert all; COMMIT. On failure the transaction is rolled
  /// back and the Error names the file and the first sample that failed.
  Status write(std::span<const Sample> samples, std::span<const ChamberLogEntry> chamber);

 private:
  BatchInserter(Database& db, Statement many, Statement one, Statement chamber, Statement pair)
      : db_(&db), many_(std::move(many)), one_(std::move(one)), chamber_(std::move(chamber)),
        pair_(std::move(pair)) {}
  Status register_pairs(std::span<const Sample> samples);
  Status insert_samples(std::span<const Sample> samples);

  struct PairHash {
    std::size_t operator()(const std::pair<RowId, RowId>& p) const noexcept {
      return std::hash<RowId>()(p.first * 1000003 ^ p.second);
    }
  };

  Database* db_;
  Statement many_;
  Statement one_;
  Statement chamber_;
  Statement pair_;
  std::unordered_set<std::pair<RowId, RowId>, PairHash> known_pairs_;
  std::pair<RowId, RowId> last_pair_{-1, -1};
};

}  // namespace ats::db::detail
