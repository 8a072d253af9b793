// history.cpp — the runs list with its filters (history.hpp).
#include "ats/station/serve/history.hpp"

#include "ats/db/statement.hpp"
#include "ats/db/bind_all.hpp"

#include <algorithm>
#include <array>
#include <filesystem>

namespace ats::station::serve {

using nlohmann::json;

namespace {

db::Error bad(std::string message) { return {db::ErrorCode::invalid_argument, std::move(message)}; }

/// "YYYY-MM-DD" with a month 01…12 and a day that exists in it.
bool is_date(const std::string& s) {
  if (s.size() != 10 || s[4] != '-' || s[7] != '-') return false;
  for (std::size_t i : {0, 1, 2, 3, 5, 6, 8, 9})
    if (s[i] < '0' || s[i] > '9') return false;
  const int y = std::stoi(s.substr(0, 4)), m = std::stoi(s.substr(5, 2)), d = std::stoi(s.substr(8, 2));
  if (m < 1 || m > 12 || d < 1) return false;
  static constexpr std::array<int, 12> kDays{31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return d <= (m == 2 && !leap ? 28 : kDays[static_cast<std::size_t>(m - 1)]);
}

constexpr const char* kRunsSql = R"SQL(
SELECT r.id, r.guid, coalesce(s.name, ''), r.operator, r.plan_path, r.status, r.started_at,
       coalesce(r.ended_at, ''), coalesce(r.source, 'station'),
       (SELECT group_concat(serial, ' ') FROM (SELECT d.serial FROM run_devices rd JOIN devices d ON d.id = rd.device_id
                                               WHERE rd.run_id = r.id ORDER BY rd.slot, d.serial)),
       (SELECT group_concat(DISTINCT l.name) FROM run_devices rd JOIN devices d ON d.id = rd.device_id
                                                JOIN lots l ON l.id = d.lot_id WHERE rd.run_id = r.id),
       (SELECT count(*) FROM events e WHERE e.run_id = r.id AND e.message LIKE 'verdict PASS %'),
       (SELECT count(*) FROM events e WHERE e.run_id = r.id AND e.message LIKE 'verdict FAIL %'),
       (SELECT count(*) FROM events e WHERE e.run_id = r.id AND e.message LIKE 'verdict INCONCLUSIVE %')
FROM runs r LEFT JOIN stations s ON s.id = r.station_id
WHERE (?1 = '' OR r.status = ?1)
  AND (?2 = '' OR instr(r.plan_path, ?2) > 0)
  AND (?3 = '' OR EXISTS (SELECT 1 FROM run_devices rd JOIN devices d ON d.id = rd.device_id
                          WHERE rd.run_id = r.id AND instr(d.serial, ?3) > 0))
  AND (?4 = '' OR EXISTS (SELECT 1 FROM run_devices rd JOIN devices d ON d.id = rd.device_id
                          JOIN lots l ON l.id = d.lot_id WHERE rd.run_id = r.id AND instr(l.name, ?4) > 0))
  AND (?5 = '' OR substr(r.started_at, 1, 10) >= ?5)
  AND (?6 = '' OR substr(r.started_at, 1, 10) <= ?6)
ORDER BY r.started_at DESC, r.id DESC
LIMIT ?7
)SQL";

}  // namespace

db::Result<json> list_runs_json(db::Database& db, const RunFilter& f) {
  static constexpr std::array<const char*, 4> kStatus{"running", "completed", "aborted", "interrupted"};
  if (!f.status.empty() && std::find(kStatus.begin(), kStatus.end(), f.status) == kStatus.end())
    return std::unexpected(bad("status '" + f.status + "': expected running, completed, aborted or interrupted"));
  if (!f.from_date.empty() && !is_date(f.from_date))
    return std::unexpected(bad("from '" + f.from_date + "': expected a date YYYY-MM-DD"));
  if (!f.to_date.empty() && !is_date(f.to_date))
    return std::unexpected(bad("to '" + f.to_date + "': expected a date YYYY-MM-DD"));
  if (f.limit < 1 || f.limit > 1000)
    return std::unexpected(bad("limit " + std::to_string(f.limit) + ": expected 1…1000"));
  auto st = db::Statement::prepare(db, kRunsSql);
  if (!st) return std::unexpected(st.error());
  db::Statement& q = st.value();
  db::bind_all(q, f.status, f.plan, f.serial, f.lot, f.from_date, f.to_date, f.limit);
  json runs = json::array();
  while (q.step_row()) {
    const std::string plan_path = q.column_text(4);
    runs.push_back({{"run_id", q.column_int(0)},
                    {"guid", q.column_text(1)},
                    {"station", q.column_text(2)},
                    {"operator", q.column_text(3)},
                    {"plan_path", plan_path},
                    {"plan", std::filesystem::path(plan_path).filename().string()},
                    {"status", q.column_text(5)},
                    {"started_at", q.column_text(6)},
                    {"ended_at", q.column_text(7)},
                    {"source", q.column_text(8)},
                    {"serials", q.column_text(9)},
                    {"lots", q.column_text(10)},
                    {"verdicts", {{"pass", q.column_int(11)}, {"fail", q.column_int(12)}, {"inconclusive", q.column_int(13)}}}});
  }
  if (!q.status()) return std::unexpected(q.status().error());
  return json{{"runs", runs}, {"limit", f.limit}, {"truncated", runs.size() == static_cast<std::size_t>(f.limit)}};
}

}  // namespace ats::station::serve
