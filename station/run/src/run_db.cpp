#include "ats/station/run/run_db.hpp"

#include "ats/db/leases.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

namespace ats::station {

std::size_t readings_per_sample(const Plan& plan) {
  std::size_t r = 0;
  for (const auto& d : plan.devices) r += d.positions_deg.size();
  return r;
}

DbRunRecorder::DbRunRecorder(const Plan& plan, db::Database& db, db::SampleWriter& writer, db::RowId run_id,
                             std::vector<db::RowId> device_ids)
    : plan_(plan),
      db_(db),
      writer_(writer),
      run_id_(run_id),
      device_ids_(std::move(device_ids)),
      per_sample_(std::max<std::size_t>(1, readings_per_sample(plan))) {}

void DbRunRecorder::record_sample(const RunSample& s) {
  batch_.clear();
  for (std::size_t j = 0; j < s.readings.size(); ++j) {
    const DeviceSampleReading& r = s.readings[j];
    if (!r.volts) continue;
    db::Sample row;
    row.run_id = run_id_;
    row.device_id = device_ids_.at(static_cast<std::size_t>(r.device_index));
    row.seq = static_cast<std::int64_t>(s.seq * per_sample_ + j);
    row.time_s = s.time_s;
    row.cycle = std::max(0, s.cycle - 1);
    row.segment = std::max(0, s.segment - 1);
    row.setpoint_c = s.setpoint_c.value_or(NAN);
    row.air_temp_c = s.air_temp_c.value_or(NAN);
    row.fixture_temp_c = s.fixture_temp_c;
    if (plan_.devices[static_cast<std::size_t>(r.device_index)].temp_channel) row.dut_temp_c = r.temp_c;
    row.position_deg = r.position_deg;
    row.raw_value = *r.volts;
    row.raw_unit = "V";
    batch_.push_back(row);
  }
  if (!batch_.empty()) writer_.push(std::span<const db::Sample>(batch_));
  db::ChamberLogEntry log;
  log.run_id = run_id_;
  log.time_s = s.time_s;
  log.setpoint_c = s.setpoint_c;
  log.air_temp_c = s.air_temp_c;
  log.product_temp_c = s.fixture_temp_c;
  writer_.push(log);
}

void DbRunRecorder::record_event(double time_s, db::EventKind kind, std::string_view message,
                                 std::string_view detail_json) {
  db::NewEvent e;
  e.run_id = run_id_;
  e.time_s = time_s;
  e.kind = kind;
  e.message = std::string(message);
  e.detail_json = std::string(detail_json);
  auto r = db::add_event(db_, e);
  if (!r && !first_error_) first_error_ = r.error().message;
}

thermal::Status DbRunRecorder::record_status(RunState state, std::string_view) {
  const db::RunStatus status = run_status_for(state);
  if (last_status_ == status) return {};
  if (auto st = db::set_run_status(db_, run_id_, status); !st)
    return thermal::fatal(st.error().message);
  last_status_ = status;
  return {};
}

thermal::Status DbRunRecorder::flush() {
  if (auto st = writer_.flush(); !st) return thermal::fatal(st.error().message);
  return {};
}

db::Result<std::vector<db::RowId>> register_run_devices(db::Database& db, db::RowId run_id, const Plan& plan) {
  std::vector<db::RowId> ids;
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    const DeviceSpec& d = plan.devices[i];
    auto id = db::upsert_device(db, db::DeviceInfo{d.serial, d.model, d.lot});
    if (!id) return std::unexpected(id.error());
    db::RunDevice rd;
    rd.run_id = run_id;
    rd.device_id = id.value();
    rd.slot = static_cast<std::int64_t>(i + 1);
    rd.channel = d.output_channel;
    rd.load_ohm = d.load_ohm;
    if (auto st = db::add_run_device(db, rd); !st) return std::unexpected(st.error());
    ids.push_back(id.value());
  }
  return ids;
}

