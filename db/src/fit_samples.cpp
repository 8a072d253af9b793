// fit_samples.cpp — samples in physical units for the fit (see ats/db/fit_samples.hpp).
#include "ats/db/fit_samples.hpp"
#include "ats/db/names.hpp"

#include "sql_util.hpp"

#include <cmath>
#include <numbers>

namespace ats::db {

using detail::in_file;
using detail::query_rows;

namespace {

// One range scan of the run's primary key; the device filter is optional (?2 NULL = all).
constexpr std::string_view kSelect =
    "SELECT seq, device_id, time_s, cycle, segment, fixture_temp_c, dut_temp_c, position_deg, "
    "raw_value, raw_unit, input_g, pendulous_g, output_axis_g FROM samples "
    "WHERE run_id = ?1 AND (?2 IS NULL OR device_id = ?2) ORDER BY seq";

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Factor from raw_unit to mA, and whether the load resistor divides it.
struct UnitRule {
  double to_ma = 0.0;
  bool needs_load = false;
};

std::optional<UnitRule> unit_rule(const std::string& unit) {
  if (unit == "V") return UnitRule{1000.0, true};  // mA = V / Ω · 1000
  if (unit == "mV") return UnitRule{1.0, true};    // mA = mV / Ω
  if (unit == "mA") return UnitRule{1.0, false};
  if (unit == "A") return UnitRule{1000.0, false};
  if (unit == "uA") return UnitRule{1e-3, false};
  return std::nullopt;
}

struct DeviceRow {
  RowId device_id;
  std::optional<double> load_ohm;
};

Result<std::vector<DeviceRow>> run_device_rows(Database& db, RowId run_id) {
  return query_rows<DeviceRow>(
      db, "SELECT device_id, load_ohm FROM run_devices WHERE run_id = ? ORDER BY device_id", "read run_devices",
      [&](Statement& s) { s.bind(1, run_id); },
      [](const Statement& s) { return DeviceRow{s.column_int(0), s.column_optional_double(1)}; });
}

Status scan(Database& db, RowId run_id, std::optional<RowId> device_id, std::map<RowId, DeviceRunSamples>& out,
            const std::map<RowId, std::optional<double>>& load_ohm) {
  auto st = Statement::prepare(db, kSelect);
  if (!st) return std::unexpected(st.error());
  Statement& s = st.value();
  s.bind(1, run_id);
  s.bind(2, device_id);
  std::string last_unit;
  std::optional<UnitRule> rule;
  const std::string where = db.path().string() + ": run " + std::to_string(run_id);
  while (s.step_row()) {
    const RowId dev = s.column_int(1);
    auto it = out.find(dev);
    if (it == out.end()) continue;  // a sample of a device not in run_devices: not ours to fit
    const std::int64_t seq = s.column_int(0);
    const std::string unit = s.column_text(9);
    if (unit != last_unit) {
      rule = unit_rule(unit);
      last_unit = unit;
    }
    const std::string at = where + ", device " + std::to_string(dev) + ", seq " + std::to_string(seq);
    if (!rule)
      return std::unexpected(Error{ErrorCode::invalid_argument,
                                   at + ": samples.raw_unit '" + unit + "', expected one of V, mV, mA, A, uA"});
    double ma = s.column_double(8) * rule->to_ma;
    if (rule->needs_load) {
      const auto r = load_ohm.at(dev);
      if (!r || !(*r > 0.0))
        return std::unexpected(Error{ErrorCode::invalid_argument,
                                     at + ": raw_unit '" + unit + "' needs run_devices.load_ohm > 0 (it is " +
                                         (r ? std::to_string(*r) : std::string("NULL")) + ")"});
      ma /= *r;
    }
    FitSampleRow row;
    row.time_s = s.column_double(2);
    row.cycle = static_cast<std::int32_t>(s.column_int(3));
    row.segment = static_cast<std::int32_t>(s.column_int(4));
    const auto fixture = s.column_optional_double(5);
    row.dut_temp_c = s.column_optional_double(6);
    if (!fixture && !row.dut_temp_c) {
      ++it->second.skipped_no_temperature;
      continue;
    }
    row.case_temp_c = fixture ? *fixture : *row.dut_temp_c;
    row.output = ma;
    const double theta = s.column_double(7) * kDegToRad;
    // Stored components (imports) win; else gravity at the positioner angle: a_i = cos θ, a_p = sin θ, a_o = 0.
    row.input_g = s.column_optional_double(10).value_or(std::cos(theta));
    row.pendulous_g = s.column_optional_double(11).value_or(std::sin(theta));
    row.output_axis_g = s.column_optional_double(12).value_or(0.0);
    it->second.samples.push_back(row);
  }
  if (!s.status()) return std::unexpected(in_file(db, "read samples for the fit", s.status().error()));
  return {};
}

}  // namespace

Result<DeviceRunSamples> read_device_fit_samples(Database& db, RowId run_id, RowId device_id) {
  auto devs = run_device_rows(db, run_id);
  if (!devs) return std::unexpected(devs.error());
  std::map<RowId, std::optional<double>> load;
  for (const auto& d : devs.value())
    if (d.device_id == device_id) load[d.device_id] = d.load_ohm;
  if (load.empty())
    return std::unexpected(Error{ErrorCode::not_found, db.path().string() + ": device " + std::to_string(device_id) +
                                                           " did not take part in run " + std::to_string(run_id)});
  std::map<RowId, DeviceRunSamples> out;
  out[device_id] = DeviceRunSamples{run_id, device_id, "mA", {}, 0};
  if (auto st = scan(db, run_id, device_id, out, load); !st) return std::unexpected(st.error());
  return std::move(out[device_id]);
}

Result<std::map<RowId, DeviceRunSamples>> read_run_fit_samples(Database& db, RowId run_id) {
  auto src = run_source(db, run_id);
  if (!src) return std::unexpected(src.error());
  auto devs = run_device_rows(db, run_id);
  if (!devs) return std::unexpected(devs.error());
  std::map<RowId, std::optional<double>> load;
  std::map<RowId, DeviceRunSamples> out;
  for (const auto& d : devs.value()) {
    load[d.device_id] = d.load_ohm;
    out[d.device_id] = DeviceRunSamples{run_id, d.device_id, "mA", {}, 0};
  }
  if (auto st = scan(db, run_id, std::nullopt, out, load); !st) return std::unexpected(st.error());
  return out;
}

Result<std::vector<FitRunInfo>> fit_runs_of_device(Database& db, RowId device_id) {
  // The per-device sample count scans each run's key range once (no device index on samples).
  return query_rows<FitRunInfo>(
      db, "SELECT r.id, r.guid, r.status, r.source, r.started_at, "
          "(SELECT count(*) FROM samples s WHERE s.run_id = r.id AND s.device_id = rd.device_id) "
          "FROM run_devices rd JOIN runs r ON r.id = rd.run_id WHERE rd.device_id = ? "
          "ORDER BY r.started_at, r.id",
      "read runs of device", [&](Statement& s) { s.bind(1, device_id); },
      [](const Statement& s) {
        FitRunInfo info;
        info.run_id = s.column_int(0);
        info.guid = s.column_text(1);
        info.status = parse_run_status(s.column_text(2)).value_or(RunStatus::running);
        info.source = s.column_text(3);
        info.started_at_utc = s.column_text(4);
        info.sample_count = s.column_int(5);
        return info;
      });
}

Result<std::vector<FitDeviceInfo>> fit_devices_of_run(Database& db, RowId run_id) {
  return query_rows<FitDeviceInfo>(
      db, "SELECT d.id, d.serial, d.model, rd.load_ohm FROM run_devices rd "
          "JOIN devices d ON d.id = rd.device_id WHERE rd.run_id = ? "
          "ORDER BY rd.slot IS NULL, rd.slot, d.id",
      "read devices of run", [&](Statement& s) { s.bind(1, run_id); },
      [](const Statement& s) {
        return FitDeviceInfo{s.column_int(0), s.column_text(1), s.column_text(2), s.column_optional_double(3)};
      });
}

Result<std::string> run_source(Database& db, RowId run_id) {
  auto st = Statement::prepare(db, "SELECT source FROM runs WHERE id = ?");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  if (!st.value().step_row()) {
    if (!st.value().status()) return std::unexpected(in_file(db, "read run", st.value().status().error()));
    return std::unexpected(id_not_found(db, "run", "runs", run_id));
  }
  return st.value().column_text(0);
}

}  // namespace ats::db
