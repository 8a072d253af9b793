#include "ats/station/run/run_db.hpp"

#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"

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
  if (!last) return p;
  p.next_sample = static_cast<std::uint64_t>(last->seq / static_cast<std::int64_t>(per_sample)) + 1;
  p.segment_index = last->cycle * per_cycle + last->segment;
  p.segment_elapsed_s = last->time_s - segment_first_s;
  p.samples_before = ticks;
  return p;
}

}  // namespace ats::station
