// supervisor.hpp — the runs `ats serve` starts and watches, one station process per
// chamber, each of which outlives the UI.
//
// start(): refuses a plan that needs a chamber, scanner or positioner a live run holds
// (busy_with), writes the plan as started to <state dir>/plans/<launch id>/<plan name>,
// starts `ats run PLAN --db DB --json` (launch.hpp: own session, output to files), and
// waits until the run reports its GUID (its first JSON line) or the process ends
// (then the reason from its stderr is the error). The start is stored as an
// `operator` event: who, which plan, which serials.
//
// One watcher thread follows every live run: the run's JSON lines as soon as they are
// appended (inotify on the launch folder), the database every db_poll (run_tail.hpp),
// and the process (waitpid for its own children, /proc for adopted ones). Each update
// of a run's view (run_view.hpp) is published to its subscribers (broadcast.hpp).
// When the process is gone the view gets a last database read and an `ended` update,
// the subscribers are closed, the launch record is marked ended and the run leaves
// the live set; its page is then built from the database.
//
// act(): pause / resume / abort a live run by its signal (SIGUSR1 / SIGUSR2 / SIGINT,
// docs/run-engine.md), after storing an `operator` event naming who asked and from
// where. The run engine decides what the request means in its state.
//
// Re-attach after a restart of `ats serve`: reattach(held) watches every run in
// `held` that is still an `ats run` process on this host, with its log when a launch
// record names it (else from the database alone). `held` comes from
// held_runs_from_launches() — the launch records not marked ended — and will come from
// the database's run leases when they exist (docs/station-ui.md, "Re-attach").
// Stopping the supervisor never stops a run.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/serve/broadcast.hpp"
#include "ats/station/serve/launch.hpp"
#include "ats/thermal/error.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ats::station::serve {

struct SupervisorOptions {
  std::filesystem::path db_path;
  std::filesystem::path state_dir;    ///< state_dir_for(db_path) unless a test says otherwise
  std::filesystem::path ats_program;  ///< the `ats` executable the runs are started with
  std::chrono::milliseconds db_poll{500};
  std::chrono::milliseconds start_timeout{60000};  ///< wait for the run's GUID
};

/// A run some process holds: from the launch records now, from the run leases later.
struct HeldRun {
  std::string guid;
  pid_t pid = 0;
  std::string host;
};

struct StartedRun {
  db::RowId run_id = 0;
  std::string guid;
  std::string launch_id;
  pid_t pid = 0;
};

enum class RunAction { pause, resume, abort };
const char* action_name(RunAction a);

class Supervisor {
 public:
  /// Creates the state folders (0700), opens the database and starts the watcher.
  /// Fails (fatal) naming the folder or the database.
  [[nodiscard]] static thermal::Result<std::unique_ptr<Supervisor>> open(SupervisorOptions options);
  ~Supervisor();  ///< stops watching; the runs go on
  Supervisor(const Supervisor&) = delete;             // owns the watcher thread and the live runs
  Supervisor& operator=(const Supervisor&) = delete;

  /// Launch records not marked ended, as held runs (the source re-attach uses today).
  std::vector<HeldRun> held_runs_from_launches() const;
  /// Watch the runs of `held` still alive here (see the file comment); launch records
  /// whose process is gone are marked ended. One line per run for the start-up log.
  std::vector<std::string> reattach(const std::vector<HeldRun>& held);

  /// "" when no live run holds a resource of `r`, else e.g.
  /// "chamber tcp://127.0.0.1:15020 unit 1 is in use by run 12".
  std::string busy_with(const StationResources& r) const;
  /// Start `plan` (validated, text as it will run) from template `plan_name`, asked by
  /// `by` from `remote` (the client's address). Fails (fatal) with the busy message, or the station's own reason when it
  /// ended before reporting its GUID, or "no GUID from the run within N s".
  [[nodiscard]] thermal::Result<StartedRun> start(const Plan& plan, const std::string& plan_name, const std::string& by,
                                                  const std::string& remote);
  /// Signal a live run (see the file comment). Fails (fatal) when the run is not live.
  [[nodiscard]] thermal::Status act(db::RowId run_id, RunAction action, const std::string& by, const std::string& remote);

  bool is_live(db::RowId run_id) const;
  /// RunView::brief() of every live run, oldest first.
  nlohmann::json live_runs() const;
  /// The live run's snapshot and a subscription that continues it; nullopt when the
  /// run is not live (build it from the database: snapshot_of_stored_run).
  std::optional<std::pair<nlohmann::json, std::shared_ptr<Subscriber>>> subscribe(db::RowId run_id);
  std::optional<nlohmann::json> live_snapshot(db::RowId run_id) const;

  /// Wake every subscriber's connection so the server can stop.
  void close_subscribers();
  const SupervisorOptions& options() const { return options_; }

 private:
  struct Watch;
  struct Impl;
  explicit Supervisor(SupervisorOptions options);
  /// Write the plan file, spawn the run, save the launch record (w.mutex held).
  [[nodiscard]] thermal::Status launch_locked(Watch& w, const Plan& plan, const std::string& plan_name,
                                              const std::string& by);
  SupervisorOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// The page of a run that is not live, from the database: RunView::open, every stored
/// row, and the run's end when it has one. not_found for an unknown run.
[[nodiscard]] db::Result<nlohmann::json> snapshot_of_stored_run(db::Database& db, db::RowId run_id);

/// Store an `operator` event on `run_id` ("<what> by <by> (ats serve, <remote>)") with
/// detail {"action", "by", "via": "ats serve", "remote", …extra}.
[[nodiscard]] db::Status record_operator_event(const std::filesystem::path& db_path, db::RowId run_id, double time_s,
                                               const std::string& what, const std::string& by, const std::string& remote,
                                               const nlohmann::json& extra = nlohmann::json::object());

}  // namespace ats::station::serve
