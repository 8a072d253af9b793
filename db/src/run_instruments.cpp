// run_instruments.cpp — rows of run_instruments (see ats/db/run_instruments.hpp).
#include "ats/db/run_instruments.hpp"

#include "ats/db/statement.hpp"
#include "sql_util.hpp"

#include <algorithm>
#include <array>
#include <string_view>

namespace ats::db {
namespace {

constexpr std::array<std::string_view, 3> kRoles{"chamber", "scanner", "positioner"};
constexpr std::array<std::string_view, 3> kMatches{"serial", "role", "none"};
constexpr std::array<std::string_view, 3> kCalibrations{"ok", "expired", "unknown"};

template <std::size_t N>
bool one_of(const std::array<std::string_view, N>& values, std::string_view v) {
  return std::find(values.begin(), values.end(), v) != values.end();
}

void bind_optional(Statement& st, int i, const std::optional<std::string>& v) {
  if (v) st.bind(i, *v);
  else st.bind_null(i);
}

std::optional<std::string> optional_text(const Statement& st, int col) {
  if (st.column_is_null(col)) return std::nullopt;
  return st.column_text(col);
}

}  // namespace

Result<RowId> add_run_instrument(Database& db, const RunInstrument& row) {
  auto bad = [&](const std::string& what) -> Result<RowId> {
    return std::unexpected(Error{ErrorCode::invalid_argument, db.path().string() + ": run_instruments: " + what});
  };
  if (!one_of(kRoles, row.role)) return bad("role '" + row.role + "' is not chamber, scanner or positioner");
  if (!one_of(kMatches, row.matched_by)) return bad("matched_by '" + row.matched_by + "' is not serial, role or none");
  if (!one_of(kCalibrations, row.calibration))
    return bad("calibration '" + row.calibration + "' is not ok, expired or unknown");
  if (row.provides_json && !detail::json_valid(db, *row.provides_json))
    return bad("provides is not valid JSON: " + row.provides_json->substr(0, 80));
  auto st = Statement::prepare(
      db, "INSERT INTO run_instruments(run_id, role, endpoint, identity, serial, asset, asset_serial, "
          "calibration_due, provides, matched_by, calibration, expired_allowed, time_s, recorded_at) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
  if (!st) return std::unexpected(st.error());
  Statement& s = st.value();
  s.bind(1, row.run_id);
  s.bind(2, row.role);
  s.bind(3, row.endpoint);
  s.bind(4, row.identity);
  bind_optional(s, 5, row.serial);
  bind_optional(s, 6, row.asset);
  bind_optional(s, 7, row.asset_serial);
  bind_optional(s, 8, row.calibration_due);
  bind_optional(s, 9, row.provides_json);
  s.bind(10, row.matched_by);
  s.bind(11, row.calibration);
  s.bind(12, row.expired_allowed ? 1 : 0);
  s.bind(13, row.time_s);
  s.bind(14, row.recorded_at_utc.empty() ? utc_now_iso8601() : row.recorded_at_utc);
  if (!s.step_row())
    return std::unexpected(detail::in_file(db, "add instrument to run " + std::to_string(row.run_id), s.status().error()));
  return s.column_int(0);
}

Result<std::vector<RunInstrument>> run_instruments_for_run(Database& db, RowId run_id) {
  auto st = Statement::prepare(
      db, "SELECT id, run_id, role, endpoint, identity, serial, asset, asset_serial, calibration_due, provides, "
          "matched_by, calibration, expired_allowed, time_s, recorded_at FROM run_instruments WHERE run_id = ? ORDER BY id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  std::vector<RunInstrument> out;
  while (st.value().step_row()) {
    const Statement& s = st.value();
    RunInstrument r;
    r.id = s.column_int(0);
    r.run_id = s.column_int(1);
    r.role = s.column_text(2);
    r.endpoint = s.column_text(3);
    r.identity = s.column_text(4);
    r.serial = optional_text(s, 5);
    r.asset = optional_text(s, 6);
    r.asset_serial = optional_text(s, 7);
    r.calibration_due = optional_text(s, 8);
    r.provides_json = optional_text(s, 9);
    r.matched_by = s.column_text(10);
    r.calibration = s.column_text(11);
    r.expired_allowed = s.column_int(12) != 0;
    r.time_s = s.column_double(13);
    r.recorded_at_utc = s.column_text(14);
    out.push_back(std::move(r));
  }
  if (!st.value().status()) return std::unexpected(detail::in_file(db, "read run_instruments", st.value().status().error()));
  return out;
}

}  // namespace ats::db
