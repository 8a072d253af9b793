// csv_store.cpp — the write pass of an import: one transaction, all or nothing.
//
// Order inside BEGIN IMMEDIATE … COMMIT:
//   1. refuse a duplicate (an imported run whose snapshot carries the same content hash);
//   2. upsert station (via create_run), lot and devices; create the run;
//   3. mark it source 'import', source_file, completed, ended_at = started_at + last time_s;
//   4. run_devices (with load_ohm), one info event;
//   5. samples, re-reading the already checked text with the same CsvReader.
// Any failure: ROLLBACK, so the store is exactly as before.
#include "ats/db/csv_import.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/input/file.hpp"

#include "csv_devices.hpp"
#include "csv_parse.hpp"
#include "csv_snapshot.hpp"

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include <algorithm>

namespace ats::db {
namespace {

using detail::CsvIssueSink;
using detail::CsvReader;
using detail::CsvRow;

constexpr int kColumns = 16;
/// Rows per multi-row INSERT (64 x 16 = 1024 parameters, capped by the connection's limit).
constexpr int kRowsPerStatement = 64;

std::string insert_sql(int rows) {
  std::string sql =
      "INSERT INTO samples(run_id, seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, "
      "fixture_temp_c, dut_temp_c, position_deg, raw_value, raw_unit, input_g, pendulous_g, output_axis_g) "
      "VALUES ";
  for (int r = 0; r < rows; ++r) sql += r ? ",(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)" : "(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";
  return sql;
}

inline void bind_opt(sqlite3_stmt* st, int i, const std::optional<double>& v) {
  if (v) sqlite3_bind_double(st, i, *v);
  else sqlite3_bind_null(st, i);
}

// samples row from one CSV row (mapping in csv_import.hpp; the reader has placed the
// temperatures): absent pendulous_g and output_axis_g are stored as 0, absent
// temperatures / position as NULL.
inline void bind_row(sqlite3_stmt* st, int base, RowId run_id, std::int64_t seq, RowId device_id,
                     const CsvRow& r, std::string_view unit) {
  sqlite3_bind_int64(st, base + 1, run_id);
  sqlite3_bind_int64(st, base + 2, seq);
  sqlite3_bind_int64(st, base + 3, device_id);
  sqlite3_bind_double(st, base + 4, r.time_s);
  sqlite3_bind_int64(st, base + 5, r.cycle);
  sqlite3_bind_int64(st, base + 6, r.segment);
  bind_opt(st, base + 7, r.setpoint_c);
  bind_opt(st, base + 8, r.air_temp_c);
  bind_opt(st, base + 9, r.case_temp_c);
  bind_opt(st, base + 10, r.temp_c);
  bind_opt(st, base + 11, r.position_deg);
  sqlite3_bind_double(st, base + 12, r.output);
  sqlite3_bind_text(st, base + 13, unit.data(), static_cast<int>(unit.size()), SQLITE_STATIC);
  sqlite3_bind_double(st, base + 14, r.input_g);
  sqlite3_bind_double(st, base + 15, r.pendulous_g.value_or(0.0));
  sqlite3_bind_double(st, base + 16, r.output_axis_g.value_or(0.0));
}

Error prefixed(const Database& db, std::string_view what, const Error& e) {
  return Error{e.code, db.path().string() + ": import: " + std::string(what) + ": " + e.message};
}

/// Step 5: all samples. `row` strings point into `text`/reader scratch, valid
/// until the next next_row(); the multi-row statement therefore binds device
/// ids and numbers only (the unit text is the check's, stable).
Status insert_samples(Database& db, std::string_view text, const CsvCheck& check, RowId run_id,
                      const std::vector<RowId>& device_ids) {
  sqlite3* h = db.handle();
  const int limit = sqlite3_limit(h, SQLITE_LIMIT_VARIABLE_NUMBER, -1);
  const int per_stmt = std::max(1, std::min(kRowsPerStatement, limit / kColumns));
  auto many = Statement::prepare(db, insert_sql(per_stmt));
  if (!many) return std::unexpected(many.error());
  auto one = Statement::prepare(db, insert_sql(1));
  if (!one) return std::unexpected(one.error());

  CsvIssueSink issues(1);
  CsvReader reader(text);
  if (!reader.read_preamble(issues)) return std::unexpected(Error{ErrorCode::internal, "re-reading the checked header failed"});
  detail::CsvDeviceIndex index;
  std::vector<CsvRow> batch(static_cast<std::size_t>(per_stmt));
  std::vector<RowId> batch_dev(static_cast<std::size_t>(per_stmt));
  std::int64_t seq = 0;
  int filled = 0;
  const std::string_view unit = check.output_unit;
  auto fail = [&](std::int64_t first_seq) {
    return std::unexpected(sqlite_error(sqlite3_errcode(h), "insert samples from seq " + std::to_string(first_seq),
                                        sqlite3_errmsg(h)));
  };
  auto flush_many = [&]() -> Status {
    sqlite3_stmt* st = many.value().handle();
    for (int r = 0; r < per_stmt; ++r) {
      bind_row(st, r * kColumns, run_id, seq - per_stmt + r, batch_dev[static_cast<std::size_t>(r)],
               batch[static_cast<std::size_t>(r)], unit);
    }
    const int rc = sqlite3_step(st);
    sqlite3_reset(st);
    if (rc != SQLITE_DONE) return fail(seq - per_stmt);
    return {};
  };
  CsvRow row;
  while (true) {
    const auto next = reader.next_row(row, issues);
    if (next == CsvReader::Next::end) break;
    if (next == CsvReader::Next::bad_row) {
      return std::unexpected(Error{ErrorCode::internal, "line " + std::to_string(row.line) + " decoded differently on re-read"});
    }
    const std::size_t d = index.find_or_add(row.device);
    if (d >= device_ids.size()) return std::unexpected(Error{ErrorCode::internal, "device set changed on re-read"});
    // The device text may live in the reader's scratch: only the id is kept.
    batch[static_cast<std::size_t>(filled)] = row;
    batch[static_cast<std::size_t>(filled)].device = {};
    batch_dev[static_cast<std::size_t>(filled)] = device_ids[d];
    ++filled;
    ++seq;
    if (filled == per_stmt) {
      if (auto s = flush_many(); !s) return s;
      filled = 0;
    }
  }
  sqlite3_stmt* st1 = one.value().handle();
  for (int r = 0; r < filled; ++r) {
    const std::int64_t s = seq - filled + r;
    bind_row(st1, 0, run_id, s, batch_dev[static_cast<std::size_t>(r)], batch[static_cast<std::size_t>(r)], unit);
    const int rc = sqlite3_step(st1);
    sqlite3_reset(st1);
    if (rc != SQLITE_DONE) return fail(s);
  }
  sqlite3_clear_bindings(many.value().handle());
  sqlite3_clear_bindings(st1);
  if (seq != check.rows) return std::unexpected(Error{ErrorCode::internal, "row count changed on re-read"});
  return {};
}

/// Steps 1–5 inside the caller's open transaction.
Status write_import(Database& db, std::string_view text, const std::string& file, CsvImportResult& out) {
  const CsvCheck& check = out.check;
  // 1. duplicate
  auto dup = Statement::prepare(
      db, "SELECT id, guid FROM runs WHERE source = 'import' AND instr(plan_toml, ?) > 0 ORDER BY id LIMIT 1");
  if (!dup) return std::unexpected(dup.error());
  dup.value().bind(1, detail::content_hash_line(check.content_hash));
  if (dup.value().step_row()) {
    out.existing = RunRef{dup.value().column_int(0), dup.value().column_text(1)};
    out.failure = CsvImportFailure::duplicate;
    out.check.issue_count = 1;
    out.check.issues = {{0, "", "already imported as run " + std::to_string(out.existing->id) + " (guid " +
                                    out.existing->guid + "): same content (FNV-1a 64 " + check.content_hash +
                                    "); nothing written"}};
    return {};
  }
  if (!dup.value().status()) return dup.value().status();

  // 2. devices and run
  std::vector<RowId> device_ids;
  for (const auto& d : check.devices) {
    auto id = upsert_device(db, DeviceInfo{d.serial, check.model, check.lot});
    if (!id) return std::unexpected(prefixed(db, "device " + d.serial, id.error()));
    device_ids.push_back(id.value());
  }
  const std::string now = utc_now_iso8601();
  const bool started_given = !check.started_at_utc.empty();
  const std::string started = started_given ? check.started_at_utc : now;
  NewRun nr;
  nr.station = check.station;
  nr.operator_name = check.operator_name;
  nr.plan_toml = detail::import_snapshot_toml(check, file, text.size(), now, started_given);
  nr.started_at_utc = started;
  nr.notes = check.notes;
  auto run = create_run(db, nr);
  if (!run) return std::unexpected(prefixed(db, "create run", run.error()));
  out.run = run.value();

  // 3. provenance and status
  const double start_epoch = *detail::parse_utc_iso8601(started);
  auto upd = Statement::prepare(
      db, "UPDATE runs SET source = 'import', source_file = ?, status = 'completed', ended_at = ? WHERE id = ?");
  if (!upd) return std::unexpected(upd.error());
  upd.value().bind(1, file);
  upd.value().bind(2, detail::format_utc_iso8601(start_epoch + check.last_time_s));
  upd.value().bind(3, out.run.id);
  if (auto s = upd.value().run(); !s) return std::unexpected(prefixed(db, "mark run imported", s.error()));

  // 4. run devices and the event
  for (std::size_t i = 0; i < device_ids.size(); ++i) {
    RunDevice rd;
    rd.run_id = out.run.id;
    rd.device_id = device_ids[i];
    rd.load_ohm = check.devices[i].load_ohm;
    if (auto s = add_run_device(db, rd); !s) return std::unexpected(prefixed(db, "run_devices", s.error()));
  }
  NewEvent ev;
  ev.run_id = out.run.id;
  ev.kind = EventKind::info;
  ev.message = "imported from " + file + ": " + std::to_string(check.rows) + " samples of " +
               std::to_string(check.devices.size()) + " devices";
  ev.detail_json = nlohmann::json{{"source_file", file},
                                  {"content_fnv1a64", check.content_hash},
                                  {"rows", check.rows},
                                  {"output_unit", check.output_unit}}
                       .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto e = add_event(db, ev); !e) return std::unexpected(prefixed(db, "event", e.error()));

