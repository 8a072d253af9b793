// sync_loads.cpp — phase 6 of a sync: the firmware loads of the station (firmware_loads,
// written by reports/loader/ats_load.py --db), each recognised by its guid.
#include "sync_context.hpp"

namespace ats::db::central::detail {

Status sync_firmware_loads(Context& cx) {
  const SyncTable& t = sync_table("firmware_loads");
  std::vector<Row> rows;
  auto s = for_each_local(cx.local, "SELECT " + column_list(t) + " FROM firmware_loads ORDER BY id", {},
                          [&](const db::Statement& st) -> Status {
                            rows.push_back(read_row(st, t));
                            return {};
                          });
  if (!s) return s;
  if (rows.empty()) return {};
  if (auto b = cx.central.begin(); !b) return b;
  // A load already central (same guid) is left as it is: loads are never changed once written.
  auto ins = insert_rows(cx, t, rows, {}, "ON CONFLICT (guid) DO NOTHING");
  if (!ins) return roll_back_and_refuse(cx, ins.error(), "firmware loads", std::to_string(rows.size()) + " load(s)");
  if (auto c = cx.central.commit(); !c) return c;
  const auto added = static_cast<int>(ins.value().affected());
  cx.report.loads_new += added;
  cx.report.loads_present += static_cast<int>(rows.size()) - added;
  cx.report.rows += added;
  return {};
}

}  // namespace ats::db::central::detail
