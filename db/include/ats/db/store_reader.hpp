// store_reader.hpp — exactly what `ats trend`, `ats report --device` and `ats export`
// read (and the one row export writes), from either store: a station's SQLite file
// (SqliteStoreReader, below) or the factory's central PostgreSQL store
// (ats::db::central::CentralStoreReader, db/central). Both give the same rows in the
// same order, so the same runs give the same numbers; only ids differ (each store
// numbers its own rows — GUIDs, serials and names are the same).
//
// Every call fails as the SQLite functions of the same name do (not_found naming the
// store and the key, internal / io for the store's own failures). Timestamps are UTC
// ISO-8601 text with milliseconds. One reader, one thread.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/records.hpp"
#include "ats/db/trend.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ats::db {

/// A recorded export whose blob is byte-for-byte a given one (`ats export --check`).
struct RecordedExport {
  RowId coefficient_set_id = 0;
  std::string device_serial;
  RowId fit_id = 0;
  std::string exported_at_utc;
  std::string exported_by;
  std::string output_path;
};

class StoreReader {
 public:
  virtual ~StoreReader() = default;

  /// The store for messages: the file, or "user@host:port/db" of the server.
  virtual std::string name() const = 0;

  // ---- ats trend -----------------------------------------------------------------
  /// As db::parameter_series (trend.hpp): order started_at, run id, serial.
  [[nodiscard]] virtual Result<std::vector<TrendPoint>> parameter_series(const TrendQuery& q) = 0;

  // ---- ats report --device, ats export ---------------------------------------------
  [[nodiscard]] virtual Result<DeviceRecord> find_device(std::string_view serial) = 0;
  [[nodiscard]] virtual Result<DeviceRecord> find_device_by_id(RowId device_id) = 0;
  /// Runs the device took part in, oldest first (started_at, then run id).
  [[nodiscard]] virtual Result<std::vector<RunRecord>> runs_for_device(RowId device_id) = 0;
  /// A run's events ordered by time_s, then id.
  [[nodiscard]] virtual Result<std::vector<EventRecord>> events_for_run(RowId run_id) = 0;
  /// Distinct run_parameters names of the device, sorted (byte order).
  [[nodiscard]] virtual Result<std::vector<std::string>> parameter_names(RowId device_id) = 0;
  /// One parameter of one device over its runs, oldest run first.
  [[nodiscard]] virtual Result<std::vector<RunParameter>> parameter_history(RowId device_id, std::string_view name) = 0;
  /// The device's fits, oldest first: the last one is the latest.
  [[nodiscard]] virtual Result<std::vector<FitRecord>> fits_for_device(RowId device_id) = 0;
  [[nodiscard]] virtual Result<FitRecord> find_fit(RowId fit_id) = 0;
  /// Runs a fit was made from, ascending id.
  [[nodiscard]] virtual Result<std::vector<RowId>> fit_run_ids(RowId fit_id) = 0;
  /// The device's current fit (fits.hpp): the pin when the store has one, else
  /// choose_current_fit() over fits_for_device() — the default, for a store that keeps no
  /// pins (the central store: a pin is a station's choice, docs/central-store.md).
  [[nodiscard]] virtual Result<std::optional<CurrentFit>> current_fit(RowId device_id);
  /// The device's exported coefficient sets, oldest export first.
  [[nodiscard]] virtual Result<std::vector<CoefficientSetRecord>> coefficient_sets_for_device(RowId device_id) = 0;
  /// Recorded exports whose blob is exactly `blob`, ascending id.
  [[nodiscard]] virtual Result<std::vector<RecordedExport>> exports_with_blob(std::span<const std::uint8_t> blob) = 0;

  // ---- the one write: `ats export` records what it wrote, in a transaction ------------
  [[nodiscard]] virtual Status begin() = 0;
  [[nodiscard]] virtual Status commit() = 0;
  virtual void rollback() = 0;
  /// As db::insert_coefficient_set (fits.hpp); empty exported_at_utc = now.
  [[nodiscard]] virtual Result<RowId> insert_coefficient_set(const NewCoefficientSet& set) = 0;
};

/// The station's SQLite store behind the interface: each call is the db:: function of
/// the same name on the connection — one the caller keeps (it must outlive the reader)
/// or one the reader owns.
class SqliteStoreReader final : public StoreReader {
 public:
  explicit SqliteStoreReader(Database& db) : db_(&db) {}
  explicit SqliteStoreReader(Database&& owned) : owned_(std::move(owned)), db_(&*owned_) {}
  SqliteStoreReader(const SqliteStoreReader&) = delete;  // holds a pointer to its own connection
  SqliteStoreReader& operator=(const SqliteStoreReader&) = delete;

  std::string name() const override { return db_->path().string(); }
  Result<std::vector<TrendPoint>> parameter_series(const TrendQuery& q) override;
  Result<DeviceRecord> find_device(std::string_view serial) override;
  Result<DeviceRecord> find_device_by_id(RowId device_id) override;
  Result<std::vector<RunRecord>> runs_for_device(RowId device_id) override;
  Result<std::vector<EventRecord>> events_for_run(RowId run_id) override;
  Result<std::vector<std::string>> parameter_names(RowId device_id) override;
  Result<std::vector<RunParameter>> parameter_history(RowId device_id, std::string_view name) override;
  Result<std::vector<FitRecord>> fits_for_device(RowId device_id) override;
  Result<FitRecord> find_fit(RowId fit_id) override;
  Result<std::vector<RowId>> fit_run_ids(RowId fit_id) override;
  Result<std::optional<CurrentFit>> current_fit(RowId device_id) override;
  Result<std::vector<CoefficientSetRecord>> coefficient_sets_for_device(RowId device_id) override;
  Result<std::vector<RecordedExport>> exports_with_blob(std::span<const std::uint8_t> blob) override;
  Status begin() override { return db_->begin(); }
  Status commit() override { return db_->commit(); }
  void rollback() override { (void)db_->rollback(); }
  Result<RowId> insert_coefficient_set(const NewCoefficientSet& set) override;

 private:
  std::optional<Database> owned_;
  Database* db_;
};

/// A SQLite store opened for the reader interface (the reader owns the connection).
/// `read_only` as OpenOptions::read_only. Fails with not_found when the file does not
/// exist (nothing to read: the message says how to make one), else as Database::open.
[[nodiscard]] Result<std::unique_ptr<StoreReader>> open_sqlite_reader(const std::filesystem::path& path, bool read_only);

}  // namespace ats::db
