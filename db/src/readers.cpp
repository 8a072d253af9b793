// readers.cpp — samples and chamber log readers (see ats/db/readers.hpp).
#include "ats/db/readers.hpp"

#include <algorithm>
#include <limits>

#include "sql_util.hpp"

namespace ats::db {

using detail::in_file;

namespace {
// Per-device reads scan the run's (run_id, seq) range and filter on device_id:
// a run is at most a few hundred thousand rows, and a second index on samples
// cut ingestion throughput by 30-70 % (measured; see docs/schema.md).
constexpr std::string_view kSampleSelect =
    "SELECT run_id, seq, device_id, time_s, cycle, segment, setpoint_c, air_temp_c, fixture_temp_c, "
    "dut_temp_c, position_deg, raw_value, raw_unit FROM samples "
    "WHERE run_id = ?1 AND (?2 IS NULL OR device_id = ?2) ORDER BY seq";

Sample read_sample(const Statement& s) {
  Sample out;
  out.run_id = s.column_int(0);
  out.seq = s.column_int(1);
  out.device_id = s.column_int(2);
  out.time_s = s.column_double(3);
  out.cycle = static_cast<std::int32_t>(s.column_int(4));
  out.segment = static_cast<std::int32_t>(s.column_int(5));
  out.setpoint_c = s.column_optional_double(6).value_or(std::numeric_limits<double>::quiet_NaN());
  out.air_temp_c = s.column_optional_double(7).value_or(std::numeric_limits<double>::quiet_NaN());
  out.fixture_temp_c = s.column_optional_double(8);
  out.dut_temp_c = s.column_optional_double(9);
  out.position_deg = s.column_double(10);
  out.raw_value = s.column_double(11);
  out.raw_unit = s.column_text(12);
  return out;
}
}  // namespace

Status for_each_sample(Database& db, RowId run_id, std::optional<RowId> device_id,
                       const std::function<bool(const Sample&)>& visit) {
  auto st = Statement::prepare(db, kSampleSelect);
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  st.value().bind(2, device_id);
  while (st.value().step_row()) {
    if (!visit(read_sample(st.value()))) return {};
  }
  if (!st.value().status()) return std::unexpected(in_file(db, "read samples", st.value().status().error()));
  return {};
}

Result<std::vector<Sample>> read_samples(Database& db, RowId run_id, std::optional<RowId> device_id) {
  std::vector<Sample> out;
  auto s = for_each_sample(db, run_id, device_id, [&](const Sample& x) {
    out.push_back(x);
    return true;
  });
  if (!s) return std::unexpected(s.error());
  return out;
}

Result<std::int64_t> count_samples(Database& db, RowId run_id) {
  auto st = Statement::prepare(db, "SELECT count(*) FROM samples WHERE run_id = ?");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  if (!st.value().step_row()) return std::unexpected(in_file(db, "count samples", st.value().status().error()));
  return st.value().column_int(0);
}

Result<std::optional<SamplePosition>> last_sample(Database& db, RowId run_id) {
  auto st = Statement::prepare(
      db, "SELECT seq, time_s FROM samples WHERE run_id = ? ORDER BY seq DESC LIMIT 1");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  if (!st.value().step_row()) {
    if (!st.value().status()) return std::unexpected(in_file(db, "last sample", st.value().status().error()));
    return std::optional<SamplePosition>{};
  }
  return std::optional<SamplePosition>{SamplePosition{st.value().column_int(0), st.value().column_double(1)}};
}

Result<RunExtent> run_extent(Database& db, RowId run_id) {
  auto st = Statement::prepare(
      db, "SELECT (SELECT max(time_s) FROM samples WHERE run_id = ?1), "
          "(SELECT max(time_s) FROM chamber_log WHERE run_id = ?1), "
          "(SELECT max(time_s) FROM events WHERE run_id = ?1), "
          "(SELECT count(*) FROM chamber_log WHERE run_id = ?1)");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  if (!st.value().step_row()) return std::unexpected(in_file(db, "run extent", st.value().status().error()));
  RunExtent e;
  e.last_sample_time_s = st.value().column_optional_double(0);
  e.last_chamber_log_s = st.value().column_optional_double(1);
  e.last_event_s = st.value().column_optional_double(2);
  e.chamber_log_rows = st.value().column_int(3);
  st.value().reset();
  auto last = last_sample(db, run_id);
  if (!last) return std::unexpected(last.error());
  e.last_sample = last.value();
  return e;
}

double RunExtent::last_time_s() const {
  double t = 0.0;
  for (const auto& v : {last_sample_time_s, last_chamber_log_s, last_event_s})
    if (v) t = std::max(t, *v);
  return t;
}

Result<std::vector<ChamberLogEntry>> read_chamber_log(Database& db, RowId run_id) {
  return detail::query_rows<ChamberLogEntry>(
      db, "SELECT run_id, time_s, setpoint_c, air_temp_c, product_temp_c FROM chamber_log "
          "WHERE run_id = ? ORDER BY time_s",
      "read chamber log", [&](Statement& s) { s.bind(1, run_id); },
      [](const Statement& s) {
        return ChamberLogEntry{s.column_int(0), s.column_double(1), s.column_optional_double(2),
                               s.column_optional_double(3), s.column_optional_double(4)};
      });
}

}  // namespace ats::db
