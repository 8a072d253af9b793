// supervisor_state.hpp — what the Supervisor keeps per live run and for itself
// (private to supervisor.cpp and supervisor_watch.cpp).
//
// Locking: Impl::mutex guards the list of watches; each Watch::mutex guards that
// watch's fields. A thread may take a watch's mutex while holding Impl::mutex, never
// the other way round. Watch::record.resources and own_child are set before the watch
// is listed and never change.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/leases.hpp"
#include "ats/station/serve/broadcast.hpp"
#include "ats/station/serve/run_log.hpp"
#include "ats/station/serve/run_tail.hpp"
#include "ats/station/serve/run_view.hpp"
#include "ats/station/serve/supervisor.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace ats::station::serve {

struct Supervisor::Watch {
  std::mutex mutex;
  std::condition_variable changed;  ///< the GUID became known, or the run ended
  LaunchRecord record;              ///< log_file empty: a run known from the database only
  bool own_child = false;           ///< started by this process: reaped with waitpid
  std::optional<db::RunSession> lease;  ///< found by its lease: alive while the lease's holder is (set before listing)
  std::atomic<db::RowId> run_id{0};
  std::optional<LogTail> log;
  std::vector<RunLine> early_lines;  ///< lines read before the run's GUID was known
  bool engine_started = false;       ///< a state or progress line came: the run's signal handlers are in place
  std::optional<RunTail> tail;
  std::optional<RunView> view;
  Broadcast broadcast;
  std::chrono::steady_clock::time_point next_db_poll{};
  bool ended = false;
  std::string end_reason;
};

struct Supervisor::Impl {
  mutable std::mutex mutex;
  std::vector<std::shared_ptr<Watch>> watches;
  db::Database db;  ///< the watcher thread's own connection
  std::filesystem::path launches_dir, plans_dir;
  int inotify_fd = -1;
  int wake_fd[2] = {-1, -1};  ///< pipe: a byte wakes the watcher (new watch, stop)
  std::atomic<bool> stop{false};
  std::thread thread;
  std::mutex adopt_mutex;  ///< one adopt_leases() at a time (start-up and the watcher)
  std::set<std::string> told_elsewhere;  ///< runs held on another host, named once (adopt_mutex)
  std::chrono::steady_clock::time_point next_lease_scan{};
  std::atomic<bool> scan_leases{false};  ///< set by reattach(): the start-up lines name what it found

  explicit Impl(db::Database database) : db(std::move(database)) {}
  void wake() const;
  /// The watch of run `run_id`, null when none (`mutex` held).
  std::shared_ptr<Watch> live_watch_locked(db::RowId run_id) const;
  /// The view's snapshot with the live fields (launch, pid); nullopt before the run
  /// reported itself or after it ended (the watch's mutex held).
  static std::optional<nlohmann::json> snapshot_locked(const Watch& w);
  /// busy_with() with `mutex` held.
  std::string busy_locked(const StationResources& r) const;
  /// Watches for the live leases of this host that no watch follows yet (by GUID or
  /// pid), with the launch record's log when one names the run; read through `store`
  /// (the calling thread's connection). One line per run adopted or not watched, and
  /// the interrupted ones when `with_interrupted`.
  std::vector<std::string> adopt_leases(db::Database& store, bool with_interrupted);
  /// The process behind `w` still drives it: its lease's holder (pid and start
  /// identity), else an `ats run` with its pid.
  static bool holder_alive(const Watch& w);
  void loop(const SupervisorOptions& options);
  /// One pass over one watch: new lines, the database when due, the process.
  void step(Watch& w, const SupervisorOptions& options, std::chrono::steady_clock::time_point now);
  void on_guid(Watch& w, const std::string& guid);
  void publish(Watch& w, const std::vector<ViewUpdate>& updates);
  void poll_database(Watch& w);
  void finish(Watch& w, const std::string& why);
};

}  // namespace ats::station::serve
