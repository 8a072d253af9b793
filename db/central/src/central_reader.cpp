// central_reader.cpp — CentralStoreReader: the device report's and export's reads (the
// trend query is in central_trend.cpp), and open_store_reader().
#include "ats/db/central/store_reader.hpp"

#include "ats/db/central/migrations.hpp"
#include "ats/db/names.hpp"

#include <utility>
#include <vector>

namespace ats::db::central {
namespace {

constexpr const char* kRunSelect =
    "SELECT r.id, r.guid::text, r.station_id, coalesce(st.name, ''), r.operator, r.plan_path, r.plan_toml, "
    "r.status, r.software_version, ats_iso(r.started_at), ats_iso(r.ended_at), r.notes "
    "FROM runs r LEFT JOIN stations st ON st.id = r.station_id ";
// The station's fits.incomplete and calibrated range are not carried as columns: they are
// in result_json ("incomplete", "temp_range_c"), which the station wrote them from.
constexpr const char* kFitSelect =
    "SELECT id, model, result_json, software_version, ats_iso(created_at), device_id, "
    "CASE WHEN (result_json::jsonb ->> 'incomplete') = 'true' THEN 1 ELSE 0 END, "
    "(result_json::jsonb -> 'temp_range_c' ->> 0)::float8, (result_json::jsonb -> 'temp_range_c' ->> 1)::float8 "
    "FROM fits ";

db::FitRecord fit_from(const Rows& r, int i) {
  return db::FitRecord{r.integer(i, 0),     r.text(i, 1),       r.text(i, 2),     r.text(i, 3),
                       r.text(i, 4),        r.opt_integer(i, 5), std::string(),    r.integer(i, 6) != 0,
                       r.opt_real(i, 7),    r.opt_real(i, 8)};
}

std::string id_text(db::RowId id) { return std::to_string(id); }

/// Each row of a query's result made a T by `row(rows, i)`, in the result's order; the
/// query's error as it is.
template <class T, class Row>
db::Result<std::vector<T>> rows_as(db::Result<Rows> r, Row&& row) {
  if (!r) return std::unexpected(r.error());
  std::vector<T> out;
  const Rows& x = r.value();
  for (int i = 0; i < x.size(); ++i) out.push_back(row(x, i));
  return out;
}

}  // namespace

db::Result<Rows> CentralStoreReader::run(std::string_view sql, const std::vector<Param>& params) {
  auto r = c_.query(sql, params);
  if (!r) return std::unexpected(to_db_error(r.error()));
  return std::move(r.value());
}

db::Result<db::DeviceRecord> CentralStoreReader::device_where(const std::string& where, const std::string& key,
                                                             const std::string& what) {
  auto r = run("SELECT d.id, d.serial, d.model, d.lot_id, coalesce(l.name, '') FROM devices d "
               "LEFT JOIN lots l ON l.id = d.lot_id WHERE " + where,
               {key});
  if (!r) return std::unexpected(r.error());
  if (r.value().size() == 0) return std::unexpected(db::Error{db::ErrorCode::not_found, name() + ": no device with " + what});
  const Rows& x = r.value();
  return db::DeviceRecord{x.integer(0, 0), x.text(0, 1), x.text(0, 2), x.opt_integer(0, 3), x.text(0, 4)};
}

db::Result<db::DeviceRecord> CentralStoreReader::find_device(std::string_view serial) {
  auto d = device_where("d.serial = $1", std::string(serial), "serial '" + std::string(serial) + "'");
  if (d || d.error().code != db::ErrorCode::not_found) return d;
  // The words of a station's store (ats/db/names.hpp), with the nearest stored serials.
  std::vector<std::string> serials;
  if (auto all = run("SELECT serial FROM devices ORDER BY serial COLLATE \"C\"", {}))
    for (int i = 0; i < all.value().size(); ++i) serials.push_back(all.value().text(i, 0));
  return std::unexpected(db::Error{db::ErrorCode::not_found, db::not_found_message("device", serial, name(), serials)});
}

db::Result<db::DeviceRecord> CentralStoreReader::find_device_by_id(db::RowId device_id) {
  return device_where("d.id = $1", id_text(device_id), "id " + id_text(device_id));
}

db::Result<std::vector<db::RunRecord>> CentralStoreReader::runs_for_device(db::RowId device_id) {
  auto r = run(std::string(kRunSelect) + "JOIN run_devices rd ON rd.run_id = r.id WHERE rd.device_id = $1 "
                                         "ORDER BY r.started_at, r.id",
               {id_text(device_id)});
  return rows_as<db::RunRecord>(std::move(r), [](const Rows& x, int i) {
    db::RunRecord rec;
    rec.id = x.integer(i, 0);
    rec.guid = x.text(i, 1);
    rec.station_id = x.opt_integer(i, 2);
    rec.station = x.text(i, 3);
    rec.operator_name = x.text(i, 4);
    rec.plan_path = x.text(i, 5);
    rec.plan_toml = x.text(i, 6);
    rec.status = db::parse_run_status(x.text(i, 7)).value_or(db::RunStatus::running);
    rec.software_version = x.text(i, 8);
    rec.started_at_utc = x.text(i, 9);
    rec.ended_at_utc = x.opt_text(i, 10);
    rec.notes = x.text(i, 11);
    return rec;
  });
}

db::Result<std::vector<db::EventRecord>> CentralStoreReader::events_for_run(db::RowId run_id) {
  auto r = run("SELECT id, run_id, time_s, kind, message, coalesce(detail_json, ''), ats_iso(created_at) "
               "FROM events WHERE run_id = $1 ORDER BY time_s, id",
               {id_text(run_id)});
  return rows_as<db::EventRecord>(std::move(r), [](const Rows& x, int i) {
    return db::EventRecord{x.integer(i, 0), x.integer(i, 1), x.real(i, 2),
                           db::parse_event_kind(x.text(i, 3)).value_or(db::EventKind::info), x.text(i, 4),
                           x.text(i, 5), x.text(i, 6)};
  });
}

db::Result<std::vector<std::string>> CentralStoreReader::parameter_names(db::RowId device_id) {
  auto r = run("SELECT DISTINCT name COLLATE \"C\" AS name FROM run_parameters WHERE device_id = $1 ORDER BY 1",
               {id_text(device_id)});
  return rows_as<std::string>(std::move(r), [](const Rows& x, int i) { return x.text(i, 0); });
}

db::Result<std::vector<db::RunParameter>> CentralStoreReader::parameter_history(db::RowId device_id,
                                                                                std::string_view param) {
  auto r = run("SELECT p.run_id, p.device_id, p.name, p.value, p.sigma, p.unit, p.fit_id FROM run_parameters p "
               "JOIN runs r ON r.id = p.run_id WHERE p.device_id = $1 AND p.name = $2 ORDER BY r.started_at, r.id",
               {id_text(device_id), std::string(param)});
  return rows_as<db::RunParameter>(std::move(r), [](const Rows& x, int i) {
    return db::RunParameter{x.integer(i, 0), x.integer(i, 1), x.text(i, 2), x.real(i, 3), x.opt_real(i, 4),
                            x.text(i, 5), x.opt_integer(i, 6)};
  });
}

db::Result<std::vector<db::FitRecord>> CentralStoreReader::fits_for_device(db::RowId device_id) {
  return rows_as<db::FitRecord>(
      run(std::string(kFitSelect) + "WHERE device_id = $1 ORDER BY created_at, id", {id_text(device_id)}), fit_from);
}

db::Result<db::FitRecord> CentralStoreReader::find_fit(db::RowId fit_id) {
  auto r = run(std::string(kFitSelect) + "WHERE id = $1", {id_text(fit_id)});
  if (!r) return std::unexpected(r.error());
  if (r.value().size() == 0)
    return std::unexpected(db::Error{db::ErrorCode::not_found, name() + ": no fit with id " + id_text(fit_id)});
  return fit_from(r.value(), 0);
}

db::Result<std::vector<db::RowId>> CentralStoreReader::fit_run_ids(db::RowId fit_id) {
  return rows_as<db::RowId>(run("SELECT run_id FROM fit_runs WHERE fit_id = $1 ORDER BY run_id", {id_text(fit_id)}),
                            [](const Rows& x, int i) { return x.integer(i, 0); });
}

db::Result<std::vector<db::CoefficientSetRecord>> CentralStoreReader::coefficient_sets_for_device(db::RowId device_id) {
  auto r = run("SELECT id, fit_id, device_id, format, blob, exported_by, ats_iso(exported_at), crc32, output_path "
               "FROM coefficient_sets WHERE device_id = $1 ORDER BY exported_at, id",
               {id_text(device_id)});
  return rows_as<db::CoefficientSetRecord>(std::move(r), [](const Rows& x, int i) {
    std::optional<std::uint32_t> crc;
    if (auto v = x.opt_integer(i, 7)) crc = static_cast<std::uint32_t>(*v);
    return db::CoefficientSetRecord{x.integer(i, 0), x.integer(i, 1), x.integer(i, 2), x.text(i, 3), x.bytes(i, 4),
                                    x.text(i, 5), x.text(i, 6), crc, x.text(i, 8)};
  });
}

db::Result<std::vector<db::RecordedExport>> CentralStoreReader::exports_with_blob(std::span<const std::uint8_t> blob) {
  std::string hex;
  copy_bytea_field(hex, std::string_view(reinterpret_cast<const char*>(blob.data()), blob.size()));
  auto r = run("SELECT c.id, d.serial, c.fit_id, ats_iso(c.exported_at), c.exported_by, c.output_path "
               "FROM coefficient_sets c JOIN devices d ON d.id = c.device_id WHERE c.blob = $1::bytea ORDER BY c.id",
               {hex.substr(1)});
  return rows_as<db::RecordedExport>(std::move(r), [](const Rows& x, int i) {
    return db::RecordedExport{x.integer(i, 0), x.text(i, 1), x.integer(i, 2), x.text(i, 3), x.text(i, 4), x.text(i, 5)};
  });
}

db::Status CentralStoreReader::begin() {
  if (auto s = c_.begin(); !s) return std::unexpected(to_db_error(s.error()));
  return {};
}

db::Status CentralStoreReader::commit() {
  if (auto s = c_.commit(); !s) return std::unexpected(to_db_error(s.error()));
  return {};
}

db::Result<db::RowId> CentralStoreReader::insert_coefficient_set(const db::NewCoefficientSet& set) {
  if (set.format.empty())
    return std::unexpected(db::Error{db::ErrorCode::invalid_argument, name() + ": coefficient_sets.format is empty"});
  std::string hex;
  copy_bytea_field(hex, set.blob);
  auto r = run("INSERT INTO coefficient_sets (fit_id, device_id, format, blob, exported_by, exported_at, crc32, "
               "output_path) VALUES ($1, $2, $3, $4::bytea, $5, $6, $7, $8) RETURNING id",
               {id_text(set.fit_id), id_text(set.device_id), set.format, hex.substr(1), set.exported_by,
                set.exported_at_utc.empty() ? db::utc_now_iso8601() : set.exported_at_utc,
                set.crc32 ? Param{std::to_string(*set.crc32)} : Param{}, set.output_path});
  if (!r) return std::unexpected(r.error());
  return r.value().integer(0, 0);
}

db::Result<std::unique_ptr<db::StoreReader>> open_store_reader(std::string_view db_arg, bool read_only) {
  if (!is_central_url(db_arg))
    return db::open_sqlite_reader(db_arg.empty() ? db::default_database_path() : std::filesystem::path(db_arg),
                                  read_only);
  auto c = Connection::open(db_arg);
  if (!c) return std::unexpected(to_db_error(c.error()));
  if (auto s = require_schema(c.value()); !s) return std::unexpected(to_db_error(s.error()));
  return std::unique_ptr<db::StoreReader>(new CentralStoreReader(std::move(c.value())));
}

}  // namespace ats::db::central
