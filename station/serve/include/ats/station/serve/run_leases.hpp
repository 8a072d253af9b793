// run_leases.hpp — the runs the database says some process holds (their lease,
// db/leases.hpp), as `ats serve` shows them.
//
// Every `ats run` takes its run's lease and renews it every ~2 s, whoever started it:
// this UI, an earlier `ats serve` that died, or an operator in a terminal. So at
// start-up the leases are the list of runs going on: a lease whose holder lives is a
// run to watch (re-attach, supervisor.hpp); a lease whose holder is gone (killed,
// crashed, power cut: it never ended its session) is a run that is INTERRUPTED,
// whatever status the store still gives it, and the page says how to go on:
//     interrupted — resume with `ats run --resume GUID`
// (`ats run --resume` takes the stale lease over, docs/recovery.md).
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/leases.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace ats::station::serve {

struct LeasedRuns {
  std::vector<db::RunSession> live;   ///< holder alive: watch it
  std::vector<db::RunSession> stale;  ///< holder gone, run neither completed nor aborted: interrupted
};

/// db::active_leases() sorted by db::lease_is_stale() at `now_unix_s`. A stale lease
/// of a run stored as completed or aborted (the holder died between its last write
/// and the end of its session) is in neither list: that run is over.
[[nodiscard]] db::Result<LeasedRuns> leased_runs(db::Database& db, double now_unix_s);

/// "interrupted — resume with `ats run --resume GUID`".
std::string interrupted_note(std::string_view guid);

/// The run `run_id` is stored as running but its lease is stale: true. False when it
/// has a live lease, no lease (a run from before leases, or one still starting), or
/// another status.
[[nodiscard]] db::Result<bool> held_by_a_dead_process(db::Database& db, db::RowId run_id, double now_unix_s);

/// Show a row of the runs list ({"run_id", "guid", "status", …}) or a run model
/// ({"run": {…}, "state", "ended", "ended_why", …}) as interrupted: status and state
/// "interrupted", "note" (and "ended_why") interrupted_note(guid).
void show_interrupted(nlohmann::json& row_or_model);

/// {"run_id", "guid", "status" (as stored), "plan", "station", "note", "holder"
/// (db::describe_holder)} for the station page's list of interrupted runs.
nlohmann::json interrupted_json(db::Database& db, const db::RunSession& stale, double now_unix_s);

}  // namespace ats::station::serve
