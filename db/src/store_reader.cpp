// store_reader.cpp — the SQLite store behind the StoreReader interface (see
// ats/db/store_reader.hpp): each call delegates to the db:: function of the same name.
#include "ats/db/store_reader.hpp"

#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "sql_util.hpp"

namespace ats::db {

Result<std::vector<TrendPoint>> SqliteStoreReader::parameter_series(const TrendQuery& q) {
  return db::parameter_series(*db_, q);
}
Result<DeviceRecord> SqliteStoreReader::find_device(std::string_view serial) { return db::find_device(*db_, serial); }
Result<DeviceRecord> SqliteStoreReader::find_device_by_id(RowId device_id) { return db::find_device(*db_, device_id); }
Result<std::vector<RunRecord>> SqliteStoreReader::runs_for_device(RowId device_id) {
  return list_runs_for_device(*db_, device_id);
}
Result<std::vector<EventRecord>> SqliteStoreReader::events_for_run(RowId run_id) { return db::events_for_run(*db_, run_id); }

Result<std::vector<std::string>> SqliteStoreReader::parameter_names(RowId device_id) {
  return detail::query_rows<std::string>(
      *db_, "SELECT DISTINCT name FROM run_parameters WHERE device_id = ? ORDER BY name", "parameter names",
      [&](Statement& s) { s.bind(1, device_id); }, [](const Statement& s) { return s.column_text(0); });
}

Result<std::vector<RunParameter>> SqliteStoreReader::parameter_history(RowId device_id, std::string_view name) {
  return db::parameter_history(*db_, device_id, name);
}
Result<std::vector<FitRecord>> SqliteStoreReader::fits_for_device(RowId device_id) {
  return db::fits_for_device(*db_, device_id);
}
Result<FitRecord> SqliteStoreReader::find_fit(RowId fit_id) { return db::find_fit(*db_, fit_id); }
Result<std::vector<RowId>> SqliteStoreReader::fit_run_ids(RowId fit_id) { return db::fit_run_ids(*db_, fit_id); }
Result<std::optional<CurrentFit>> SqliteStoreReader::current_fit(RowId device_id) {
  return db::current_fit(*db_, device_id);
}

Result<std::optional<CurrentFit>> StoreReader::current_fit(RowId device_id) {
  auto fits = fits_for_device(device_id);
  if (!fits) return std::unexpected(fits.error());
  auto chosen = choose_current_fit(fits.value());
  if (!chosen) return std::optional<CurrentFit>();
  return std::optional<CurrentFit>(CurrentFit{std::move(*chosen), false, {}, {}});
}
Result<std::vector<CoefficientSetRecord>> SqliteStoreReader::coefficient_sets_for_device(RowId device_id) {
  return db::coefficient_sets_for_device(*db_, device_id);
}

Result<std::vector<RecordedExport>> SqliteStoreReader::exports_with_blob(std::span<const std::uint8_t> blob) {
  return detail::query_rows<RecordedExport>(
      *db_, "SELECT c.id, d.serial, c.fit_id, c.exported_at, c.exported_by, c.output_path "
            "FROM coefficient_sets c JOIN devices d ON d.id = c.device_id WHERE c.blob = ? ORDER BY c.id",
      "recorded exports", [&](Statement& s) { s.bind_blob(1, blob); },
      [](const Statement& s) {
        return RecordedExport{s.column_int(0),  s.column_text(1), s.column_int(2),
                              s.column_text(3), s.column_text(4), s.column_text(5)};
      });
}

Result<RowId> SqliteStoreReader::insert_coefficient_set(const NewCoefficientSet& set) {
  return db::insert_coefficient_set(*db_, set);
}

Result<std::unique_ptr<StoreReader>> open_sqlite_reader(const std::filesystem::path& path, bool read_only) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return std::unexpected(Error{ErrorCode::not_found,
                                 path.string() + ": no such database (give --db FILE or postgresql://…, or create "
                                                 "it with `ats run` / `ats db init`)"});
  OpenOptions o;
  o.read_only = read_only;
  auto db = Database::open(path, o);
  if (!db) return std::unexpected(db.error());
  return std::unique_ptr<StoreReader>(new SqliteStoreReader(std::move(db.value())));
}

}  // namespace ats::db
