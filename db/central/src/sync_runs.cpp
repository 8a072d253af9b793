// sync_runs.cpp — phase 2 of a sync: finished runs with their devices, samples, chamber
// log, events and instruments, each run wholly inside one transaction (small runs share one).
#include "sync_context.hpp"

#include <chrono>

namespace ats::db::central::detail {
namespace {

struct LocalRun {
  std::int64_t id = 0;
  Row row;  // sync_table("runs") columns
  std::int64_t samples = 0, chamber_log = 0, events = 0, devices = 0;
  std::vector<std::int64_t> device_ids;
  std::string month;  // "YYYY-MM-01": the samples partition of the run
  const std::string& guid() const { return row[0].text; }
  std::int64_t rows() const { return 1 + samples + chamber_log + events + devices; }
};

constexpr const char* kCountColumns = "sample_count::text, chamber_log_count::text, event_count::text, device_count::text";

std::string finished_statuses(const SyncOptions& o) {
  return o.include_interrupted ? "('completed', 'aborted', 'interrupted')" : "('completed', 'aborted')";
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Status count_by_run(Context& cx, const std::string& table, std::map<std::int64_t, std::int64_t>& out) {
  return for_each_local(cx.local, "SELECT run_id, count(*) FROM " + table + " GROUP BY run_id", {},
                        [&](const db::Statement& st) -> Status {
                          out[st.column_int(0)] = st.column_int(1);
                          return {};
                        });
}

Result<std::vector<LocalRun>> read_runs(Context& cx) {
  const SyncTable& t = sync_table("runs");
  std::vector<LocalRun> runs;
  auto s = for_each_local(cx.local,
                          "SELECT id, " + column_list(t) + " FROM runs WHERE status IN " +
                              finished_statuses(cx.options) + " ORDER BY id",
                          {}, [&](const db::Statement& st) -> Status {
                            LocalRun r;
                            r.id = st.column_int(0);
                            r.row = read_row(st, t, 1);
                            runs.push_back(std::move(r));
                            return {};
                          });
  if (!s) return std::unexpected(s.error());
  auto unfinished = cx.local.query_int("SELECT count(*) FROM runs WHERE status NOT IN " + finished_statuses(cx.options));
  if (!unfinished) return std::unexpected(from_db_error(unfinished.error()));
  cx.report.runs_unfinished = static_cast<int>(unfinished.value());

  std::map<std::int64_t, std::int64_t> samples, log, events;
  std::map<std::int64_t, std::vector<std::int64_t>> devices;
  for (auto [table, out] : {std::pair{"samples", &samples}, {"chamber_log", &log}, {"events", &events}})
    if (auto c = count_by_run(cx, table, *out); !c) return std::unexpected(c.error());
  s = for_each_local(cx.local, "SELECT run_id, device_id FROM run_devices ORDER BY run_id, device_id", {},
                     [&](const db::Statement& st) -> Status {
                       devices[st.column_int(0)].push_back(st.column_int(1));
                       return {};
                     });
  if (!s) return std::unexpected(s.error());
  const std::size_t started = 7;  // index of started_at in sync_table("runs")
  for (auto& r : runs) {
    r.samples = samples[r.id];
    r.chamber_log = log[r.id];
    r.events = events[r.id];
    r.device_ids = devices[r.id];
    r.devices = static_cast<std::int64_t>(r.device_ids.size());
    const std::string ts = canonical_utc(r.row[started].text).value_or(r.row[started].text);
    r.month = ts.size() >= 7 ? ts.substr(0, 7) + "-01" : "";
  }
  return runs;
}

// The central runs among `runs` (by GUID), with the columns the comparison needs:
// 0 guid, 1 id, 2.. the carried columns, then the four counts.
struct CentralRuns {
  std::vector<Rows> chunks;
  std::map<std::string, std::pair<std::size_t, int>> at;  // guid → chunk, row
};

Result<CentralRuns> central_runs(Context& cx, const std::vector<LocalRun>& runs) {
  CentralRuns out;
  const std::string sql = "SELECT guid::text, id, " + central_select_list(sync_table("runs")) + ", " + kCountColumns +
                          " FROM runs WHERE guid = ANY($1::uuid[])";
  for (std::size_t from = 0; from < runs.size(); from += kKeysPerQuery) {
    std::vector<Param> guids;
    for (std::size_t i = from; i < std::min(runs.size(), from + kKeysPerQuery); ++i) guids.push_back(runs[i].guid());
    auto rows = cx.central.query(sql, {array_literal(guids)});
    if (!rows) return std::unexpected(rows.error());
    for (int r = 0; r < rows.value().size(); ++r) out.at[rows.value().text(r, 0)] = {out.chunks.size(), r};
    out.chunks.push_back(std::move(rows.value()));
  }
  return out;
}

/// "" when the central run equals the station's, else the first difference.
std::string run_difference(Context& cx, const LocalRun& r, const Rows& rows, int i) {
  const SyncTable& t = sync_table("runs");
  std::string d = first_difference(t, r.row, cx.maps, rows, i, 2);
  if (!d.empty()) return d;
  const int c = 2 + static_cast<int>(t.columns.size());
  const std::pair<const char*, std::int64_t> counts[] = {
      {"samples", r.samples}, {"chamber_log rows", r.chamber_log}, {"events", r.events}, {"devices", r.devices}};
  for (int k = 0; k < 4; ++k)
    if (rows.integer(i, c + k) != counts[k].second)
      return std::string(counts[k].first) + ": station " + std::to_string(counts[k].second) + ", central " +
             rows.text(i, c + k);
  return "";
}

/// Stream one table's rows of a run into the central store (COPY), with `extra`
/// (a constant first column, e.g. samples.run_month) when given.
Result<std::int64_t> copy_run_rows(Context& cx, const SyncTable& t, std::int64_t run_id, const std::string& order,
                                   const std::string& extra_col, const std::string& extra_value) {
  auto st = db::Statement::prepare(cx.local, "SELECT " + column_list(t) + " FROM " + std::string(t.name) +
                                                 " WHERE run_id = ? ORDER BY " + order);
  if (!st) return std::unexpected(Error{ErrorCode::local_store, cx.local.path().string() + ": " + st.error().message, {}});
  st.value().bind(1, run_id);
  std::optional<Error> failed;
  const std::string cols = (extra_col.empty() ? "" : extra_col + ", ") + column_list(t);
  auto n = cx.central.copy_in(
      "COPY " + std::string(t.name) + " (" + cols + ") FROM STDIN", [&](std::string& buf) {
        for (int k = 0; k < 2000; ++k) {
          if (!st.value().step_row()) {
            if (!st.value().status()) failed = Error{ErrorCode::local_store, st.value().status().error().message, {}};
            return false;
          }
          if (!extra_col.empty()) {
            copy_text_field(buf, extra_value);
            buf += '\t';
          }
          for (std::size_t i = 0; i < t.columns.size(); ++i) {
            if (i) buf += '\t';
            auto s = append_copy_field(buf, t.columns[i], read_value(st.value(), static_cast<int>(i), t.columns[i]), cx.maps);
            if (!s) {
              failed = s.error();
              return false;
            }
          }
          buf += '\n';
        }
        return true;
      });
  if (failed) return std::unexpected(*failed);
  return n;
}

/// The baseline: the same samples as plain multi-row INSERT statements.
Result<std::int64_t> insert_run_samples(Context& cx, std::int64_t run_id, const std::string& month) {
  const SyncTable& t = sync_table("samples");
  auto st = db::Statement::prepare(cx.local, "SELECT " + column_list(t) + " FROM samples WHERE run_id = ? ORDER BY seq");
  if (!st) return std::unexpected(Error{ErrorCode::local_store, st.error().message, {}});
  st.value().bind(1, run_id);
  const std::size_t width = t.columns.size() + 1;
  const std::string head = "INSERT INTO samples (run_month, " + column_list(t) + ") VALUES ";
  std::int64_t total = 0;
  bool more = true;
  while (more) {
    std::vector<Param> params;
    std::string sql = head;
    int rows = 0;
    while (rows < cx.options.insert_rows_per_statement && (more = st.value().step_row())) {
      sql += rows ? ",(" : "(";
      for (std::size_t i = 0; i < width; ++i) sql += (i ? ",$" : "$") + std::to_string(params.size() + i + 1);
      sql += ")";
      params.push_back(month);
      for (std::size_t i = 0; i < t.columns.size(); ++i) {
        auto v = central_text(t.columns[i], read_value(st.value(), static_cast<int>(i), t.columns[i]), cx.maps);
        if (!v) return std::unexpected(v.error());
        params.push_back(std::move(*v));
      }
      ++rows;
    }
    if (!st.value().status()) return std::unexpected(Error{ErrorCode::local_store, st.value().status().error().message, {}});
    if (rows == 0) break;
    auto r = cx.central.query(sql, params);
    if (!r) return std::unexpected(r.error());
    total += r.value().affected();
  }
  return total;
}

struct Written {
  std::int64_t central_id = 0, rows = 0, samples = 0;
};

/// The run rows of a batch in one statement, then their devices in one statement; the
/// station → central run ids are mapped for the children (undone on rollback).
Result<std::vector<Written>> write_run_rows(Context& cx, const std::vector<const LocalRun*>& runs) {
  std::vector<Row> rows;
  ExtraColumn samples{"sample_count", "bigint", {}}, log{"chamber_log_count", "bigint", {}},
      events{"event_count", "bigint", {}}, devices{"device_count", "bigint", {}};
  for (const LocalRun* r : runs) {
    rows.push_back(r->row);
    samples.values.push_back(std::to_string(r->samples));
    log.values.push_back(std::to_string(r->chamber_log));
    events.values.push_back(std::to_string(r->events));
    devices.values.push_back(std::to_string(r->devices));
  }
  auto ins = insert_rows(cx, sync_table("runs"), rows, {samples, log, events, devices}, "RETURNING guid::text, id");
  if (!ins) return std::unexpected(ins.error());
  std::map<std::string, std::int64_t> ids;
  for (int i = 0; i < ins.value().size(); ++i) ids[ins.value().text(i, 0)] = ins.value().integer(i, 1);
  std::vector<Written> out;
  for (const LocalRun* r : runs) {
    Written w;
    w.central_id = ids.at(r->guid());
    w.rows = 1 + r->devices;
    cx.maps.set("runs", r->id, w.central_id);
    out.push_back(w);
  }
  const SyncTable& rd = sync_table("run_devices");
  std::vector<Row> devs;
  for (const LocalRun* r : runs) {
    if (r->devices == 0) continue;
    auto s = for_each_local(cx.local, "SELECT " + column_list(rd) + " FROM run_devices WHERE run_id = ? ORDER BY device_id",
                            [&](db::Statement& st) { st.bind(1, r->id); },
                            [&](const db::Statement& st) -> Status {
                              devs.push_back(read_row(st, rd));
                              return {};
                            });
    if (!s) return std::unexpected(s.error());
  }
  if (!devs.empty())
    if (auto d = insert_rows(cx, rd, devs); !d) return std::unexpected(d.error());
  return out;
}

/// A run's samples, chamber log and events inside the open transaction.
Status write_run_children(Context& cx, const LocalRun& r, Written& w) {
  if (r.samples > 0) {
    const double t0 = now_s();
    auto n = cx.options.loader == SampleLoader::copy
                 ? copy_run_rows(cx, sync_table("samples"), r.id, "seq", "run_month", r.month)
                 : insert_run_samples(cx, r.id, r.month);
    if (!n) return std::unexpected(n.error());
    cx.report.sample_seconds += now_s() - t0;
    if (n.value() != r.samples)
      return std::unexpected(Error{ErrorCode::internal,
                                   "run " + r.guid() + ": " + std::to_string(n.value()) + " samples stored of " +
                                       std::to_string(r.samples),
                                   {}});
    w.samples = n.value();
    w.rows += n.value();
  }
  if (r.chamber_log > 0) {
    auto n = copy_run_rows(cx, sync_table("chamber_log"), r.id, "time_s", "", "");
    if (!n) return std::unexpected(n.error());
    w.rows += n.value();
  }
  if (r.events > 0) {
    auto n = copy_run_rows(cx, sync_table("events"), r.id, "id", "", "");
    if (!n) return std::unexpected(n.error());
    w.rows += n.value();
  }
  // The run's instruments (station schema v6): few rows, always with the run.
  auto n = copy_run_rows(cx, sync_table("run_instruments"), r.id, "id", "", "");
  if (!n) return std::unexpected(n.error());
  w.rows += n.value();
  return {};
}

class RunWriter {
 public:
  explicit RunWriter(Context& cx) : cx_(cx) {}

  /// Write `runs` in one transaction; on a failure that does not stop the sync, write
  /// them one per transaction so only the failing run is refused.
  Status flush(const std::vector<const LocalRun*>& runs) {
    if (runs.empty()) return {};
    for (const LocalRun* r : runs) {
      if (r->samples == 0 || months_.contains(r->month)) continue;
      auto p = cx_.central.query("SELECT ats_samples_partition($1::date)", {r->month});
      if (!p) return std::unexpected(p.error());
      months_.insert(r->month);
    }
    return write_batch_or_each(
        cx_, runs, [&](const std::vector<const LocalRun*>& b) { return write(b); },
        [&](const LocalRun& r) { cx_.maps.erase("runs", r.id); },
        [&](const LocalRun& r, const Error& e) {
          cx_.report.runs_refused++;
          cx_.refuse("run", r.guid(), e.message);
        });
  }

  std::string station_of(const LocalRun& r) const {
    const Value& v = r.row[1];
    if (v.null) return "";
    auto it = cx_.station_names.find(v.integer);
    return it == cx_.station_names.end() ? "" : it->second;
  }

 private:
  /// Begin, write `runs` with their children, commit and count them; the first failure.
  Status write(const std::vector<const LocalRun*>& runs) {
    if (auto s = cx_.central.begin(); !s) return s;
    auto written = write_run_rows(cx_, runs);
    if (!written) return std::unexpected(written.error());
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (auto s = write_run_children(cx_, *runs[i], written.value()[i]); !s) return s;
    if (auto s = cx_.central.commit(); !s) return s;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const LocalRun* r = runs[i];
      const Written& w = written.value()[i];
      cx_.central_runs.insert(r->id);
      cx_.report.runs_new++;
      cx_.report.rows += w.rows;
      cx_.report.sample_rows += w.samples;
      if (cx_.options.on_run)
        cx_.options.on_run(RunSynced{r->guid(), station_of(*r), w.central_id, w.samples, false});
    }
    return {};
  }

  Context& cx_;
  std::set<std::string> months_;
};

}  // namespace

Status sync_runs(Context& cx) {
  auto runs = read_runs(cx);
  if (!runs) return std::unexpected(runs.error());
  auto present = central_runs(cx, runs.value());
  if (!present) return std::unexpected(present.error());

  RunWriter writer(cx);
  std::vector<const LocalRun*> batch;
  std::int64_t batch_rows = 0;
  for (const LocalRun& r : runs.value()) {
    const std::string station = writer.station_of(r);
    // Already central: the same run, or a conflict (refused, nothing overwritten).
    if (auto it = present.value().at.find(r.guid()); it != present.value().at.end()) {
      const Rows& rows = present.value().chunks[it->second.first];
      const int i = it->second.second;
      const std::string diff = run_difference(cx, r, rows, i);
      if (diff.empty()) {
        cx.maps.set("runs", r.id, rows.integer(i, 1));
        cx.central_runs.insert(r.id);
        cx.report.runs_present++;
      } else {
        cx.report.runs_refused++;
        cx.refuse("run", r.guid(), "the central store has this GUID with other content: " + diff +
                                       "; refused, nothing overwritten");
      }
      continue;
    }
    // Who may write it.
    std::optional<std::int64_t> st_id = r.row[1].null ? std::nullopt : cx.maps.find("stations", r.row[1].integer);
    std::string why;
    if (!r.row[1].null && !st_id)
      why = "station '" + station + "' is not in the central store (a station login cannot add stations: " +
            "`ats central grant LOGIN --station " + station + "`)";
    else if (cx.station_login && st_id != cx.login_station)
      why = "a run of station '" + (station.empty() ? "(none)" : station) + "': login " + cx.central.user() +
            " writes for station '" + cx.report.login_station + "' only";
    for (std::int64_t d : r.device_ids)
      if (why.empty() && cx.refused_devices.contains(d)) why = "one of its devices is refused (see the device refusal)";
    if (!why.empty()) {
      cx.report.runs_refused++;
      cx.refuse("run", r.guid(), why);
      continue;
    }
    batch.push_back(&r);
    batch_rows += r.rows();
    if (batch_rows >= cx.options.rows_per_transaction) {
      if (auto s = writer.flush(batch); !s) return s;
      batch.clear();
      batch_rows = 0;
    }
  }
  return writer.flush(batch);
}

}  // namespace ats::db::central::detail