  // 5. samples
  if (auto s = insert_samples(db, text, check, out.run.id, device_ids); !s) return std::unexpected(prefixed(db, "samples", s.error()));
  return {};
}

}  // namespace

CsvImportResult import_csv_text(Database& db, std::string_view text, const std::string& file,
                                const CsvImportOptions& options) {
  CsvImportResult out;
  out.check = check_csv(text, options);
  if (!out.check.ok()) {
    out.failure = CsvImportFailure::bad_input;
    return out;
  }
  if (auto s = db.begin(); !s) {
    out.failure = CsvImportFailure::store;
    out.store_error = s.error();
    return out;
  }
  Status s = write_import(db, text, file, out);
  if (s && out.failure == CsvImportFailure::none) s = db.commit();
  if (!s || out.failure != CsvImportFailure::none) {
    (void)db.rollback();
    if (!s) {
      out.failure = CsvImportFailure::store;
      out.store_error = s.error();
    }
    out.run = {};
  }
  return out;
}

CsvImportResult import_csv(Database& db, const std::filesystem::path& file, const CsvImportOptions& options) {
  static_assert(kCsvMaxFileBytes == input::kMaxDataFileBytes);
  auto text = input::read_regular_file(file, kCsvMaxFileBytes);
  if (!text) {
    CsvImportResult out;
    out.failure = CsvImportFailure::unreadable;
    out.check.issue_count = 1;
    out.check.issues = {{0, "", text.error().message}};
    return out;
  }
  return import_csv_text(db, *text, file.string(), options);
}

}  // namespace ats::db
