// repository.cpp — stations, lots, devices, runs, run devices, events.
#include "ats/db/repository.hpp"
#include "ats/db/names.hpp"

#include "sql_util.hpp"

#include <random>

namespace ats::db {

using detail::in_file;
using detail::Savepoint;

namespace detail {
bool json_valid(Database& db, std::string_view text) {
  auto st = Statement::prepare(db, "SELECT json_valid(?)");
  if (!st) return false;
  st.value().bind(1, text);
  return st.value().step_row() && st.value().column_int(0) == 1;
}
}  // namespace detail

std::string generate_guid_v4() {
  static thread_local std::mt19937_64 rng{[] {
    std::random_device rd;
    std::seed_seq seq{rd(), rd(), rd(), rd(), rd(), rd(), rd(), rd()};
    return std::mt19937_64(seq);
  }()};
  std::uint64_t hi = rng(), lo = rng();
  hi = (hi & 0xffffffffffff0fffULL) | 0x0000000000004000ULL;  // version 4
  lo = (lo & 0x3fffffffffffffffULL) | 0x8000000000000000ULL;  // variant 10xx
  char buf[37];
  std::snprintf(buf, sizeof buf, "%08x-%04x-%04x-%04x-%012llx",
                static_cast<unsigned>(hi >> 32), static_cast<unsigned>((hi >> 16) & 0xffff),
                static_cast<unsigned>(hi & 0xffff), static_cast<unsigned>(lo >> 48),
                static_cast<unsigned long long>(lo & 0xffffffffffffULL));
  return buf;
}

// ---- stations, lots, devices ------------------------------------------------

Result<RowId> upsert_station(Database& db, std::string_view name, std::string_view location) {
  if (name.empty()) return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": stations.name is empty"});
  auto st = Statement::prepare(
      db, "INSERT INTO stations(name, location, created_at) VALUES (?1, ?2, ?3) "
          "ON CONFLICT(name) DO UPDATE SET location = CASE WHEN ?2 <> '' THEN ?2 ELSE location END "
          "RETURNING id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, name);
  st.value().bind(2, location);
  st.value().bind(3, utc_now_iso8601());
  if (!st.value().step_row()) return std::unexpected(in_file(db, "upsert station", st.value().status().error()));
  return st.value().column_int(0);
}

Result<RowId> upsert_lot(Database& db, std::string_view name) {
  if (name.empty()) return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": lots.name is empty"});
  auto st = Statement::prepare(
      db, "INSERT INTO lots(name, created_at) VALUES (?1, ?2) "
          "ON CONFLICT(name) DO UPDATE SET name = excluded.name RETURNING id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, name);
  st.value().bind(2, utc_now_iso8601());
  if (!st.value().step_row()) return std::unexpected(in_file(db, "upsert lot", st.value().status().error()));
  return st.value().column_int(0);
}

Result<RowId> upsert_device(Database& db, const DeviceInfo& device) {
  if (device.serial.empty()) {
    return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": devices.serial is empty"});
  }
  Savepoint sp(db);
  if (!sp.status()) return std::unexpected(sp.status().error());
  auto lot_id = detail::id_unless_empty(device.lot, [&](std::string_view lot) { return upsert_lot(db, lot); });
  if (!lot_id) return std::unexpected(lot_id.error());
  auto st = Statement::prepare(
      db, "INSERT INTO devices(serial, model, lot_id, created_at) VALUES (?1, ?2, ?3, ?4) "
          "ON CONFLICT(serial) DO UPDATE SET "
          "  model = CASE WHEN ?2 <> '' THEN ?2 ELSE model END, "
          "  lot_id = coalesce(?3, lot_id) "
          "RETURNING id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, device.serial);
  st.value().bind(2, device.model);
  st.value().bind(3, lot_id.value());
  st.value().bind(4, utc_now_iso8601());
  if (!st.value().step_row()) return std::unexpected(in_file(db, "upsert device " + device.serial, st.value().status().error()));
  const RowId id = st.value().column_int(0);
  st.value().reset();
  if (auto s = sp.release(); !s) return std::unexpected(s.error());
  return id;
}

namespace {
constexpr std::string_view kDeviceSelect =
    "SELECT d.id, d.serial, d.model, d.lot_id, coalesce(l.name, '') "
    "FROM devices d LEFT JOIN lots l ON l.id = d.lot_id ";

DeviceRecord read_device(const Statement& st) {
  return DeviceRecord{st.column_int(0), st.column_text(1), st.column_text(2),
                      st.column_optional_int(3), st.column_text(4)};
}

template <class Bind>
Result<std::vector<DeviceRecord>> query_devices(Database& db, std::string_view where, Bind bind) {
  return detail::query_rows<DeviceRecord>(db, std::string(kDeviceSelect) + std::string(where), "read devices", bind,
                                          read_device);
}
}  // namespace

Result<DeviceRecord> find_device(Database& db, std::string_view serial) {
  auto r = query_devices(db, "WHERE d.serial = ?", [&](Statement& s) { s.bind(1, serial); });
  if (!r) return std::unexpected(r.error());
  if (r.value().empty()) {
    return std::unexpected(name_not_found(db, NameKind::device, serial));
  }
  return r.value().front();
}

Result<DeviceRecord> find_device(Database& db, RowId device_id) {
  auto r = query_devices(db, "WHERE d.id = ?", [&](Statement& s) { s.bind(1, device_id); });
  if (!r) return std::unexpected(r.error());
  if (r.value().empty()) {
    return std::unexpected(id_not_found(db, "device id", "devices", device_id));
  }
  return r.value().front();
}

Result<std::vector<DeviceRecord>> list_devices_in_lot(Database& db, std::string_view lot) {
  return query_devices(db, "WHERE l.name = ? ORDER BY d.serial", [&](Statement& s) { s.bind(1, lot); });
}

}  // namespace ats::db
