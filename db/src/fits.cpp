// fits.cpp — fits, fit_runs, coefficient_sets, run_parameters.
#include "ats/version.h"
#include "ats/db/bind_all.hpp"
#include "ats/db/names.hpp"
#include "ats/db/fits.hpp"

#include "sql_util.hpp"

namespace ats::db {

using detail::in_file;
using detail::query_rows;
using detail::Savepoint;

Result<RowId> insert_fit(Database& db, const NewFit& fit, std::span<const RowId> run_ids) {
  const std::string file = db.path().string();
  if (fit.model.empty()) return std::unexpected(Error{ErrorCode::invalid_argument, file + ": fits.model is empty"});
  if (run_ids.empty()) return std::unexpected(Error{ErrorCode::invalid_argument, file + ": a fit needs at least one run"});
  if (!detail::json_valid(db, fit.result_json)) {
    return std::unexpected(Error{ErrorCode::invalid_argument, file + ": fits.result_json is not valid JSON"});
  }
  Savepoint sp(db);
  if (!sp.status()) return std::unexpected(sp.status().error());
  auto st = Statement::prepare(
      db, "INSERT INTO fits(model, software_version, created_at, result_json, device_id, request_key, incomplete, "
          "temp_min_c, temp_max_c) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, json_extract(?4, '$.temp_range_c[0]'), "
          "json_extract(?4, '$.temp_range_c[1]')) RETURNING id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, fit.model);
  st.value().bind(2, fit.software_version.empty() ? std::string_view(ats_software_version())
                                                   : std::string_view(fit.software_version));
  st.value().bind(3, fit.created_at_utc.empty() ? utc_now_iso8601() : fit.created_at_utc);
  st.value().bind(4, fit.result_json);
  st.value().bind(5, fit.device_id);
  if (fit.request_key.empty()) st.value().bind_null(6);
  else st.value().bind(6, fit.request_key);
  st.value().bind(7, static_cast<RowId>(fit.incomplete ? 1 : 0));
  if (!st.value().step_row()) return std::unexpected(in_file(db, "insert fit", st.value().status().error()));
  const RowId fit_id = st.value().column_int(0);
  st.value().reset();
  auto link = Statement::prepare(db, "INSERT OR IGNORE INTO fit_runs(fit_id, run_id) VALUES (?, ?)");
  if (!link) return std::unexpected(link.error());
  for (RowId run_id : run_ids) {
    link.value().bind(1, fit_id);
    link.value().bind(2, run_id);
    if (auto s = link.value().run(); !s) {
      return std::unexpected(in_file(db, "link fit to run " + std::to_string(run_id), s.error()));
    }
  }
  if (auto s = sp.release(); !s) return std::unexpected(s.error());
  return fit_id;
}

namespace {
constexpr std::string_view kFitColumns =
    "SELECT id, model, result_json, software_version, created_at, device_id, coalesce(request_key, ''), incomplete, "
    "temp_min_c, temp_max_c FROM fits ";

FitRecord fit_from_row(const Statement& s) {
  return FitRecord{s.column_int(0),  s.column_text(1),          s.column_text(2),        s.column_text(3),
                   s.column_text(4), s.column_optional_int(5),  s.column_text(6),        s.column_int(7) != 0,
                   s.column_optional_double(8), s.column_optional_double(9)};
}

Result<std::optional<FitRecord>> one_fit(Database& db, const std::string& sql, RowId a, std::string_view b,
                                         const char* what) {
  auto st = Statement::prepare(db, sql);
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, a);
  if (!b.empty()) st.value().bind(2, b);
  if (st.value().step_row()) return std::optional<FitRecord>(fit_from_row(st.value()));
  if (!st.value().status()) return std::unexpected(in_file(db, what, st.value().status().error()));
  return std::optional<FitRecord>();
}
}  // namespace

Result<FitRecord> find_fit(Database& db, RowId fit_id) {
  auto st = Statement::prepare(db, std::string(kFitColumns) + "WHERE id = ?");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, fit_id);
  if (!st.value().step_row()) {
    if (!st.value().status()) return std::unexpected(in_file(db, "read fit", st.value().status().error()));
    return std::unexpected(id_not_found(db, "fit", "fits", fit_id));
  }
  return fit_from_row(st.value());
}

