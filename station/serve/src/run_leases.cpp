// run_leases.cpp — runs held by a lease, live or interrupted (run_leases.hpp).
#include "ats/station/serve/run_leases.hpp"

#include "ats/db/repository.hpp"

#include <filesystem>

namespace ats::station::serve {

using nlohmann::json;

namespace {

/// A stale lease means "interrupted" only for a run that has not reached its end.
bool unfinished(db::RunStatus s) { return s == db::RunStatus::running || s == db::RunStatus::interrupted; }

}  // namespace

db::Result<LeasedRuns> leased_runs(db::Database& db, double now_unix_s) {
  auto leases = db::active_leases(db);
  if (!leases) return std::unexpected(leases.error());
  LeasedRuns out;
  for (auto& s : leases.value()) {
    if (!db::lease_is_stale(s, now_unix_s)) {
      out.live.push_back(std::move(s));
      continue;
    }
    auto run = db::find_run(db, s.run_id);
    if (!run) return std::unexpected(run.error());
    if (unfinished(run.value().status)) out.stale.push_back(std::move(s));
  }
  return out;
}

std::string interrupted_note(std::string_view guid) {
  return "interrupted — resume with `ats run --resume " + std::string(guid) + "`";
}

db::Result<bool> held_by_a_dead_process(db::Database& db, db::RowId run_id, double now_unix_s) {
  auto lease = db::active_lease(db, run_id);
  if (!lease) return std::unexpected(lease.error());
  if (!lease.value() || !db::lease_is_stale(*lease.value(), now_unix_s)) return false;
  auto run = db::find_run(db, run_id);
  if (!run) return std::unexpected(run.error());
  return run.value().status == db::RunStatus::running;
}

void show_interrupted(json& j) {
  const bool model = j.contains("run") && j["run"].is_object();
  json& run = model ? j["run"] : j;
  const std::string note = interrupted_note(run.value("guid", ""));
  run["status"] = "interrupted";
  j["note"] = note;
  if (model) {
    j["state"] = "interrupted";
    j["ended"] = true;
    j["ended_why"] = note;
  }
}

json interrupted_json(db::Database& db, const db::RunSession& stale, double now_unix_s) {
  json out = {{"run_id", stale.run_id},
              {"guid", stale.guid},
              {"note", interrupted_note(stale.guid)},
              {"holder", db::describe_holder(stale, now_unix_s)}};
  if (auto run = db::find_run(db, stale.run_id)) {
    out["status"] = std::string(db::to_string(run.value().status));
    out["plan"] = std::filesystem::path(run.value().plan_path).filename().string();
    out["station"] = run.value().station;
    out["operator"] = run.value().operator_name;
    out["started_at"] = run.value().started_at_utc;
  }
  return out;
}

}  // namespace ats::station::serve
