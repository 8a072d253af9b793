// run_view.hpp — everything the run page shows about one run, kept up to date while it
// goes, and the updates sent to the browsers that watch it.
//
// Two sources feed it:
//   * the run's JSON lines (run_log.hpp), the low-latency path: progress (state,
//     segment, cycle, samples, ETA), messages, verdicts with their values, summary;
//   * the database (run_tail.hpp), the complete path, also for runs nobody
//     supervises (started from a terminal, or finished): chamber log (air,
//     setpoint, fixture), every reading (each device's output and temperature),
//     events (state changes, faults, warnings, operator actions, verdicts).
// The view keeps, per run:
//   chart rows     time_s, air_c, setpoint_c, device_c (the fixture channel when the
//                  plan has one, else the mean of the devices' temperatures), target_c
//                  (target_trace.hpp);
//   device rows    time_s and, per device, its temperature (own sensor, else fixture)
//                  and its output at its first angle θ0 in mA
//                  (output_ma = volts / load_ohm · 1000);
//   per device     the latest output at every angle, temperature, readings, verdict;
//   events         in order (the newest kMaxEvents);
//   state          from whichever source reported the later run time.
// Row series longer than kMaxRows are thinned by min/max decimation to half of it
// (reports::decimate_min_max: peaks survive), so a week-long run stays bounded.
// Every apply_* returns the updates for subscribers: an SSE event name and its JSON.
// Not thread-safe: the supervisor guards each view with its own mutex.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/serve/run_log.hpp"
#include "ats/station/serve/run_tail.hpp"
#include "ats/station/serve/target_trace.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ats::station::serve {

/// One message for the browsers: `event` is the SSE event name.
struct ViewUpdate {
  std::string event;
  nlohmann::json data;
};

struct ViewDevice {
  db::RowId device_id = 0;
  int slot = 0;
  std::string serial, model, lot;
  std::optional<std::int64_t> channel;
  std::optional<double> load_ohm;
  std::optional<double> first_angle_deg;          ///< θ0: the output chart's angle
  std::map<double, double> output_ma_by_angle;    ///< latest output per angle θ, mA
  std::optional<double> temp_c;                   ///< latest temperature, °C
  std::uint64_t readings = 0;
};

class RunView {
 public:
  static constexpr std::size_t kMaxRows = 8192;
  static constexpr std::size_t kMaxEvents = 2000;

  /// The run's record, plan snapshot (for the target and the angles; a run without a
  /// readable plan is shown without target) and devices. not_found for an unknown run.
  [[nodiscard]] static db::Result<RunView> open(db::Database& db, db::RowId run_id);

  std::vector<ViewUpdate> apply_line(const RunLine& line);
  std::vector<ViewUpdate> apply_delta(const RunDelta& delta);
  /// The process behind the run is gone: final status as stored, and why it ended.
  std::vector<ViewUpdate> mark_ended(db::RunStatus status, const std::string& why);
  /// Re-read the run's devices (a sample named a device the view did not know).
  [[nodiscard]] db::Status reload_devices(db::Database& db);
  bool knows_all_devices() const { return unknown_device_seen_ == false; }

  /// Everything, for a browser that starts watching: meta, devices, state, progress,
  /// chart and device rows (at most `max_rows`, min/max decimated), events, verdicts,
  /// summary, ended.
  nlohmann::json snapshot(std::size_t max_rows = 2000) const;
  /// One line of the station page: id, guid, plan, state, segment, cycle, time, ETA.
  nlohmann::json brief() const;

  db::RowId run_id() const { return meta_.id; }
  const std::string& guid() const { return meta_.guid; }
  const std::string& state() const { return state_; }
  /// The latest run time the view has heard of (progress, state event or chamber log), s.
  double time_s() const;
  bool ended() const { return ended_; }
  const std::vector<ViewDevice>& devices() const { return devices_; }
  std::size_t chart_rows() const { return chart_.t_s.size(); }

 private:
  struct Rows {
    std::vector<double> t_s;
    std::vector<std::vector<double>> cols;
    void push(double t, std::vector<double> values);
    void compact_if_full();
    nlohmann::json to_json(std::size_t max_rows) const;
  };
  struct GroupInfo {
    int cycle = 0, segment = 0;
    std::optional<double> mean_temp_c;
  };

  void set_state(const std::string& state, double time_s);
  std::string state_at(double time_s) const;
  ViewDevice* device(db::RowId id);
  void add_event(const db::EventRecord& e, nlohmann::json& out);
  void add_samples(const std::vector<db::Sample>& samples, std::vector<ViewUpdate>& out);
  void add_chamber(const std::vector<db::ChamberLogEntry>& rows, std::vector<ViewUpdate>& out);
  nlohmann::json devices_json() const;

  db::RunRecord meta_;
  std::optional<Plan> plan_;
  std::optional<TargetTrace> target_;
  std::optional<double> planned_s_;  ///< the plan's nominal profile duration, s
  bool fixture_channel_ = false;
  std::vector<ViewDevice> devices_;
  bool unknown_device_seen_ = false;
  std::string state_ = "unknown";
  double state_time_s_ = -1.0;
  std::vector<std::pair<double, std::string>> state_changes_;  ///< (time_s, state) from events
  nlohmann::json progress_;                                     ///< the latest progress line
  Rows chart_;    ///< cols: air, setpoint, device, target
  Rows device_rows_;  ///< cols: temp of device 0..n-1, then output θ0 of device 0..n-1
  std::map<double, GroupInfo> groups_;  ///< recent sample instants not yet matched by the chamber log
  GroupInfo last_group_;
  std::vector<nlohmann::json> events_;
  std::map<std::string, nlohmann::json> verdicts_;  ///< by serial
  nlohmann::json summary_;
  bool ended_ = false;
  std::string ended_why_;
};

}  // namespace ats::station::serve
