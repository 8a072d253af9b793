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
// Re-attach: every `ats run` holds its run's lease in the database (run_leases.hpp),
// whoever started it. reattach() (at start-up) and the watcher thread (every
// kLeaseScan, for runs started later, e.g. by hand in a terminal) watch every run whose
// lease a live process on this host holds and that nobody watches yet: with its log
// when a launch record names it (the JSON lines of a run this UI or an earlier one
// started), else from the database alone (chamber log, readings, events, verdicts).
// Such a run is live like one started here: it streams, and pause / resume / abort
// signal its process. Its resources (chamber, scanner, positioner) come from the
// plan stored with the run, so a second run on its chamber is refused. A lease whose
// holder is gone is an interrupted run (a start-up line says how to resume it);
// launch records whose process is gone are marked ended; a lease held on another
// host is named and not watched (its process cannot be signalled from here).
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
#include <string_view>
#include <vector>

namespace ats::station::serve {

struct SupervisorOptions {
  std::filesystem::path db_path;
  std::filesystem::path state_dir;    ///< state_dir_for(db_path) unless a test says otherwise
  std::filesystem::path ats_program;  ///< the `ats` executable the runs are started with
  std::chrono::milliseconds db_poll{500};
  std::chrono::milliseconds start_timeout{60000};  ///< wait for the run's GUID
};

/// How often the watcher looks for leases nobody watches yet.
inline constexpr std::chrono::milliseconds kLeaseScan{1000};

struct StartedRun {
  db::RowId run_id = 0;
  std::string guid;
  std::string launch_id;
  pid_t pid = 0;
};

/// What an operator asks of a live run (POST /api/runs/<id>/<name>).
enum class RunAction { pause, resume, abort };
/// "pause", "resume", "abort"; "?" for a value outside the enum.
std::string_view action_name(RunAction a);
/// The action named `name` (one of the names above, exactly); nullopt for any other text.
std::optional<RunAction> parse_run_action(std::string_view name);

class Supervisor {
 public:
  /// Creates the state folders (0700), opens the database and starts the watcher.
  /// Fails (fatal) naming the folder or the database.
  [[nodiscard]] static thermal::Result<std::unique_ptr<Supervisor>> open(SupervisorOptions options);
  ~Supervisor();  ///< stops watching; the runs go on
  Supervisor(const Supervisor&) = delete;             // owns the watcher thread and the live runs
  Supervisor& operator=(const Supervisor&) = delete;

  /// Watch the runs held by a live process (see the file comment); mark the launch
  /// records whose process is gone ended. One line per run for the start-up log:
  /// "re-attached to run GUID (pid N)", "run GUID interrupted — resume with …".
  std::vector<std::string> reattach();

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
/// row, and the run's end when it has one; a run stored as running whose lease is
/// stale is shown interrupted (run_leases.hpp: show_interrupted). not_found for an
/// unknown run.
[[nodiscard]] db::Result<nlohmann::json> snapshot_of_stored_run(db::Database& db, db::RowId run_id);

/// Store an `operator` event on `run_id` ("<what> by <by> (ats serve, <remote>)") with
/// detail {"action", "by", "via": "ats serve", "remote", …extra}.
[[nodiscard]] db::Status record_operator_event(const std::filesystem::path& db_path, db::RowId run_id, double time_s,
                                               const std::string& what, const std::string& by, const std::string& remote,
                                               const nlohmann::json& extra = nlohmann::json::object());

}  // namespace ats::station::serve
