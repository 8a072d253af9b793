// run_brief.hpp — a run's identity as JSON, the same object wherever a page shows a run
// (the device history's run list, the run page's "run"): run_id, guid, station, operator,
// plan (the plan file's name), status, started_at, ended_at (null while it runs).
#pragma once

#include "ats/db/records.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace ats::station::serve {

inline nlohmann::json run_brief(const db::RunRecord& r) {
  using nlohmann::json;
  return {{"run_id", r.id},
          {"guid", r.guid},
          {"station", r.station},
          {"operator", r.operator_name},
          {"plan", std::filesystem::path(r.plan_path).filename().string()},
          {"status", std::string(db::to_string(r.status))},
          {"started_at", r.started_at_utc},
          {"ended_at", r.ended_at_utc ? json(*r.ended_at_utc) : json(nullptr)}};
}

}  // namespace ats::station::serve
