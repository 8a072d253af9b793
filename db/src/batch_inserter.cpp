// batch_inserter.cpp — one transaction per batch of samples, fed to SQLite by
// an eponymous virtual table over the queued chunks (see batch_inserter.hpp).
#include "batch_inserter.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <new>
#include <string>

namespace ats::db::detail {
namespace {

constexpr const char* kModuleName = "ats_sample_batch";

// Column order of the virtual table = column list of the INSERT below.
enum Column {
  kRunId, kSeq, kDeviceId, kTime, kCycle, kSegment, kSetpoint, kAir, kFixture, kDut, kPosition,
  kRawValue, kRawUnit
};
constexpr const char* kColumns =
    "run_id, seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, fixture_temp_c, "
    "dut_temp_c, position_deg, raw_value, raw_unit";

struct FeedTable {
  sqlite3_vtab base{};
  BatchFeed* feed = nullptr;
};
struct FeedCursor {
  sqlite3_vtab_cursor base{};
  BatchFeed* feed = nullptr;
  const SampleChunk* chunk = nullptr;  // null at end
};

// Skip to the next non-empty chunk from feed->chunk (row 0), or to the end.
void settle(FeedCursor* c) {
  BatchFeed& f = *c->feed;
  const ChunkList& list = *f.chunks;
  while (f.chunk < list.size() && list[f.chunk]->size == 0) ++f.chunk;
  c->chunk = f.chunk < list.size() ? list[f.chunk].get() : nullptr;
}

int feed_connect(sqlite3* db, void* aux, int, const char* const*, sqlite3_vtab** out, char**) {
  const std::string ddl = std::string("CREATE TABLE x(") + kColumns + ")";
  if (const int rc = sqlite3_declare_vtab(db, ddl.c_str()); rc != SQLITE_OK) return rc;
  sqlite3_vtab_config(db, SQLITE_VTAB_DIRECTONLY);  // not from triggers or views
  auto* t = static_cast<FeedTable*>(sqlite3_malloc(sizeof(FeedTable)));
  if (t == nullptr) return SQLITE_NOMEM;
  new (t) FeedTable{};
  t->feed = static_cast<BatchFeed*>(aux);
  *out = &t->base;
  return SQLITE_OK;
}
int feed_disconnect(sqlite3_vtab* t) {
  sqlite3_free(t);
  return SQLITE_OK;
}
int feed_best_index(sqlite3_vtab*, sqlite3_index_info* info) {
  info->estimatedCost = 1e6;  // one full scan, no constraints used
  info->estimatedRows = 65'536;
  return SQLITE_OK;
}
int feed_open(sqlite3_vtab* t, sqlite3_vtab_cursor** out) {
  auto* c = static_cast<FeedCursor*>(sqlite3_malloc(sizeof(FeedCursor)));
  if (c == nullptr) return SQLITE_NOMEM;
  new (c) FeedCursor{};
  c->feed = reinterpret_cast<FeedTable*>(t)->feed;
  *out = &c->base;
  return SQLITE_OK;
}
int feed_close(sqlite3_vtab_cursor* c) {
  sqlite3_free(c);
  return SQLITE_OK;
}
int feed_filter(sqlite3_vtab_cursor* cur, int, const char*, int, sqlite3_value**) {
  auto* c = reinterpret_cast<FeedCursor*>(cur);
  if (c->feed->chunks == nullptr) return SQLITE_MISUSE;  // only inside BatchInserter::write
  c->feed->chunk = 0;
  c->feed->row = 0;
  settle(c);
  return SQLITE_OK;
}
int feed_next(sqlite3_vtab_cursor* cur) {
  auto* c = reinterpret_cast<FeedCursor*>(cur);
  BatchFeed& f = *c->feed;
  if (++f.row >= c->chunk->size) {
    f.row = 0;
    ++f.chunk;
    settle(c);
  }
  return SQLITE_OK;
}
int feed_eof(sqlite3_vtab_cursor* cur) { return reinterpret_cast<FeedCursor*>(cur)->chunk == nullptr; }
int feed_column(sqlite3_vtab_cursor* cur, sqlite3_context* ctx, int col) {
  auto* c = reinterpret_cast<FeedCursor*>(cur);
  const QueuedSample& s = c->chunk->rows[c->feed->row];
  switch (col) {
    case kRunId: sqlite3_result_int64(ctx, s.run_id); break;
    case kSeq: sqlite3_result_int64(ctx, s.seq); break;
    case kDeviceId: sqlite3_result_int64(ctx, s.device_id); break;
    case kTime: sqlite3_result_double(ctx, s.time_s); break;
    case kCycle: sqlite3_result_int(ctx, s.cycle); break;
    case kSegment: sqlite3_result_int(ctx, s.segment); break;
    case kSetpoint: sqlite3_result_double(ctx, s.setpoint_c); break;
    case kAir: sqlite3_result_double(ctx, s.air_temp_c); break;
    case kFixture:
      if (s.has_fixture_temp) sqlite3_result_double(ctx, s.fixture_temp_c);
      else sqlite3_result_null(ctx);
      break;
    case kDut:
      if (s.has_dut_temp) sqlite3_result_double(ctx, s.dut_temp_c);
      else sqlite3_result_null(ctx);
      break;
    case kPosition: sqlite3_result_double(ctx, s.position_deg); break;
    case kRawValue: sqlite3_result_double(ctx, s.raw_value); break;
    case kRawUnit: {
      const std::string& u = (*c->feed->units)[s.unit];
      sqlite3_result_text(ctx, u.data(), static_cast<int>(u.size()), SQLITE_STATIC);
      break;
    }
    default: return SQLITE_RANGE;
  }
  return SQLITE_OK;
}
int feed_rowid(sqlite3_vtab_cursor* cur, sqlite3_int64* rowid) {
  auto* c = reinterpret_cast<FeedCursor*>(cur);
  *rowid = static_cast<sqlite3_int64>(c->feed->chunk * SampleChunk::kCapacity + c->feed->row);
  return SQLITE_OK;
}

sqlite3_module make_module() {
  sqlite3_module m{};
  m.iVersion = 0;
  m.xCreate = nullptr;  // eponymous-only: usable as "FROM ats_sample_batch" without CREATE
  m.xConnect = feed_connect;
  m.xBestIndex = feed_best_index;
  m.xDisconnect = feed_disconnect;
  m.xOpen = feed_open;
  m.xClose = feed_close;
  m.xFilter = feed_filter;
  m.xNext = feed_next;
  m.xEof = feed_eof;
  m.xColumn = feed_column;
  m.xRowid = feed_rowid;
  return m;
}
const sqlite3_module kModule = make_module();

}  // namespace

Result<BatchInserter> BatchInserter::create(Database& db) {
  auto* feed = new BatchFeed();
  const int rc = sqlite3_create_module_v2(db.handle(), kModuleName, &kModule, feed,
                                          [](void* p) { delete static_cast<BatchFeed*>(p); });
  if (rc != SQLITE_OK) {  // the destructor above has already run
    return std::unexpected(sqlite_error(rc, db.path().string() + ": register " + kModuleName,
                                        sqlite3_errmsg(db.handle())));
  }
  auto samples = Statement::prepare(db, std::string("INSERT INTO samples(") + kColumns + ") SELECT " +
                                            kColumns + " FROM " + kModuleName);
  if (!samples) return std::unexpected(samples.error());
  auto chamber = Statement::prepare(
      db, "INSERT INTO chamber_log(run_id, time_s, setpoint_c, air_temp_c, product_temp_c) "
          "VALUES (?, ?, ?, ?, ?)");
  if (!chamber) return std::unexpected(chamber.error());
  // Foreign keys on run_devices make this fail with not_found for an unknown run or device.
  auto pair = Statement::prepare(
      db, "INSERT INTO run_devices(run_id, device_id) VALUES (?, ?) ON CONFLICT DO NOTHING");
  if (!pair) return std::unexpected(pair.error());
  return BatchInserter(db, feed, std::move(samples.value()), std::move(chamber.value()),
                       std::move(pair.value()));
}

Status BatchInserter::register_pairs(const ChunkList& chunks) {
  for (const auto& chunk : chunks) {
    for (std::size_t i = 0; i < chunk->size; ++i) {
      const QueuedSample& s = chunk->rows[i];
      const std::pair<RowId, RowId> key{s.run_id, s.device_id};
      // Devices of a fixture are read in turn, so the pair changes every row:
      // a scan of the last few pairs seen avoids a hash lookup per row.
      if (std::find(recent_pairs_.begin(), recent_pairs_.end(), key) != recent_pairs_.end()) continue;
      if (known_pairs_.contains(key)) {
        remember_recent(key);
        continue;
      }
      pair_.bind(1, s.run_id);
      pair_.bind(2, s.device_id);
      if (auto st = pair_.run(); !st) {
        return std::unexpected(Error{st.error().code, db_->path().string() + ": sample seq " + std::to_string(s.seq) +
                                                          " of run " + std::to_string(s.run_id) + ", device " +
                                                          std::to_string(s.device_id) + ": " + st.error().message});
      }
      known_pairs_.insert(key);
      remember_recent(key);
    }
  }
  return {};
}

Status BatchInserter::insert_samples(const ChunkList& chunks, const std::vector<std::string>& units) {
  feed_->chunks = &chunks;
  feed_->units = &units;
  sqlite3_stmt* st = samples_.handle();
  const int rc = sqlite3_step(st);
  sqlite3_reset(st);
  Status out;
  if (rc != SQLITE_DONE) {
    // The virtual table's position is the row SQLite was inserting when it failed.
    std::string where = "insert samples";
    if (feed_->chunk < chunks.size() && feed_->row < chunks[feed_->chunk]->size) {
      const QueuedSample& s = chunks[feed_->chunk]->rows[feed_->row];
      where += ": sample seq " + std::to_string(s.seq) + " of run " + std::to_string(s.run_id);
    }
    out = std::unexpected(sqlite_error(rc, db_->path().string() + ": " + where, sqlite3_errmsg(db_->handle())));
  }
  feed_->chunks = nullptr;  // the batch is the caller's again
  feed_->units = nullptr;
  return out;
}

Status BatchInserter::write(const ChunkList& chunks, const std::vector<std::string>& units,
                            std::span<const ChamberLogEntry> chamber) {
  bool any_sample = false;
  for (const auto& c : chunks) any_sample = any_sample || c->size > 0;
  if (!any_sample && chamber.empty()) return {};
  if (auto s = db_->exec("BEGIN IMMEDIATE"); !s) return s;
  Status s = register_pairs(chunks);
  if (s && any_sample) s = insert_samples(chunks, units);
  for (const ChamberLogEntry& e : chamber) {
    if (!s) break;
    chamber_.bind(1, e.run_id);
    chamber_.bind(2, e.time_s);
    chamber_.bind(3, e.setpoint_c);
    chamber_.bind(4, e.air_temp_c);
    chamber_.bind(5, e.product_temp_c);
    s = chamber_.run();
    if (!s) {
      s = std::unexpected(Error{s.error().code, db_->path().string() + ": chamber_log of run " +
                                                    std::to_string(e.run_id) + ": " + s.error().message});
    }
  }
  if (s) s = db_->exec("COMMIT");
  if (!s) {
    (void)db_->exec("ROLLBACK");
    // Pairs registered in the rolled-back transaction are gone again.
    known_pairs_.clear();
    recent_pairs_.fill({-1, -1});
  }
  return s;
}

}  // namespace ats::db::detail