db::Result<ResumePoint> load_resume_point(db::Database& db, db::RowId run_id, const Plan& plan,
                                          const std::vector<db::RowId>& device_ids) {
  ResumePoint p;
  p.prior.resize(plan.devices.size());
  std::map<db::RowId, std::size_t> index_of;
  for (std::size_t i = 0; i < device_ids.size(); ++i) index_of[device_ids[i]] = i;
  const std::size_t per_sample = std::max<std::size_t>(1, readings_per_sample(plan));
  const int per_cycle = static_cast<int>(plan.profile.segments.size());

  std::optional<db::Sample> last;
  double segment_first_s = 0.0;
  std::uint64_t ticks = 0;
  std::int64_t last_tick = -1;
  auto st = db::for_each_sample(db, run_id, std::nullopt, [&](const db::Sample& s) {
    if (!last || s.cycle != last->cycle || s.segment != last->segment) segment_first_s = s.time_s;
    const auto k = s.seq / static_cast<std::int64_t>(per_sample);
    if (k != last_tick) {
      ++ticks;
      last_tick = k;
    }
    auto it = index_of.find(s.device_id);
    if (it != index_of.end()) {
      const DeviceSpec& d = plan.devices[it->second];
      DeviceReading r;
      r.a_i_g = gravity_at_angle(s.position_deg).a_i_g;
      r.output_ma = d.load_ohm > 0.0 ? s.raw_value / d.load_ohm * 1000.0 : NAN;
      r.temp_c = s.dut_temp_c ? *s.dut_temp_c : s.fixture_temp_c.value_or(NAN);
      r.valid = std::isfinite(r.output_ma) && std::isfinite(r.temp_c);
      p.prior[it->second].readings.push_back(r);
    }
    last = s;
    return true;
  });
  if (!st) return std::unexpected(st.error());

  // Samples taken without readings (a lost scanner) still wrote their
  // chamber_log row: the grid continues after the later of the two.
  auto extent = db::run_extent(db, run_id);
  if (!extent) return std::unexpected(extent.error());
  std::optional<std::int64_t> last_k;
  if (last) last_k = last->seq / static_cast<std::int64_t>(per_sample);
  if (extent.value().last_chamber_log_s)
    last_k = std::max(last_k.value_or(0), static_cast<std::int64_t>(std::llround(*extent.value().last_chamber_log_s / plan.interval_s)));
  if (last_k) p.next_sample = static_cast<std::uint64_t>(*last_k) + 1;
  p.samples_before = std::max<std::uint64_t>(ticks, static_cast<std::uint64_t>(extent.value().chamber_log_rows));

  auto sessions = db::run_sessions(db, run_id);
  if (!sessions) return std::unexpected(sessions.error());
  for (const auto& s : sessions.value()) p.gap_samples += static_cast<std::uint64_t>(std::max<std::int64_t>(0, s.axis.skipped_samples));

  // Was an operator pause in force? The last state event says (engine.hpp).
  auto events = db::events_for_run(db, run_id);
  if (!events) return std::unexpected(events.error());
  for (auto it = events.value().rbegin(); it != events.value().rend(); ++it) {
    if (it->kind != db::EventKind::state || it->detail_json.empty()) continue;
    const auto j = nlohmann::json::parse(it->detail_json, nullptr, false);
    if (j.is_object() && j.contains("operator_pause") && j["operator_pause"].is_boolean()) {
      p.paused = j["operator_pause"].get<bool>();
      break;
    }
  }

  if (!last) return p;
  p.segment_index = last->cycle * per_cycle + last->segment;
  p.segment_elapsed_s = last->time_s - segment_first_s;
  return p;
}

db::Result<std::string> stored_chamber_endpoint(db::Database& db, db::RowId run_id) {
  auto sessions = db::run_sessions(db, run_id);
  if (!sessions) return std::unexpected(sessions.error());
  for (auto it = sessions.value().rbegin(); it != sessions.value().rend(); ++it)
    if (!it->axis.chamber_endpoint.empty()) return it->axis.chamber_endpoint;
  return std::string();
}

db::Result<ResumePlan> plan_resume(db::Database& db, db::RowId run_id, const Plan& plan,
                                   const std::vector<db::RowId>& device_ids, int this_session, const std::string& clock,
                                   double clock_now_s, double unix_now_s) {
  ResumePlan out;
  auto point = load_resume_point(db, run_id, plan, device_ids);
  if (!point) return std::unexpected(point.error());
  out.point = std::move(point).value();
  auto extent = db::run_extent(db, run_id);
  if (!extent) return std::unexpected(extent.error());
  auto sessions = db::run_sessions(db, run_id);
  if (!sessions) return std::unexpected(sessions.error());

  TimeAxisInput in;
  const db::RunSession* last = nullptr;  // the session before this one
  for (const auto& s : sessions.value())
    if (s.session < this_session) last = &s;
  if (last) {
    const db::RunSession& s = *last;
    out.last_session = s;
    PriorSession prior;
    prior.clock = s.axis.clock;
    prior.epoch_clock_s = s.axis.epoch_clock_s;
    prior.epoch_unix_s = s.axis.epoch_unix_s;
    prior.heartbeat_time_s = s.heartbeat_time_s;
    prior.heartbeat_unix_s = db::parse_utc_iso8601(s.heartbeat_at_utc);
    in.last = prior;
  }
  in.last_stored_s = extent.value().last_time_s();
  if (out.point.next_sample > 0) in.last_k = static_cast<std::int64_t>(out.point.next_sample) - 1;
  in.interval_s = plan.interval_s;
  in.clock = clock;
  in.clock_now_s = clock_now_s;
  in.unix_now_s = unix_now_s;
  out.axis = continue_time_axis(in);
  out.point.next_sample = out.axis.next_k;
  out.point.gap_samples += out.axis.skipped;
  return out;
}

}  // namespace ats::station
