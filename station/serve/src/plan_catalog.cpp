#include "ats/station/serve/plan_catalog.hpp"

#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/plan/plan_json.hpp"
#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <fstream>
#include <functional>

namespace ats::station::serve {

namespace fs = std::filesystem;
using nlohmann::json;
using thermal::fatal;

namespace {

bool is_plan_name(std::string_view name) {
  return name.size() > 5 && name.ends_with(".toml") && name.front() != '.' && name.find('/') == std::string_view::npos &&
         name.find('\\') == std::string_view::npos && name.find('\0') == std::string_view::npos;
}

/// First line that starts with '#', without the '#' and the spaces after it.
std::string first_comment(const fs::path& path) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    if (line.front() != '#') return "";
    const auto b = line.find_first_not_of("# ");
    return b == std::string::npos ? "" : line.substr(b);
  }
  return "";
}

std::string chamber_name(const ChamberLink& link) {
  const std::string unit = " unit " + std::to_string(link.unit_id);
  if (const auto* tcp = std::get_if<TcpEndpoint>(&link.transport))
    return "tcp://" + tcp->host + ":" + std::to_string(tcp->port) + unit;
  return "rtu:" + std::get<RtuEndpoint>(link.transport).device + unit;
}

}  // namespace

thermal::Result<std::vector<PlanEntry>> list_plans(const fs::path& dir) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) return fatal("--plans " + dir.string() + ": cannot read the folder: " + ec.message());
  std::vector<PlanEntry> out;
  for (const auto& e : it) {
    const std::string name = e.path().filename().string();
    if (!is_plan_name(name) || !e.is_regular_file(ec)) continue;
    PlanEntry p{name, e.path(), first_comment(e.path()), false, 0};
    const PlanLoadResult r = load_plan(e.path());
    p.ok = r.ok();
    p.error_count = r.errors.size();
    out.push_back(std::move(p));
  }
  std::sort(out.begin(), out.end(), [](const PlanEntry& a, const PlanEntry& b) { return a.name < b.name; });
  return out;
}

thermal::Result<fs::path> plan_path_in(const fs::path& dir, std::string_view name) {
  if (!is_plan_name(name)) return fatal(std::string(name) + ": not a plan file name (NAME.toml in the plans folder)");
  const fs::path p = dir / std::string(name);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return fatal("no plan " + std::string(name) + " in " + dir.string());
  return p;
}

StationResources resources_of(const Plan& plan) {
  return {chamber_name(plan.chamber), plan.scanner.device, plan.positioner ? plan.positioner->device : ""};
}

std::string shared_resource(const StationResources& a, const StationResources& b) {
  if (a.chamber == b.chamber) return "chamber " + a.chamber;
  if (a.scanner == b.scanner) return "scanner " + a.scanner;
  if (!a.positioner.empty() && a.positioner == b.positioner) return "positioner " + a.positioner;
  return "";
}

json PlanCheckCache::verdict(const Plan& plan) {
  const std::size_t key = std::hash<std::string>{}(plan.path.string() + '\n' + plan.source_text);
  {
    std::lock_guard lock(mutex_);
    if (auto it = by_text_hash_.find(key); it != by_text_hash_.end()) return it->second;
  }
  json out;
  if (auto r = check_plan_covariance(plan); r) {
    const PlanCheckReport& rep = r.value();
    out = {{"good_enough", rep.good_enough},         {"verdict", rep.verdict},
           {"residual_max_ug", rep.residual_max_ug}, {"residual_rms_ug", rep.residual_rms_ug},
           {"duration_s", rep.duration_s},           {"residual_limit_ug", nullptr}};
    if (rep.residual_limit_ug) out["residual_limit_ug"] = *rep.residual_limit_ug;
  } else {
    out = {{"error", r.error().message}};
  }
  std::lock_guard lock(mutex_);
  by_text_hash_[key] = out;
  return out;
}

json timeline_json(const Plan& plan) {
  auto tl = thermal::build_timeline(plan.profile, plan.limits);
  if (!tl) return {{"error", tl.error().message}};
  json segs = json::array();
  for (const auto& s : tl.value().segments)
    segs.push_back({{"cycle", s.cycle},
                    {"kind", thermal::segment_kind_name(s.spec.kind)},
                    {"label", s.spec.label},
                    {"from_c", s.from_temp_c},
                    {"to_c", s.to_temp_c},
                    {"start_s", s.start_s},
                    {"end_s", s.end_s},
                    {"estimate", s.duration_is_estimate}});
  return {{"start_temp_c", tl.value().start_temp_c}, {"total_s", tl.value().total_s}, {"segments", segs}};
}

json plan_details_json(const PlanEntry& entry, PlanCheckCache& checks) {
  const PlanLoadResult r = load_plan(entry.path);
  json out = {{"name", entry.name}, {"title", entry.title}, {"ok", r.ok()}, {"errors", plan_errors_to_json(r.errors)}};
  if (!r.ok()) return out;
  const Plan& plan = *r.plan;
  const StationResources res = resources_of(plan);
  out["station"] = plan.station_id;
  out["operator"] = plan.operator_name;
  out["resources"] = {{"chamber", res.chamber}, {"scanner", res.scanner}, {"positioner", res.positioner}};
  // The plan's own JSON form of its devices (plan_json.hpp), numbered by fixture slot.
  json slots = plan_to_json(plan)["devices"];
  for (std::size_t i = 0; i < slots.size(); ++i) slots[i]["slot"] = i + 1;
  out["slots"] = slots;
  out["interval_s"] = plan.interval_s;
  out["timeline"] = timeline_json(plan);
  out["check"] = checks.verdict(plan);
  return out;
}

}  // namespace ats::station::serve