Result<std::vector<FitRecord>> fits_for_device(Database& db, RowId device_id) {
  return query_rows<FitRecord>(db, std::string(kFitColumns) + "WHERE device_id = ? ORDER BY id", "read fits of device",
                               [&](Statement& s) { s.bind(1, device_id); }, fit_from_row);
}

Result<std::vector<RowId>> fit_run_ids(Database& db, RowId fit_id) {
  return query_rows<RowId>(db, "SELECT run_id FROM fit_runs WHERE fit_id = ? ORDER BY run_id", "read fit runs",
                           [&](Statement& s) { s.bind(1, fit_id); }, [](const Statement& s) { return s.column_int(0); });
}

Result<std::optional<FitRecord>> find_fit_by_request(Database& db, RowId device_id, std::string_view request_key) {
  if (request_key.empty()) return std::optional<FitRecord>();
  return one_fit(db, std::string(kFitColumns) + "WHERE device_id = ?1 AND request_key = ?2 ORDER BY id DESC LIMIT 1",
                 device_id, request_key, "find fit by request");
}

std::optional<FitRecord> choose_current_fit(std::span<const FitRecord> fits) {
  const auto candidate = [](const FitRecord& f) { return !f.incomplete && f.temp_min_c && f.temp_max_c; };
  const auto width_c = [](const FitRecord& f) { return *f.temp_max_c - *f.temp_min_c; };
  std::optional<double> widest_c;
  for (const auto& f : fits)
    if (candidate(f) && (!widest_c || width_c(f) > *widest_c)) widest_c = width_c(f);
  std::optional<FitRecord> best;
  for (const auto& f : fits)
    if (candidate(f) && width_c(f) >= *widest_c - kFullRangeToleranceC) best = f;  // oldest first: the last wins
  return best;
}

Result<std::optional<CurrentFit>> current_fit(Database& db, RowId device_id) {
  auto st = Statement::prepare(db, "SELECT fit_id, pinned_at, pinned_by FROM fit_pins WHERE device_id = ?");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, device_id);
  if (st.value().step_row()) {
    CurrentFit c;
    const RowId fit_id = st.value().column_int(0);
    c.pinned = true;
    c.pinned_at_utc = st.value().column_text(1);
    c.pinned_by = st.value().column_text(2);
    st.value().reset();
    auto f = find_fit(db, fit_id);
    if (!f) return std::unexpected(f.error());
    c.fit = std::move(f.value());
    return std::optional<CurrentFit>(std::move(c));
  }
  if (!st.value().status()) return std::unexpected(in_file(db, "read fit pin", st.value().status().error()));
  st.value().reset();
  auto fits = fits_for_device(db, device_id);
  if (!fits) return std::unexpected(fits.error());
  auto chosen = choose_current_fit(fits.value());
  if (!chosen) return std::optional<CurrentFit>();
  return std::optional<CurrentFit>(CurrentFit{std::move(*chosen), false, {}, {}});
}

Status pin_fit(Database& db, RowId fit_id, std::string_view pinned_by) {
  auto f = find_fit(db, fit_id);
  if (!f) return std::unexpected(f.error());
  if (!f.value().device_id)
    return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": fit " + std::to_string(fit_id) +
                                                                  " describes no device (stored by schema v1)"});
  auto st = Statement::prepare(
      db, "INSERT INTO fit_pins(device_id, fit_id, pinned_at, pinned_by) VALUES (?, ?, ?, ?) "
          "ON CONFLICT(device_id) DO UPDATE SET fit_id = excluded.fit_id, pinned_at = excluded.pinned_at, "
          "pinned_by = excluded.pinned_by");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, *f.value().device_id);
  st.value().bind(2, fit_id);
  st.value().bind(3, utc_now_iso8601());
  st.value().bind(4, pinned_by);
  if (auto r = st.value().run(); !r) return std::unexpected(in_file(db, "pin fit", r.error()));
  return {};
}

