// batch_inserter.cpp — one transaction per batch of samples (see batch_inserter.hpp).
#include "batch_inserter.hpp"

#include <sqlite3.h>

#include <string>

namespace ats::db::detail {
namespace {

std::string insert_sql(int rows) {
  std::string sql =
      "INSERT INTO samples(run_id, seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, "
      "fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit) VALUES ";
  for (int r = 0; r < rows; ++r) {
    if (r > 0) sql += ',';
    sql += "(?,?,?,?,?,?,?,?,?,?,?,?,?)";
  }
  return sql;
}

// Bind one sample at parameter offset `base` (0-based) with the raw C API:
// this is the hot loop of ingestion, one call per column.
inline void bind_sample(sqlite3_stmt* st, int base, const Sample& s) {
  sqlite3_bind_int64(st, base + 1, s.run_id);
  sqlite3_bind_int64(st, base + 2, s.seq);
  sqlite3_bind_int64(st, base + 3, s.device_id);
  sqlite3_bind_double(st, base + 4, s.time_s);
  sqlite3_bind_int(st, base + 5, s.cycle);
  sqlite3_bind_int(st, base + 6, s.segment);
  sqlite3_bind_double(st, base + 7, s.setpoint_c);
  sqlite3_bind_double(st, base + 8, s.air_temp_c);
  if (s.fixture_temp_c) sqlite3_bind_double(st, base + 9, *s.fixture_temp_c);
  else sqlite3_bind_null(st, base + 9);
  if (s.dut_temp_c) sqlite3_bind_double(st, base + 10, *s.dut_temp_c);
  else sqlite3_bind_null(st, base + 10);
  sqlite3_bind_double(st, base + 11, s.position_deg);
  sqlite3_bind_double(st, base + 12, s.raw_value);
  sqlite3_bind_text(st, base + 13, s.raw_unit.data(), static_cast<int>(s.raw_unit.size()),
                    SQLITE_STATIC);
}

}  // namespace

Result<BatchInserter> BatchInserter::create(Database& db) {
  auto many = Statement::prepare(db, insert_sql(kRowsPerStatement));
  if (!many) return many.error();
  auto one = Statement::prepare(db, insert_sql(1));
  if (!one) return one.error();
  auto chamber = Statement::prepare(
      db, "INSERT OR REPLACE INTO chamber_log(run_id, time_s, setpoint_c, air_temp_c, product_temp_c) "
          "VALUES (?, ?, ?, ?, ?)");
  if (!chamber) return chamber.error();
  // Foreign keys on run_devices make this fail with not_found for an unknown run or device.
  auto pair = Statement::prepare(
      db, "INSERT INTO run_devices(run_id, device_id) VALUES (?, ?) ON CONFLICT DO NOTHING");
  if (!pair) return pair.error();
  return BatchInserter(db, std::move(many.value()), std::move(one.value()),
                       std::move(chamber.value()), std::move(pair.value()));
}

Status BatchInserter::register_pairs(std::span<const Sample> samples) {
  for (const Sample& s : samples) {
    const std::pair<RowId, RowId> key{s.run_id, s.device_id};
    if (key == last_pair_) continue;
    last_pair_ = key;
    if (known_pairs_.contains(key)) continue;
    pair_.bind(1, s.run_id);
    pair_.bind(2, s.device_id);
    if (auto st = pair_.run(); !st) {
      last_pair_ = {-1, -1};
      return Error{st.error().code, db_->path().string() + ": sample seq " + std::to_string(s.seq) +
                                        " of run " + std::to_string(s.run_id) + ", device " +
                                        std::to_string(s.device_id) + ": " + st.error().message};
    }
    known_pairs_.insert(key);
  }
  return Status::ok();
}

Status BatchInserter::insert_samples(std::span<const Sample> samples) {
  sqlite3* db = db_->handle();
  std::size_t i = 0;
  auto fail = [&](int rc, std::size_t first) -> Status {
    const Sample& s = samples[first];
    return sqlite_error(rc,
                        db_->path().string() + ": insert samples from seq " + std::to_string(s.seq) +
                            " of run " + std::to_string(s.run_id),
                        sqlite3_errmsg(db));
  };
  sqlite3_stmt* many = many_.handle();
  for (; i + kRowsPerStatement <= samples.size(); i += kRowsPerStatement) {
    for (int r = 0; r < kRowsPerStatement; ++r) bind_sample(many, r * kColumns, samples[i + r]);
    const int rc = sqlite3_step(many);
    sqlite3_reset(many);
    if (rc != SQLITE_DONE) return fail(rc, i);
  }
  sqlite3_stmt* one = one_.handle();
  for (; i < samples.size(); ++i) {
    bind_sample(one, 0, samples[i]);
    const int rc = sqlite3_step(one);
    sqlite3_reset(one);
    if (rc != SQLITE_DONE) return fail(rc, i);
  }
  // Drop the SQLITE_STATIC text pointers into the caller's batch before it is reused.
  sqlite3_clear_bindings(many);
  sqlite3_clear_bindings(one);
  return Status::ok();
}

Status BatchInserter::write(std::span<const Sample> samples, std::span<const ChamberLogEntry> chamber) {
  if (samples.empty() && chamber.empty()) return Status::ok();
  if (auto s = db_->exec("BEGIN IMMEDIATE"); !s) return s;
  Status s = register_pairs(samples);
  if (s) s = insert_samples(samples);
  for (const ChamberLogEntry& e : chamber) {
    if (!s) break;
    chamber_.bind(1, e.run_id);
    chamber_.bind(2, e.time_s);
    chamber_.bind(3, e.setpoint_c);
    chamber_.bind(4, e.air_temp_c);
    chamber_.bind(5, e.product_temp_c);
    s = chamber_.run();
    if (!s) {
      s = Error{s.error().code, db_->path().string() + ": chamber_log of run " +
                                    std::to_string(e.run_id) + ": " + s.error().message};
    }
  }
  if (s) s = db_->exec("COMMIT");
  if (!s) {
    (void)db_->exec("ROLLBACK");
    // Pairs registered in the rolled-back transaction are gone again.
    known_pairs_.clear();
    last_pair_ = {-1, -1};
  }
  return s;
}

}  // namespace ats::db::detail
