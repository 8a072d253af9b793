#include "ats/station/serve/run_view.hpp"

#include "ats/db/repository.hpp"
#include "ats/reports/run_report_verdict.hpp"
#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace ats::station::serve {

using nlohmann::json;

namespace {

constexpr double kAngleToleranceDeg = 1e-6;  // angles are stored as the plan wrote them
constexpr std::size_t kMaxPendingGroups = 64;

double or_nan(std::optional<double> v) { return v.value_or(NAN); }

/// Output current of one reading, mA (volts across the load resistor, or mA as read).
std::optional<double> output_ma(const db::Sample& s, std::optional<double> load_ohm) {
  if (s.raw_unit == "mA") return s.raw_value;
  if (s.raw_unit == "V" && load_ohm && *load_ohm > 0) return s.raw_value / *load_ohm * 1000.0;
  return std::nullopt;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

db::Result<RunView> RunView::open(db::Database& db, db::RowId run_id) {
  auto run = db::find_run(db, run_id);
  if (!run) return std::unexpected(run.error());
  RunView v;
  v.meta_ = std::move(run).value();
  v.state_ = std::string(db::to_string(v.meta_.status));
  if (!v.meta_.plan_toml.empty()) {
    PlanLoadResult plan = load_plan_text(v.meta_.plan_toml, v.meta_.plan_path);
    if (plan.ok()) {
      v.plan_ = std::move(plan.plan);
      v.fixture_channel_ = v.plan_->fixture_channel.has_value();
      if (auto tl = thermal::build_timeline(v.plan_->profile, v.plan_->limits)) {
        v.planned_s_ = tl.value().total_s;
        v.target_.emplace(std::move(tl).value(), v.plan_->limits.max_rate_c_per_min);
      }
    }
  }
  v.chart_.cols.resize(4);
  if (auto st = v.reload_devices(db); !st) return std::unexpected(st.error());
  return v;
}

db::Status RunView::reload_devices(db::Database& db) {
  auto rds = db::list_run_devices(db, meta_.id);
  if (!rds) return std::unexpected(rds.error());
  for (const auto& rd : rds.value()) {
    if (device(rd.device_id)) continue;
    auto rec = db::find_device(db, rd.device_id);
    if (!rec) return std::unexpected(rec.error());
    ViewDevice d;
    d.device_id = rd.device_id;
    d.slot = static_cast<int>(rd.slot.value_or(static_cast<std::int64_t>(devices_.size() + 1)));
    d.serial = rec.value().serial;
    d.model = rec.value().model;
    d.lot = rec.value().lot;
    d.channel = rd.channel;
    d.load_ohm = rd.load_ohm;
    if (plan_) {
      for (const auto& spec : plan_->devices)
        if (spec.serial == d.serial && !spec.positions_deg.empty()) d.first_angle_deg = spec.positions_deg.front();
    }
    devices_.push_back(std::move(d));
    // Two columns per device (temperature, output at θ0), NaN for the rows before it.
    for (int k = 0; k < 2; ++k) device_rows_.cols.emplace_back(device_rows_.t_s.size(), NAN);
  }
  unknown_device_seen_ = false;
  return {};
}

double RunView::time_s() const {
  return std::max(state_time_s_, chart_.t_s.empty() ? 0.0 : chart_.t_s.back());
}

ViewDevice* RunView::device(db::RowId id) {
  for (auto& d : devices_)
    if (d.device_id == id) return &d;
  return nullptr;
}

void RunView::set_state(const std::string& state, double time_s) {
  if (ended_ || state.empty() || time_s < state_time_s_) return;
  state_ = state;
  state_time_s_ = time_s;
}

std::string RunView::state_at(double time_s) const {
  if (state_changes_.empty()) return state_;
  auto it = std::upper_bound(state_changes_.begin(), state_changes_.end(), time_s,
                             [](double t, const auto& change) { return t < change.first; });
  return it == state_changes_.begin() ? "preparing" : std::prev(it)->second;
}

std::vector<ViewUpdate> RunView::apply_line(const RunLine& line) {
  std::vector<ViewUpdate> out;
  const json& o = line.object;
  switch (line.type) {
    case RunLineType::progress:
      progress_ = o;
      if (o.contains("state") && o["state"].is_string())
        set_state(o["state"].get<std::string>(), o.value("time_s", state_time_s_));
      out.push_back({"progress", o});
      break;
    case RunLineType::message:
      out.push_back({"message", o});
      break;
    case RunLineType::verdict: {
      json v = o;
      v.erase("type");
      verdicts_[o.value("serial", "")] = v;
      out.push_back({"verdict", v});
      break;
    }
    case RunLineType::summary:
      summary_ = o;
      out.push_back({"summary", o});
      break;
    case RunLineType::other:
      out.push_back({"line", o});
      break;
  }
  return out;
}

void RunView::add_event(const db::EventRecord& e, json& out) {
  const std::string kind(db::to_string(e.kind));
  json ev = {{"id", e.id}, {"time_s", e.time_s}, {"kind", kind}, {"message", e.message}, {"at", e.created_at_utc}};
  events_.push_back(ev);
  if (events_.size() > kMaxEvents) events_.erase(events_.begin(), events_.begin() + (events_.size() - kMaxEvents));
  out.push_back(ev);
  if (e.kind == db::EventKind::state) {
    const std::string state = e.message.substr(0, e.message.find(':'));
    state_changes_.emplace_back(e.time_s, state);
    set_state(state, e.time_s);
  }
  if (auto v = reports::parse_verdict_event(e.message); v && !verdicts_.contains(v->serial)) {
    json checks = json::array();
    for (const auto& c : v->checks) checks.push_back({{"name", c.name}, {"status", c.status}, {"detail", c.detail}});
    verdicts_[v->serial] = {{"serial", v->serial}, {"verdict", lower(v->overall)}, {"checks", checks}};
  }
}

void RunView::add_samples(const std::vector<db::Sample>& samples, std::vector<ViewUpdate>& out) {
  if (samples.empty()) return;
  std::size_t i = 0, added = 0;
  while (i < samples.size()) {
    const double t = samples[i].time_s;
    GroupInfo g{samples[i].cycle, samples[i].segment, std::nullopt};
    std::vector<double> row(device_rows_.cols.size(), NAN);
    double temp_sum = 0.0;
    int temp_n = 0;
    for (; i < samples.size() && samples[i].time_s == t; ++i) {
      const db::Sample& s = samples[i];
      ViewDevice* d = device(s.device_id);
      if (!d) {
        unknown_device_seen_ = true;
        continue;
      }
      const std::size_t col = static_cast<std::size_t>(d - devices_.data()) * 2;
      const std::optional<double> temp = s.dut_temp_c ? s.dut_temp_c : s.fixture_temp_c;
      const std::optional<double> ma = output_ma(s, d->load_ohm);
      ++d->readings;
      if (temp) {
        d->temp_c = temp;
        row[col] = *temp;
        temp_sum += *temp;
        ++temp_n;
      }
      if (ma) {
        d->output_ma_by_angle[s.position_deg] = *ma;
        if (!d->first_angle_deg) d->first_angle_deg = s.position_deg;
        if (std::abs(s.position_deg - *d->first_angle_deg) < kAngleToleranceDeg) row[col + 1] = *ma;
      }
    }
    if (temp_n > 0) g.mean_temp_c = temp_sum / temp_n;
    groups_[t] = g;
    if (groups_.size() > kMaxPendingGroups) groups_.erase(groups_.begin());
    device_rows_.push(t, std::move(row));
    ++added;
  }
  json rows = {{"t_s", json::array()}, {"cols", json::array()}};
  const std::size_t from = device_rows_.t_s.size() - added;
  rows["t_s"] = std::vector<double>(device_rows_.t_s.begin() + static_cast<long>(from), device_rows_.t_s.end());
  for (const auto& c : device_rows_.cols) rows["cols"].push_back(std::vector<double>(c.begin() + static_cast<long>(from), c.end()));
  out.push_back({"device_rows", rows});
  out.push_back({"devices", devices_json()});
  device_rows_.compact_if_full();
}

void RunView::add_chamber(const std::vector<db::ChamberLogEntry>& rows, std::vector<ViewUpdate>& out) {
  if (rows.empty()) return;
  json upd = {{"t_s", json::array()}, {"cols", json::array({json::array(), json::array(), json::array(), json::array()})}};
  for (const auto& r : rows) {
    if (auto it = groups_.find(r.time_s); it != groups_.end()) last_group_ = it->second;
    groups_.erase(groups_.begin(), groups_.upper_bound(r.time_s));
    const std::optional<double> device_c =
        fixture_channel_ || !last_group_.mean_temp_c ? r.product_temp_c : last_group_.mean_temp_c;
    std::optional<double> target_c;
    if (target_) target_c = target_->next(r.time_s, state_at(r.time_s), last_group_.cycle, last_group_.segment, device_c);
    const std::vector<double> values{or_nan(r.air_temp_c), or_nan(r.setpoint_c), or_nan(device_c), or_nan(target_c)};
    upd["t_s"].push_back(r.time_s);
    for (std::size_t k = 0; k < values.size(); ++k) upd["cols"][k].push_back(values[k]);
    chart_.push(r.time_s, values);
  }
  chart_.compact_if_full();
  out.push_back({"rows", upd});
}

std::vector<ViewUpdate> RunView::apply_delta(const RunDelta& delta) {
  std::vector<ViewUpdate> out;
  if (!delta.events.empty()) {
    json evs = json::array();
    const std::string before = state_;
    const std::size_t verdicts_before = verdicts_.size();
    for (const auto& e : delta.events) add_event(e, evs);
    out.push_back({"events", evs});
    if (state_ != before) out.push_back({"state", {{"state", state_}, {"time_s", state_time_s_}}});
    if (verdicts_.size() != verdicts_before)
      for (const auto& [serial, v] : verdicts_) out.push_back({"verdict", v});
  }
  add_samples(delta.samples, out);
  add_chamber(delta.chamber, out);
  meta_.status = delta.status;
  return out;
}

std::vector<ViewUpdate> RunView::mark_ended(db::RunStatus status, const std::string& why) {
  meta_.status = status;
  ended_ = true;
  ended_why_ = why;
  state_ = std::string(db::to_string(status));
  return {{"ended", {{"status", state_}, {"why", why}}}};
}

}  // namespace ats::station::serve
