// store_reader.hpp — the central store behind the narrow interface `ats trend`,
// `ats report --device` and `ats export` read through (ats/db/store_reader.hpp), and the
// choice between the two stores from a --db argument.
//
// CentralStoreReader answers every call with the SQL of the SQLite reader translated to
// PostgreSQL: same rows, same order (text keys compared byte-wise, COLLATE "C"), values
// exact (reals travel in shortest round-trip text), timestamps as ats_iso() text. Ids are
// the central store's. Failures: not_found as the SQLite reader words them (naming the
// server), io for connection / permission failures, internal for the rest.
#pragma once

#include "ats/db/central/connection.hpp"
#include "ats/db/store_reader.hpp"

#include <memory>
#include <string_view>

namespace ats::db::central {

class CentralStoreReader final : public db::StoreReader {
 public:
  explicit CentralStoreReader(Connection c) : c_(std::move(c)) {}

  std::string name() const override { return c_.describe(); }
  db::Result<std::vector<db::TrendPoint>> parameter_series(const db::TrendQuery& q) override;
  db::Result<db::DeviceRecord> find_device(std::string_view serial) override;
  db::Result<db::DeviceRecord> find_device_by_id(db::RowId device_id) override;
  db::Result<std::vector<db::RunRecord>> runs_for_device(db::RowId device_id) override;
  db::Result<std::vector<db::EventRecord>> events_for_run(db::RowId run_id) override;
  db::Result<std::vector<std::string>> parameter_names(db::RowId device_id) override;
  db::Result<std::vector<db::RunParameter>> parameter_history(db::RowId device_id, std::string_view name) override;
  db::Result<std::vector<db::FitRecord>> fits_for_device(db::RowId device_id) override;
  db::Result<db::FitRecord> find_fit(db::RowId fit_id) override;
  db::Result<std::vector<db::RowId>> fit_run_ids(db::RowId fit_id) override;
  db::Result<std::vector<db::CoefficientSetRecord>> coefficient_sets_for_device(db::RowId device_id) override;
  db::Result<std::vector<db::RecordedExport>> exports_with_blob(std::span<const std::uint8_t> blob) override;
  db::Status begin() override;
  db::Status commit() override;
  void rollback() override { c_.rollback(); }
  db::Result<db::RowId> insert_coefficient_set(const db::NewCoefficientSet& set) override;

  Connection& connection() { return c_; }

 private:
  db::Result<Rows> run(std::string_view sql, const std::vector<Param>& params);
  db::Result<db::DeviceRecord> device_where(const std::string& where, const std::string& key, const std::string& what);
  Connection c_;
};

/// The store a --db argument names: a postgresql:// / postgres:// URL → the central store
/// (connected, its schema checked: io with the reason when it cannot be used); anything
/// else → the SQLite file (db::open_sqlite_reader; `read_only` as there). An empty
/// argument means db::default_database_path().
[[nodiscard]] db::Result<std::unique_ptr<db::StoreReader>> open_store_reader(std::string_view db_arg, bool read_only);

}  // namespace ats::db::central