Result<bool> unpin_fit(Database& db, RowId device_id) {
  auto st = Statement::prepare(db, "DELETE FROM fit_pins WHERE device_id = ? RETURNING fit_id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, device_id);
  const bool removed = st.value().step_row();
  if (!st.value().status()) return std::unexpected(in_file(db, "unpin fit", st.value().status().error()));
  return removed;
}

Result<RowId> insert_coefficient_set(Database& db, const NewCoefficientSet& set) {
  if (set.format.empty()) {
    return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": coefficient_sets.format is empty"});
  }
  auto st = Statement::prepare(
      db, "INSERT INTO coefficient_sets(fit_id, device_id, format, blob, exported_by, exported_at, "
          "crc32, output_path) VALUES (?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, set.fit_id);
  st.value().bind(2, set.device_id);
  st.value().bind(3, set.format);
  st.value().bind_blob(4, std::span(reinterpret_cast<const std::uint8_t*>(set.blob.data()), set.blob.size()));
  st.value().bind(5, set.exported_by);
  st.value().bind(6, set.exported_at_utc.empty() ? utc_now_iso8601() : set.exported_at_utc);
  std::optional<RowId> crc;
  if (set.crc32) crc = static_cast<RowId>(*set.crc32);
  st.value().bind(7, crc);
  st.value().bind(8, set.output_path);
  if (!st.value().step_row()) return std::unexpected(in_file(db, "insert coefficient set", st.value().status().error()));
  return st.value().column_int(0);
}

Result<std::vector<CoefficientSetRecord>> coefficient_sets_for_device(Database& db, RowId device_id) {
  return query_rows<CoefficientSetRecord>(
      db, "SELECT id, fit_id, device_id, format, blob, exported_by, exported_at, crc32, output_path "
          "FROM coefficient_sets WHERE device_id = ? ORDER BY exported_at, id",
      "read coefficient sets", [&](Statement& s) { s.bind(1, device_id); },
      [](const Statement& s) {
        std::optional<std::uint32_t> crc;
        if (auto c = s.column_optional_int(7)) crc = static_cast<std::uint32_t>(*c);
        return CoefficientSetRecord{s.column_int(0),  s.column_int(1),  s.column_int(2),
                                    s.column_text(3), s.column_blob_string(4), s.column_text(5),
                                    s.column_text(6), crc,             s.column_text(8)};
      });
}

Status put_run_parameters(Database& db, std::span<const RunParameter> parameters) {
  Savepoint sp(db);
  if (!sp.status()) return sp.status();
  auto st = Statement::prepare(
      db, "INSERT OR REPLACE INTO run_parameters(run_id, device_id, name, value, sigma, unit, fit_id) "
          "VALUES (?, ?, ?, ?, ?, ?, ?)");
  if (!st) return std::unexpected(st.error());
  for (const RunParameter& p : parameters) {
    if (p.name.empty()) {
      return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": run_parameters.name is empty"});
    }
    Statement& s = st.value();
    bind_all(s, p.run_id, p.device_id, p.name, p.value, p.sigma, p.unit, p.fit_id);
    if (auto r = s.run(); !r) return std::unexpected(in_file(db, "put run parameter " + p.name, r.error()));
  }
  return sp.release();
}

namespace {
template <class Bind>
Result<std::vector<RunParameter>> query_parameters(Database& db, std::string_view sql, Bind bind) {
  return query_rows<RunParameter>(db, sql, "read run parameters", bind, [](const Statement& s) {
    return RunParameter{s.column_int(0), s.column_int(1), s.column_text(2), s.column_double(3),
                        s.column_optional_double(4), s.column_text(5), s.column_optional_int(6)};
  });
}
}  // namespace

Result<std::vector<RunParameter>> run_parameters_for_run(Database& db, RowId run_id) {
  return query_parameters(
      db, "SELECT run_id, device_id, name, value, sigma, unit, fit_id FROM run_parameters "
          "WHERE run_id = ? ORDER BY device_id, name",
      [&](Statement& s) { s.bind(1, run_id); });
}

Result<std::vector<RunParameter>> parameter_history(Database& db, RowId device_id, std::string_view name) {
  return query_parameters(
      db, "SELECT p.run_id, p.device_id, p.name, p.value, p.sigma, p.unit, p.fit_id "
          "FROM run_parameters p JOIN runs r ON r.id = p.run_id "
          "WHERE p.device_id = ? AND p.name = ? ORDER BY r.started_at, r.id",
      [&](Statement& s) {
        s.bind(1, device_id);
        s.bind(2, name);
      });
}

}  // namespace ats::db
