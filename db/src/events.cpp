// events.cpp — run events (state changes, faults, operator actions, training).
#include "ats/db/repository.hpp"

#include "sql_util.hpp"

namespace ats::db {

using detail::in_file;
using detail::query_rows;

Result<RowId> add_event(Database& db, const NewEvent& event) {
  if (!event.detail_json.empty() && !detail::json_valid(db, event.detail_json)) {
    return std::unexpected(Error{ErrorCode::invalid_argument,
                                 db.path().string() + ": events.detail_json is not valid JSON: " +
                                     event.detail_json.substr(0, 80)});
  }
  auto st = Statement::prepare(
      db, "INSERT INTO events(run_id, time_s, kind, message, detail_json, created_at) "
          "VALUES (?, ?, ?, ?, ?, ?) RETURNING id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, event.run_id);
  st.value().bind(2, event.time_s);
  st.value().bind(3, to_string(event.kind));
  st.value().bind(4, event.message);
  if (event.detail_json.empty()) st.value().bind_null(5);
  else st.value().bind(5, event.detail_json);
  st.value().bind(6, utc_now_iso8601());
  if (!st.value().step_row()) {
    return std::unexpected(in_file(db, "add event to run " + std::to_string(event.run_id), st.value().status().error()));
  }
  return st.value().column_int(0);
}

Result<std::vector<EventRecord>> events_for_run(Database& db, RowId run_id) {
  return query_rows<EventRecord>(
      db, "SELECT id, run_id, time_s, kind, message, coalesce(detail_json, ''), created_at "
          "FROM events WHERE run_id = ? ORDER BY time_s, id",
      "read events", [&](Statement& s) { s.bind(1, run_id); },
      [](const Statement& s) {
        return EventRecord{s.column_int(0), s.column_int(1), s.column_double(2),
                           parse_event_kind(s.column_text(3)).value_or(EventKind::info),
                           s.column_text(4), s.column_text(5), s.column_text(6)};
      });
}

}  // namespace ats::db
