// sync_derived.cpp — phases 3–5 of a sync: what was made from the runs. Fits (with the
// runs they used), each central run's parameters, exported coefficient sets.
#include "sync_context.hpp"

namespace ats::db::central::detail {
namespace {

constexpr std::size_t kFitsPerTransaction = 200;  // fits are few and small: batch the commits

Status begin(Context& cx) { return cx.central.begin(); }

std::string mapped_text(Context& cx, std::string_view table, const Value& v) {
  if (v.null) return "";
  auto m = cx.maps.find(table, v.integer);
  return m ? std::to_string(*m) : "?";
}

Result<std::map<std::int64_t, std::string>> local_names(Context& cx, const std::string& sql) {
  std::map<std::int64_t, std::string> out;
  auto s = for_each_local(cx.local, sql, {}, [&](const db::Statement& st) -> Status {
    out[st.column_int(0)] = st.column_text(1);
    return {};
  });
  if (!s) return std::unexpected(s.error());
  return out;
}

/// Central rows of `sql` ($1 = a bigint[] of ids), the ids sent in chunks.
Result<std::vector<Rows>> central_by_ids(Context& cx, const std::string& sql, const std::vector<std::int64_t>& ids) {
  std::vector<Rows> out;
  for (std::size_t from = 0; from < ids.size() || (from == 0 && ids.empty()); from += kKeysPerQuery) {
    std::vector<Param> chunk;
    for (std::size_t i = from; i < std::min(ids.size(), from + kKeysPerQuery); ++i) chunk.push_back(std::to_string(ids[i]));
    auto rows = cx.central.query(sql, {array_literal(chunk)});
    if (!rows) return std::unexpected(rows.error());
    out.push_back(std::move(rows.value()));
    if (ids.empty()) break;
  }
  return out;
}

struct LocalFit {
  std::int64_t id = 0;
  std::string serial;
  Row row;
  std::vector<std::int64_t> runs;
};

}  // namespace

// ---- fits ------------------------------------------------------------------------------

Status sync_fits(Context& cx) {
  const SyncTable& t = sync_table("fits");
  std::vector<LocalFit> fits;
  auto s = for_each_local(cx.local,
                          "SELECT f.id, coalesce(d.serial, ''), " + column_list(t, "f.") +
                              " FROM fits f LEFT JOIN devices d ON d.id = f.device_id ORDER BY f.id",
                          {}, [&](const db::Statement& st) -> Status {
                            fits.push_back({st.column_int(0), st.column_text(1), read_row(st, t, 2), {}});
                            return {};
                          });
  if (!s) return s;
  if (fits.empty()) return {};
  std::map<std::int64_t, std::vector<std::int64_t>> runs_of;
  s = for_each_local(cx.local, "SELECT fit_id, run_id FROM fit_runs ORDER BY fit_id, run_id", {},
                     [&](const db::Statement& st) -> Status {
                       runs_of[st.column_int(0)].push_back(st.column_int(1));
                       return {};
                     });
  if (!s) return s;
  std::vector<std::int64_t> devices;
  for (auto& f : fits) {
    f.runs = runs_of[f.id];
    if (!f.row[0].null)
      if (auto d = cx.maps.find("devices", f.row[0].integer)) devices.push_back(*d);
  }
  // Central fits of these devices, keyed "device|created_at|model"; their runs.
  auto central = central_by_ids(cx, "SELECT id, " + central_select_list(t) +
                                        " FROM fits WHERE device_id = ANY($1::bigint[]) OR device_id IS NULL",
                                devices);
  if (!central) return std::unexpected(central.error());
  std::map<std::string, std::pair<const Rows*, int>> by_key;
  std::vector<std::int64_t> central_fit_ids;
  for (const Rows& rows : central.value())
    for (int r = 0; r < rows.size(); ++r) {
      by_key[rows.text(r, 1) + "|" + rows.text(r, 4) + "|" + rows.text(r, 2)] = {&rows, r};
      central_fit_ids.push_back(rows.integer(r, 0));
    }
  auto links = central_by_ids(cx, "SELECT fit_id, run_id FROM fit_runs WHERE fit_id = ANY($1::bigint[])", central_fit_ids);
  if (!links) return std::unexpected(links.error());
  std::map<std::int64_t, std::set<std::int64_t>> central_runs_of;
  for (const Rows& rows : links.value())
    for (int r = 0; r < rows.size(); ++r) central_runs_of[rows.integer(r, 0)].insert(rows.integer(r, 1));

  std::vector<const LocalFit*> batch;
  auto write = [&](const std::vector<const LocalFit*>& b) -> Status {
    if (auto st = begin(cx); !st) return st;
    for (const LocalFit* f : b) {
      auto id = insert_rows(cx, t, {f->row}, {}, "RETURNING id");
      if (!id) return std::unexpected(id.error());
      cx.maps.set("fits", f->id, id.value().integer(0, 0));
      std::vector<Row> rows;
      for (std::int64_t run : f->runs) {
        Value a, b2;
        a.null = b2.null = false;
        a.integer = f->id;
        b2.integer = run;
        rows.push_back({a, b2});
      }
      if (!rows.empty())
        if (auto l = insert_rows(cx, sync_table("fit_runs"), rows); !l) return std::unexpected(l.error());
    }
    if (auto st = cx.central.commit(); !st) return st;
    for (const LocalFit* f : b) {
      cx.report.fits_new++;
      cx.report.rows += 1 + static_cast<std::int64_t>(f->runs.size());
    }
    return {};
  };
  auto flush = [&](const std::vector<const LocalFit*>& b) {
    return write_batch_or_each(
        cx, b, write, [&](const LocalFit& f) { cx.maps.erase("fits", f.id); },
        [&](const LocalFit& f, const Error& e) {
          cx.refuse("fit", "fit " + std::to_string(f.id) + " of " + f.serial, e.message);
        });
  };

  for (const LocalFit& f : fits) {
    const std::string name = "fit " + std::to_string(f.id) + " of " + (f.serial.empty() ? "(no device)" : f.serial);
    if (!f.row[0].null && cx.refused_devices.contains(f.row[0].integer)) {
      cx.refuse("fit", name, "its device is refused (see the device refusal)");
      continue;
    }
    bool runs_central = true;
    std::set<std::int64_t> mine;
    for (std::int64_t run : f.runs) {
      auto m = cx.maps.find("runs", run);
      runs_central = runs_central && m.has_value();
      if (m) mine.insert(*m);
    }
    const std::string key = mapped_text(cx, "devices", f.row[0]) + "|" +
                            canonical_utc(f.row[3].text).value_or(f.row[3].text) + "|" + f.row[1].text;
    if (auto it = by_key.find(key); it != by_key.end()) {
      const auto& [rows, r] = it->second;
      std::string diff = first_difference(t, f.row, cx.maps, *rows, r, 1);
      if (diff.empty() && runs_central && mine != central_runs_of[rows->integer(r, 0)])
        diff = "the runs it was made from differ";
      if (diff.empty() && !runs_central) diff = "";  // its runs are not all central yet: compare when they are
      if (diff.empty()) {
        cx.maps.set("fits", f.id, rows->integer(r, 0));
        cx.report.fits_present++;
      } else {
        cx.refuse("fit", name, "the central store has this fit (device, created_at, model) with other content: " +
                                   diff + "; refused, nothing overwritten");
      }
      continue;
    }
    if (!runs_central) {
      cx.report.fits_waiting++;  // synced once its runs are (they are unfinished or refused)
      continue;
    }
    batch.push_back(&f);
    if (batch.size() >= kFitsPerTransaction) {
      if (auto st = flush(batch); !st) return st;
      batch.clear();
    }
  }
  return flush(batch);
}

// ---- run parameters ------------------------------------------------------------------

Status sync_parameters(Context& cx) {
  const SyncTable& t = sync_table("run_parameters");
  // station run → station device → rows
  std::map<std::int64_t, std::map<std::int64_t, std::vector<Row>>> local;
  auto s = for_each_local(cx.local, "SELECT " + column_list(t) + " FROM run_parameters ORDER BY run_id, device_id, name",
                          {}, [&](const db::Statement& st) -> Status {
                            Row r = read_row(st, t);
                            if (cx.central_runs.contains(r[0].integer)) local[r[0].integer][r[1].integer].push_back(std::move(r));
                            return {};
                          });
  if (!s) return s;
  if (local.empty()) return {};
  auto guids = local_names(cx, "SELECT id, guid FROM runs");
  if (!guids) return std::unexpected(guids.error());
  auto serials = local_names(cx, "SELECT id, serial FROM devices");
  if (!serials) return std::unexpected(serials.error());

  std::vector<std::int64_t> run_ids;
  for (const auto& [run, devs] : local) run_ids.push_back(*cx.maps.find("runs", run));
  auto central = central_by_ids(cx, "SELECT " + central_select_list(t) + " FROM run_parameters WHERE run_id = ANY($1::bigint[])",
                                run_ids);
  if (!central) return std::unexpected(central.error());
  // "run|device" → name → (rows, row)
  std::map<std::string, std::map<std::string, std::pair<const Rows*, int>>> have;
  for (const Rows& rows : central.value())
    for (int r = 0; r < rows.size(); ++r) have[rows.text(r, 0) + "|" + rows.text(r, 1)][rows.text(r, 2)] = {&rows, r};

  std::vector<Row> inserts;
  std::vector<std::pair<std::string, std::string>> replace;  // central run, device
  std::set<std::int64_t> new_runs, replaced_runs;
  auto write = [&]() -> Status {
    if (inserts.empty()) return {};
    auto failed = [&](const Error& e) -> Status {
      return roll_back_and_refuse(cx, e, "parameters", std::to_string(new_runs.size() + replaced_runs.size()) + " run(s)");
    };
    if (auto st = begin(cx); !st) return failed(st.error());
    if (!replace.empty()) {
      std::vector<Param> runs, devs;
      for (const auto& [r, d] : replace) {
        runs.push_back(r);
        devs.push_back(d);
      }
      auto del = cx.central.query("DELETE FROM run_parameters WHERE (run_id, device_id) IN "
                                  "(SELECT * FROM unnest($1::bigint[], $2::bigint[]))",
                                  {array_literal(runs), array_literal(devs)});
      if (!del) return failed(del.error());
    }
    auto ins = insert_rows(cx, t, inserts);
    if (!ins) return failed(ins.error());
    if (auto st = cx.central.commit(); !st) return failed(st.error());
    cx.report.rows += ins.value().affected();
    cx.report.parameter_runs_new += static_cast<int>(new_runs.size());
    cx.report.parameter_runs_replaced += static_cast<int>(replaced_runs.size());
    inserts.clear();
    replace.clear();
    new_runs.clear();
    replaced_runs.clear();
    return {};
  };

  for (const auto& [run, devs] : local) {
    std::vector<Row> run_rows;
    std::vector<std::pair<std::string, std::string>> run_replace;
    bool waiting = false, replaced = false;
    for (const auto& [dev, rows] : devs) {
      const std::string crun = mapped_text(cx, "runs", rows.front()[0]), cdev = mapped_text(cx, "devices", rows.front()[1]);
      std::set<std::string> local_fits, central_fits;
      for (const Row& r : rows) {
        if (!r[6].null && !cx.maps.find("fits", r[6].integer)) waiting = true;
        local_fits.insert(mapped_text(cx, "fits", r[6]));
      }
      if (waiting || cdev == "?") break;
      auto it = have.find(crun + "|" + cdev);
      if (it == have.end()) {
        run_rows.insert(run_rows.end(), rows.begin(), rows.end());
        continue;
      }
      std::string diff = rows.size() == it->second.size() ? "" : "parameter count: station " + std::to_string(rows.size()) +
                                                                      ", central " + std::to_string(it->second.size());
      for (const auto& [name, at] : it->second) central_fits.insert(at.first->text(at.second, 6));
      for (const Row& r : rows) {
        if (!diff.empty()) break;
        auto c = it->second.find(r[2].text);
        diff = c == it->second.end() ? "parameter " + r[2].text + " missing centrally"
                                     : first_difference(t, r, cx.maps, *c->second.first, c->second.second);
        if (!diff.empty() && c != it->second.end()) diff = r[2].text + ": " + diff;
      }
      if (diff.empty()) continue;
      if (local_fits != central_fits) {  // refitted at the station: its new parameters replace the old set
        run_replace.emplace_back(crun, cdev);
        run_rows.insert(run_rows.end(), rows.begin(), rows.end());
        replaced = true;
        continue;
      }
      cx.refuse("parameters", "run " + (*guids)[run] + ", device " + (*serials)[dev],
                "the same fit's values differ: " + diff + "; refused, nothing overwritten");
    }
    if (waiting || run_rows.empty()) continue;  // a refused device's group is left out, the others go
    (replaced ? replaced_runs : new_runs).insert(run);
    inserts.insert(inserts.end(), run_rows.begin(), run_rows.end());
    replace.insert(replace.end(), run_replace.begin(), run_replace.end());
    if (static_cast<std::int64_t>(inserts.size()) >= cx.options.rows_per_transaction)
      if (auto st = write(); !st) return st;
  }
  return write();
}

// ---- exported coefficient sets --------------------------------------------------------

Status sync_exports(Context& cx) {
  const SyncTable& t = sync_table("coefficient_sets");
  struct LocalSet {
    std::int64_t id;
    Row row;
  };
  std::vector<LocalSet> sets;
  auto s = for_each_local(cx.local, "SELECT id, " + column_list(t) + " FROM coefficient_sets ORDER BY id", {},
                          [&](const db::Statement& st) -> Status {
                            sets.push_back({st.column_int(0), read_row(st, t, 1)});
                            return {};
                          });
  if (!s) return s;
  if (sets.empty()) return {};
  // The station of each fit's first run: where its exports were made.
  std::map<std::int64_t, std::int64_t> station_of_fit;
  s = for_each_local(cx.local,
                     "SELECT fr.fit_id, r.station_id FROM fit_runs fr JOIN runs r ON r.id = fr.run_id "
                     "WHERE r.station_id IS NOT NULL ORDER BY fr.fit_id DESC, r.id DESC",
                     {}, [&](const db::Statement& st) -> Status {
                       station_of_fit[st.column_int(0)] = st.column_int(1);
                       return {};
                     });
  if (!s) return s;
  std::vector<std::int64_t> fit_ids;
  for (const auto& c : sets)
    if (auto f = cx.maps.find("fits", c.row[0].integer)) fit_ids.push_back(*f);
  auto central = central_by_ids(cx, "SELECT " + central_select_list(t) + " FROM coefficient_sets WHERE fit_id = ANY($1::bigint[])",
                                fit_ids);
  if (!central) return std::unexpected(central.error());
  std::map<std::string, std::pair<const Rows*, int>> by_key;  // fit|device|format|exported_at
  for (const Rows& rows : central.value())
    for (int r = 0; r < rows.size(); ++r)
      by_key[rows.text(r, 0) + "|" + rows.text(r, 1) + "|" + rows.text(r, 2) + "|" + rows.text(r, 5)] = {&rows, r};

  std::vector<Row> inserts;
  ExtraColumn station{"station_id", "bigint", {}};
  for (const LocalSet& c : sets) {
    const std::string fit = mapped_text(cx, "fits", c.row[0]), dev = mapped_text(cx, "devices", c.row[1]);
    if (fit == "?" || dev == "?" || cx.refused_devices.contains(c.row[1].integer)) continue;  // its fit is not central
    const std::string key =
        fit + "|" + dev + "|" + c.row[2].text + "|" + canonical_utc(c.row[5].text).value_or(c.row[5].text);
    if (auto it = by_key.find(key); it != by_key.end()) {
      const std::string diff = first_difference(t, c.row, cx.maps, *it->second.first, it->second.second);
      if (diff.empty()) cx.report.exports_present++;
      else
        cx.refuse("export", "coefficient set " + std::to_string(c.id),
                  "the central store has this export (fit, device, format, exported_at) with other content: " + diff +
                      "; refused, nothing overwritten");
      continue;
    }
    std::optional<std::int64_t> st = cx.login_station;
    if (!cx.station_login)
      if (auto f = station_of_fit.find(c.row[0].integer); f != station_of_fit.end()) st = cx.maps.find("stations", f->second);
    station.values.push_back(st ? Param{std::to_string(*st)} : Param{});
    inserts.push_back(c.row);
  }
  if (inserts.empty()) return {};
  if (auto b = begin(cx); !b) return b;
  auto ins = insert_rows(cx, t, inserts, {station});
  if (!ins) return roll_back_and_refuse(cx, ins.error(), "export", std::to_string(inserts.size()) + " coefficient set(s)");
  if (auto c = cx.central.commit(); !c) return c;
  cx.report.exports_new += static_cast<int>(ins.value().affected());
  cx.report.rows += ins.value().affected();
  return {};
}

}  // namespace ats::db::central::detail
