// central_trend.cpp — CentralStoreReader::parameter_series: the trend query of
// db/src/trend.cpp in PostgreSQL, with the same selection, order, run numbering and
// not_found messages (the messages name the server instead of the file).
#include "ats/db/central/store_reader.hpp"
#include "ats/db/names.hpp"

#include <unordered_map>

namespace ats::db::central {
namespace {

const char* scope_word(db::TrendScope s) {
  switch (s) {
    case db::TrendScope::device: return "device";
    case db::TrendScope::lot: return "lot";
    case db::TrendScope::station: return "station";
    case db::TrendScope::all: return "store";
  }
  return "?";
}

constexpr const char* kFrom =
    " FROM run_parameters p JOIN devices d ON d.id = p.device_id JOIN runs r ON r.id = p.run_id"
    " LEFT JOIN lots l ON l.id = d.lot_id LEFT JOIN stations st ON st.id = r.station_id";

/// WHERE text and its parameters: name (when with_name), since, key, lot and station filters.
std::pair<std::string, std::vector<Param>> where_clause(const db::TrendQuery& q, bool with_name) {
  std::vector<Param> params;
  std::string w = "true";
  auto add = [&](const std::string& cond, Param value) {
    params.push_back(std::move(value));
    std::string c = cond;
    const std::string n = "$" + std::to_string(params.size());
    for (std::size_t at; (at = c.find('?')) != std::string::npos;) c.replace(at, 1, n);
    w += " AND " + c;
  };
  if (with_name) add("p.name = ?", q.parameter);
  if (q.since_utc) add("r.started_at >= ?::timestamptz", *q.since_utc);
  switch (q.scope) {
    case db::TrendScope::device: add("d.serial = ?", q.key); break;
    case db::TrendScope::lot: add("l.name = ?", q.key); break;
    case db::TrendScope::station: add("st.name = ?", q.key); break;
    case db::TrendScope::all: break;
  }
  if (!q.lot_filter.empty()) add("l.name = ?", q.lot_filter);
  if (!q.station_filter.empty()) add("st.name = ?", q.station_filter);
  return {w, params};
}

}  // namespace

db::Result<std::vector<db::TrendPoint>> CentralStoreReader::parameter_series(const db::TrendQuery& q) {
  if (q.parameter.empty())
    return std::unexpected(db::Error{db::ErrorCode::invalid_argument, "trend query: empty parameter name"});
  if (q.scope != db::TrendScope::all) {
    if (q.key.empty())
      return std::unexpected(db::Error{db::ErrorCode::invalid_argument,
                                       std::string("trend query: empty ") + scope_word(q.scope) + " name"});
    const char* sql = q.scope == db::TrendScope::device ? "SELECT 1 FROM devices WHERE serial = $1"
                      : q.scope == db::TrendScope::lot  ? "SELECT 1 FROM lots WHERE name = $1"
                                                        : "SELECT 1 FROM stations WHERE name = $1";
    auto k = run(sql, {q.key});
    if (!k) return std::unexpected(k.error());
    if (k.value().size() == 0) {
      auto stored = run(q.scope == db::TrendScope::device ? "SELECT serial FROM devices ORDER BY serial COLLATE \"C\""
                        : q.scope == db::TrendScope::lot  ? "SELECT name FROM lots ORDER BY name COLLATE \"C\""
                                                          : "SELECT name FROM stations ORDER BY name COLLATE \"C\"",
                        {});
      std::vector<std::string> names;
      if (stored)
        for (int i = 0; i < stored.value().size(); ++i) names.push_back(stored.value().text(i, 0));
      return std::unexpected(
          db::Error{db::ErrorCode::not_found, db::not_found_message(scope_word(q.scope), q.key, name(), names)});
    }
  }
  auto [where, params] = where_clause(q, true);
  auto r = run("SELECT r.id, r.guid::text, d.id, d.serial, d.model, coalesce(l.name, ''), coalesce(st.name, ''),"
               " ats_iso(r.started_at), p.value, p.sigma, p.unit" +
                   std::string(kFrom) + " WHERE " + where + " ORDER BY r.started_at, r.id, d.serial COLLATE \"C\"",
               params);
  if (!r) return std::unexpected(r.error());
  std::vector<db::TrendPoint> points;
  std::unordered_map<db::RowId, int> index_of_device;
  const Rows& x = r.value();
  points.reserve(static_cast<std::size_t>(x.size()));
  for (int i = 0; i < x.size(); ++i) {
    db::TrendPoint p;
    p.run_id = x.integer(i, 0);
    p.guid = x.text(i, 1);
    p.device_id = x.integer(i, 2);
    p.serial = x.text(i, 3);
    p.model = x.text(i, 4);
    p.lot = x.text(i, 5);
    p.station = x.text(i, 6);
    p.started_at_utc = x.text(i, 7);
    p.value = x.real(i, 8);
    p.sigma = x.opt_real(i, 9);
    p.unit = x.text(i, 10);
    p.device_run_index = ++index_of_device[p.device_id];
    points.push_back(std::move(p));
  }
  if (!points.empty()) return points;
  // Distinguish "no such parameter here" (an error) from "nothing since DATE".
  db::TrendQuery any_time = q;
  any_time.since_utc.reset();
  auto [w2, p2] = where_clause(any_time, false);
  auto names = run("SELECT DISTINCT p.name COLLATE \"C\"" + std::string(kFrom) + " WHERE " + w2 + " ORDER BY 1", p2);
  if (!names) return std::unexpected(names.error());
  std::vector<std::string> available;
  bool known = false;
  for (int i = 0; i < names.value().size(); ++i) {
    available.push_back(names.value().text(i, 0));
    known = known || available.back() == q.parameter;
  }
  if (!known)
    return std::unexpected(db::Error{db::ErrorCode::not_found,
                                     db::parameter_not_found_message(q.parameter, scope_word(q.scope), q.key, name(),
                                                                     available)});
  return points;
}

}  // namespace ats::db::central
