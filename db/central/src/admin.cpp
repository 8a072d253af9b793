// admin.cpp — logins and roles, and the store's summary (see ats/db/central/admin.hpp).
#include "ats/db/central/admin.hpp"

#include "ats/db/central/migrations.hpp"

namespace ats::db::central {
namespace {

const char* group_of(LoginRole r) {
  switch (r) {
    case LoginRole::station: return "ats_station";
    case LoginRole::engineer: return "ats_engineer";
    case LoginRole::exporter: return "ats_exporter";
  }
  return "ats_engineer";
}

/// Run the statement the server formats (identifiers quoted by format('%I')), if any.
Status exec_formatted(Connection& c, const std::string& format_sql, const std::vector<Param>& params) {
  auto sql = c.query(format_sql, params);
  if (!sql) return std::unexpected(sql.error());
  for (int i = 0; i < sql.value().size(); ++i)
    if (auto s = c.exec(sql.value().text(i, 0)); !s) return s;
  return {};
}

}  // namespace

Status grant_login(Connection& c, std::string_view login, LoginRole role, std::string_view station) {
  if (login.empty()) return std::unexpected(Error{ErrorCode::invalid_argument, "grant: empty login name", {}});
  if (role == LoginRole::station && station.empty())
    return std::unexpected(Error{ErrorCode::invalid_argument, "grant: a station login needs --station NAME", {}});
  if (auto s = require_schema(c); !s) return s;
  const std::string l(login);
  if (auto s = c.begin(); !s) return s;
  auto fail = [&](Error e) -> Status {
    c.rollback();
    e.message = "grant " + l + ": " + e.message;
    return std::unexpected(std::move(e));
  };
  if (auto s = exec_formatted(c, "SELECT format('CREATE ROLE %I LOGIN', $1::text) "
                                 "WHERE NOT EXISTS (SELECT FROM pg_roles WHERE rolname = $1::text)",
                              {l});
      !s)
    return fail(s.error());
  if (auto s = exec_formatted(c, "SELECT format('GRANT %I TO %I', $1::text, $2::text)", {std::string(group_of(role)), l}); !s)
    return fail(s.error());
  if (role == LoginRole::station) {
    auto st = c.query("INSERT INTO stations (name) VALUES ($1) ON CONFLICT (name) DO NOTHING", {std::string(station)});
    if (!st) return fail(st.error());
    auto map = c.query("INSERT INTO station_logins (login, station_id) SELECT $1::name, id FROM stations WHERE name = $2::text "
                       "ON CONFLICT (login) DO UPDATE SET station_id = excluded.station_id, granted_at = now()",
                       {l, std::string(station)});
    if (!map) return fail(map.error());
  }
  if (auto s = c.commit(); !s) return fail(s.error());
  return {};
}

Result<CentralSummary> summarize(Connection& c) {
  CentralSummary out;
  auto v = schema_version(c);
  if (!v) return std::unexpected(v.error());
  out.schema_version = v.value();
  if (out.schema_version == 0) return out;
  for (const char* t : {"stations", "lots", "devices", "runs", "run_devices", "samples", "chamber_log", "events", "fits",
                        "fit_runs", "coefficient_sets", "run_parameters", "run_instruments", "firmware_loads"}) {
    auto n = c.query(std::string("SELECT count(*) FROM ") + t);
    if (!n) return std::unexpected(n.error());
    out.counts.emplace_back(t, n.value().integer(0, 0));
  }
  // Through the parent: partitions belong to the store's owner, the parent's SELECT right is what readers have.
  auto parts = c.query("SELECT c.relname, coalesce(n.rows, 0) FROM pg_inherits i JOIN pg_class c ON c.oid = i.inhrelid "
                       "LEFT JOIN (SELECT tableoid, count(*) AS rows FROM samples GROUP BY tableoid) n ON n.tableoid = c.oid "
                       "WHERE i.inhparent = 'samples'::regclass ORDER BY c.relname");
  if (!parts) return std::unexpected(parts.error());
  for (int i = 0; i < parts.value().size(); ++i)
    out.sample_partitions.emplace_back(parts.value().text(i, 0), parts.value().integer(i, 1));
  auto logins = c.query("SELECT l.login, s.name FROM station_logins l JOIN stations s ON s.id = l.station_id ORDER BY 1");
  if (!logins) return std::unexpected(logins.error());
  for (int i = 0; i < logins.value().size(); ++i)
    out.station_logins.emplace_back(logins.value().text(i, 0), logins.value().text(i, 1));
  return out;
}

}  // namespace ats::db::central
