// sync_shared.cpp — phase 1 of a sync: the stations, lots and devices a station store
// names (shared by every station: inserted when missing, never updated; a device
// whose serial is central with another model or lot is refused).
#include "sync_context.hpp"

namespace ats::db::central::detail {
namespace {

struct Named {
  std::int64_t id = 0;
  Row row;
};

Result<std::vector<Named>> read_local(Context& cx, const SyncTable& t) {
  std::vector<Named> out;
  auto s = for_each_local(cx.local, "SELECT id, " + column_list(t) + " FROM " + std::string(t.name) + " ORDER BY id",
                          {}, [&](const db::Statement& st) -> Status {
                            out.push_back({st.column_int(0), read_row(st, t, 1)});
                            return {};
                          });
  if (!s) return std::unexpected(s.error());
  return out;
}

/// Map rows of a table keyed by its first column (name / serial); insert the missing
/// ones first when `may_insert`. Returns the central ids by key.
Result<std::map<std::string, std::int64_t>> map_by_key(Context& cx, const SyncTable& t, const std::vector<Named>& rows,
                                                       bool may_insert, int* inserted) {
  const std::string key(t.columns.front().name);
  const std::string select = "SELECT " + key + ", id FROM " + std::string(t.name) + " WHERE " + key + " = ANY($1::text[])";
  std::vector<std::string> keys;
  for (const auto& r : rows) keys.push_back(r.row.front().text);
  auto have = central_ids(cx.central, select, keys);
  if (!have) return have;
  std::vector<Row> missing;
  for (const auto& r : rows)
    if (!have.value().contains(r.row.front().text)) missing.push_back(r.row);
  if (!missing.empty() && may_insert) {
    auto ins = insert_rows(cx, t, missing, {}, "ON CONFLICT (" + key + ") DO NOTHING");
    if (!ins) return std::unexpected(ins.error());
    if (inserted) *inserted += static_cast<int>(ins.value().affected());
    cx.report.rows += ins.value().affected();
    have = central_ids(cx.central, select, keys);
  }
  return have;
}

}  // namespace

Status sync_shared_rows(Context& cx) {
  // Stations: a station login cannot add stations (its own was added by `ats central grant`).
  const SyncTable& stations = sync_table("stations");
  auto st = read_local(cx, stations);
  if (!st) return std::unexpected(st.error());
  auto st_ids = map_by_key(cx, stations, st.value(), !cx.station_login, nullptr);
  if (!st_ids) return std::unexpected(st_ids.error());
  for (const auto& r : st.value()) {
    cx.station_names[r.id] = r.row.front().text;
    if (auto it = st_ids.value().find(r.row.front().text); it != st_ids.value().end())
      cx.maps.set("stations", r.id, it->second);
  }

  const SyncTable& lots = sync_table("lots");
  auto lt = read_local(cx, lots);
  if (!lt) return std::unexpected(lt.error());
  auto lt_ids = map_by_key(cx, lots, lt.value(), true, nullptr);
  if (!lt_ids) return std::unexpected(lt_ids.error());
  std::map<std::int64_t, std::string> lot_names;
  for (const auto& r : lt.value()) {
    lot_names[r.id] = r.row.front().text;
    cx.maps.set("lots", r.id, lt_ids.value().at(r.row.front().text));
  }

  // Devices: insert the missing ones, then compare model and lot of every one.
  const SyncTable& devices = sync_table("devices");
  auto dv = read_local(cx, devices);
  if (!dv) return std::unexpected(dv.error());
  auto dv_ids = map_by_key(cx, devices, dv.value(), true, &cx.report.devices_new);
  if (!dv_ids) return std::unexpected(dv_ids.error());
  std::vector<std::string> serials;
  for (const auto& r : dv.value()) serials.push_back(r.row.front().text);
  std::map<std::string, std::pair<std::string, std::optional<std::string>>> central;  // serial → model, lot
  for (std::size_t from = 0; from < serials.size(); from += kKeysPerQuery) {
    std::vector<Param> chunk(serials.begin() + static_cast<std::ptrdiff_t>(from),
                             serials.begin() + static_cast<std::ptrdiff_t>(std::min(serials.size(), from + kKeysPerQuery)));
    auto rows = cx.central.query("SELECT d.serial, d.model, l.name FROM devices d LEFT JOIN lots l ON l.id = d.lot_id "
                                 "WHERE d.serial = ANY($1::text[])",
                                 {array_literal(chunk)});
    if (!rows) return std::unexpected(rows.error());
    for (int i = 0; i < rows.value().size(); ++i)
      central[rows.value().text(i, 0)] = {rows.value().text(i, 1), rows.value().opt_text(i, 2)};
  }
  for (const auto& r : dv.value()) {
    const std::string& serial = r.row[0].text;
    const std::string& model = r.row[1].text;
    const std::optional<std::string> lot =
        r.row[2].null ? std::nullopt : std::optional<std::string>(lot_names[r.row[2].integer]);
    auto it = central.find(serial);
    if (it == central.end()) {
      cx.refused_devices.insert(r.id);
      cx.refuse("device", serial, "not in the central store after inserting it (no INSERT right on devices?)");
      continue;
    }
    cx.maps.set("devices", r.id, dv_ids.value().at(serial));
    const auto& [c_model, c_lot] = it->second;
    std::string why;
    if (!model.empty() && !c_model.empty() && model != c_model)
      why = "same serial with another model: station '" + model + "', central '" + c_model + "'";
    else if (lot && c_lot && *lot != *c_lot)
      why = "same serial in another lot: station '" + *lot + "', central '" + *c_lot + "'";
    if (!why.empty()) {
      cx.refused_devices.insert(r.id);
      cx.refuse("device", serial, why + "; its runs are not synced, nothing overwritten");
    }
  }
  return {};
}

}  // namespace ats::db::central::detail
