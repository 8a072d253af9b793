#include "ats/station/serve/run_tail.hpp"

#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"

#include <cmath>

namespace ats::station::serve {

namespace {

template <class Row, class Fill>
db::Status read_rows(db::Database& db, const char* sql, db::RowId run_id, auto after, std::size_t max_rows,
                     std::vector<Row>& out, bool& more, Fill fill) {
  auto st = db::Statement::prepare(db, sql);
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  st.value().bind(2, after);
  st.value().bind(3, static_cast<std::int64_t>(max_rows) + 1);
  while (st.value().step_row()) {
    if (out.size() == max_rows) {
      more = true;
      break;
    }
    out.push_back(fill(st.value()));
  }
  return st.value().status();
}

}  // namespace

db::Result<RunDelta> RunTail::poll(db::Database& db, std::size_t max_rows) {
  auto run = db::find_run(db, run_id_);
  if (!run) return std::unexpected(run.error());
  RunDelta d;
  d.status = run.value().status;
  // Events first: a state change is committed at once, the samples of the same
  // moment up to a second later, so a reader meets the state before its samples.
  auto ev = read_rows<db::EventRecord>(
      db, "SELECT id, time_s, kind, message, coalesce(detail_json, ''), created_at FROM events "
          "WHERE run_id = ?1 AND id > ?2 ORDER BY id LIMIT ?3",
      run_id_, event_id_, max_rows, d.events, d.more, [&](const db::Statement& s) {
        db::EventRecord e;
        e.id = s.column_int(0);
        e.run_id = run_id_;
        e.time_s = s.column_double(1);
        e.kind = db::parse_event_kind(s.column_text(2)).value_or(db::EventKind::info);
        e.message = s.column_text(3);
        e.detail_json = s.column_text(4);
        e.created_at_utc = s.column_text(5);
        return e;
      });
  if (!ev) return std::unexpected(ev.error());
  auto sm = read_rows<db::Sample>(
      db, "SELECT seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, fixture_temp_c, dut_temp_c, "
          "position_deg, raw_value, raw_unit FROM samples WHERE run_id = ?1 AND seq > ?2 ORDER BY seq LIMIT ?3",
      run_id_, sample_seq_, max_rows, d.samples, d.more, [&](const db::Statement& s) {
        db::Sample r;
        r.run_id = run_id_;
        r.seq = s.column_int(0);
        r.device_id = s.column_int(1);
        r.time_s = s.column_double(2);
        r.cycle = static_cast<std::int32_t>(s.column_int(3));
        r.segment = static_cast<std::int32_t>(s.column_int(4));
        r.setpoint_c = s.column_optional_double(5).value_or(NAN);
        r.air_temp_c = s.column_optional_double(6).value_or(NAN);
        r.fixture_temp_c = s.column_optional_double(7);
        r.dut_temp_c = s.column_optional_double(8);
        r.position_deg = s.column_double(9);
        r.raw_value = s.column_double(10);
        r.raw_unit = s.column_text(11);
        return r;
      });
  if (!sm) return std::unexpected(sm.error());
  auto ch = read_rows<db::ChamberLogEntry>(
      db, "SELECT time_s, setpoint_c, air_temp_c, product_temp_c FROM chamber_log "
          "WHERE run_id = ?1 AND time_s > ?2 ORDER BY time_s LIMIT ?3",
      run_id_, chamber_time_s_.value_or(-1e300), max_rows, d.chamber, d.more, [&](const db::Statement& s) {
        db::ChamberLogEntry c;
        c.run_id = run_id_;
        c.time_s = s.column_double(0);
        c.setpoint_c = s.column_optional_double(1);
        c.air_temp_c = s.column_optional_double(2);
        c.product_temp_c = s.column_optional_double(3);
        return c;
      });
  if (!ch) return std::unexpected(ch.error());
  if (!d.events.empty()) event_id_ = d.events.back().id;
  if (!d.samples.empty()) sample_seq_ = d.samples.back().seq;
  if (!d.chamber.empty()) chamber_time_s_ = d.chamber.back().time_s;
  return d;
}

}  // namespace ats::station::serve
