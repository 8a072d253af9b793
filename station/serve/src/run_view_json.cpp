// run_view_json.cpp — the row series of a RunView and its JSON forms.
#include "ats/station/serve/run_view.hpp"

#include "ats/reports/html_page.hpp"
#include "run_brief.hpp"

#include <filesystem>

namespace ats::station::serve {

using nlohmann::json;

void RunView::Rows::push(double t, std::vector<double> values) {
  t_s.push_back(t);
  for (std::size_t k = 0; k < cols.size(); ++k) cols[k].push_back(k < values.size() ? values[k] : NAN);
}

void RunView::Rows::compact_if_full() {
  if (t_s.size() <= kMaxRows) return;
  auto d = reports::decimate_min_max(t_s, cols, kMaxRows / 2);
  t_s = std::move(d.x);
  cols = std::move(d.ys);
}

json RunView::Rows::to_json(std::size_t max_rows) const {
  if (t_s.size() <= max_rows) return {{"t_s", t_s}, {"cols", cols}};
  const auto d = reports::decimate_min_max(t_s, cols, max_rows);
  return {{"t_s", d.x}, {"cols", d.ys}};
}

json RunView::devices_json() const {
  json out = json::array();
  for (const auto& d : devices_) {
    json outputs = json::array();
    for (const auto& [angle, ma] : d.output_ma_by_angle) outputs.push_back({{"angle_deg", angle}, {"output_ma", ma}});
    out.push_back({{"device_id", d.device_id},
                   {"slot", d.slot},
                   {"serial", d.serial},
                   {"model", d.model},
                   {"lot", d.lot},
                   {"channel", d.channel ? json(*d.channel) : json(nullptr)},
                   {"load_ohm", d.load_ohm ? json(*d.load_ohm) : json(nullptr)},
                   {"first_angle_deg", d.first_angle_deg ? json(*d.first_angle_deg) : json(nullptr)},
                   {"outputs", outputs},
                   {"temp_c", d.temp_c ? json(*d.temp_c) : json(nullptr)},
                   {"readings", d.readings}});
  }
  return out;
}

json RunView::brief() const {
  const auto get = [&](const char* key) { return progress_.is_object() && progress_.contains(key) ? progress_[key] : json(nullptr); };
  return {{"run_id", meta_.id},
          {"guid", meta_.guid},
          {"station", meta_.station},
          {"operator", meta_.operator_name},
          {"plan", std::filesystem::path(meta_.plan_path).filename().string()},
          {"started_at", meta_.started_at_utc},
          {"status", std::string(db::to_string(meta_.status))},
          {"state", state_},
          {"segment", get("segment")},
          {"segment_count", get("segment_count")},
          {"segment_label", get("segment_label")},
          {"cycle", get("cycle")},
          {"cycle_count", get("cycle_count")},
          {"time_s", get("time_s")},
          {"eta_s", get("eta_s")},
          {"devices", devices_.size()},
          {"ended", ended_}};
}

json RunView::snapshot(std::size_t max_rows) const {
  json verdicts = json::array();
  for (const auto& d : devices_)
    if (auto it = verdicts_.find(d.serial); it != verdicts_.end()) verdicts.push_back(it->second);
  json limits = nullptr;
  if (plan_)
    limits = {{"min_air_temp_c", plan_->limits.min_air_temp_c},
              {"max_air_temp_c", plan_->limits.max_air_temp_c},
              {"min_dut_temp_c", plan_->limits.min_dut_temp_c},
              {"max_dut_temp_c", plan_->limits.max_dut_temp_c}};
  json run = run_brief(meta_);
  run.update({{"plan_path", meta_.plan_path},
              {"software_version", meta_.software_version},
              {"fixture_channel", fixture_channel_},
              {"has_target", target_.has_value()},
              {"planned_s", planned_s_ ? json(*planned_s_) : json(nullptr)},
              {"limits", limits}});
  return {{"run", run},
          {"state", state_},
          {"progress", progress_.is_null() ? json::object() : progress_},
          {"devices", devices_json()},
          {"chart", chart_.to_json(max_rows)},
          {"device_rows", device_rows_.to_json(max_rows)},
          {"events", events_},
          {"verdicts", verdicts},
          {"summary", summary_.is_null() ? json(nullptr) : summary_},
          {"ended", ended_},
          {"ended_why", ended_why_}};
}

}  // namespace ats::station::serve
