#include "supervisor_state.hpp"

#include "ats/db/repository.hpp"
#include "ats/input/enum_names.hpp"
#include "ats/station/serve/access_token.hpp"
#include "ats/station/serve/run_leases.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace ats::station::serve {

namespace fs = std::filesystem;
using nlohmann::json;
using thermal::fatal;

namespace {
constexpr input::EnumNames<RunAction, 3> kRunActions{{
    {RunAction::pause, "pause"},
    {RunAction::resume, "resume"},
    {RunAction::abort, "abort"},
}};
}  // namespace

std::string_view action_name(RunAction a) { return input::name_of(kRunActions, a, "?"); }
std::optional<RunAction> parse_run_action(std::string_view name) { return input::value_named(kRunActions, name); }

Supervisor::Supervisor(SupervisorOptions options) : options_(std::move(options)) {}

thermal::Result<std::unique_ptr<Supervisor>> Supervisor::open(SupervisorOptions options) {
  if (options.state_dir.empty()) options.state_dir = state_dir_for(options.db_path);
  const fs::path launches = options.state_dir / "launches", plans = options.state_dir / "plans";
  for (const auto& dir : {options.state_dir, launches, plans})
    if (auto st = ensure_private_dir(dir); !st) return std::unexpected(st.error());
  auto database = db::Database::open(options.db_path);
  if (!database) return fatal(database.error().message);
  std::unique_ptr<Supervisor> s(new Supervisor(std::move(options)));
  s->impl_ = std::make_unique<Impl>(std::move(database).value());
  Impl& impl = *s->impl_;
  impl.launches_dir = launches;
  impl.plans_dir = plans;
  if (::pipe2(impl.wake_fd, O_NONBLOCK | O_CLOEXEC) != 0) return fatal("pipe: cannot create the watcher's wake-up pipe");
  // Log files are appended in launches/: a write wakes the watcher at once. Without
  // inotify the watcher still looks every 250 ms.
  impl.inotify_fd = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (impl.inotify_fd >= 0) (void)::inotify_add_watch(impl.inotify_fd, launches.c_str(), IN_MODIFY);
  impl.thread = std::thread([&impl, opts = s->options_] { impl.loop(opts); });
  return s;
}

Supervisor::~Supervisor() {
  if (!impl_) return;
  impl_->stop.store(true);
  impl_->wake();
  if (impl_->thread.joinable()) impl_->thread.join();
  close_subscribers();
  for (int fd : {impl_->inotify_fd, impl_->wake_fd[0], impl_->wake_fd[1]})
    if (fd >= 0) ::close(fd);
}

namespace {

/// The longest start() waits, after the GUID, for the run's engine to start.
constexpr std::chrono::seconds kEngineStartWait{10};

/// What a run found by its lease holds, from the plan stored with it (none when the
/// stored plan no longer loads: then it blocks nothing).
StationResources resources_of_stored(const db::RunRecord& run) {
  const PlanLoadResult plan = load_plan_text(run.plan_toml, run.plan_path);
  return plan.ok() ? resources_of(*plan.plan) : StationResources{};
}

}  // namespace

bool Supervisor::Impl::holder_alive(const Watch& w) {
  if (w.lease) return !db::lease_is_stale(*w.lease, db::unix_now_s());
  return is_station_process(w.record.pid);
}

std::vector<std::string> Supervisor::Impl::adopt_leases(db::Database& store, bool with_interrupted) {
  std::lock_guard adopting(adopt_mutex);
  std::vector<std::string> lines;
  const double now = db::unix_now_s();
  auto leased = leased_runs(store, now);
  if (!leased) {  // the watcher tries again at its next scan
    if (!with_interrupted) return {};
    return {"run leases not read: " + leased.error().message};
  }
  if (with_interrupted)
    for (const auto& s : leased.value().stale)
      lines.push_back("run " + s.guid + " " + interrupted_note(s.guid) + " (its holder " + db::describe_holder(s, now) +
                      " is gone)");
  std::vector<db::RunSession> fresh;
  {
    std::lock_guard lock(mutex);
    for (auto& s : leased.value().live) {
      const bool watched = std::any_of(watches.begin(), watches.end(), [&](const auto& w) {
        std::lock_guard wl(w->mutex);
        return w->record.guid == s.guid || w->run_id.load() == s.run_id ||
               (w->record.pid > 0 && w->record.pid == static_cast<pid_t>(s.holder.pid) && w->record.host == s.holder.host);
      });
      if (!watched) fresh.push_back(std::move(s));
    }
  }
  if (fresh.empty()) return lines;
  std::vector<std::string> problems;
  std::vector<LaunchRecord> records = load_launches(launches_dir, problems);
  const std::string host = this_host();
  for (auto& s : fresh) {
    if (s.holder.host != host) {
      if (!told_elsewhere.insert(s.guid).second) continue;  // said once
      lines.push_back("run " + s.guid + " is held by pid " + std::to_string(s.holder.pid) + " on " + s.holder.host +
                      ": not watched here");
      continue;
    }
    auto rec = std::find_if(records.begin(), records.end(), [&](const auto& r) { return r.guid == s.guid; });
    auto w = std::make_shared<Watch>();
    if (rec != records.end()) {
      w->record = *rec;
      w->record.ended = false;
    } else {
      w->record.id = "lease-" + s.guid;
      w->record.guid = s.guid;
      w->record.host = s.holder.host;
      if (auto run = db::find_run(store, s.run_id)) {
        w->record.resources = resources_of_stored(run.value());
        w->record.plan_name = fs::path(run.value().plan_path).filename().string();
      }
    }
    w->record.pid = static_cast<pid_t>(s.holder.pid);
    if (!w->record.log_file.empty()) w->log.emplace(w->record.log_file);
    lines.push_back("re-attached to run " + s.guid + " (pid " + std::to_string(s.holder.pid) +
                    (rec != records.end() ? ", launch " + rec->id : ", started outside this ats serve") + ")");
    w->lease = std::move(s);
    std::lock_guard lock(mutex);
    watches.push_back(std::move(w));
  }
  return lines;
}

std::vector<std::string> Supervisor::reattach() {
  std::vector<std::string> lines;
  auto store = db::Database::open(options_.db_path);
  if (!store) return {"run leases not read: " + store.error().message};
  lines = impl_->adopt_leases(store.value(), /*with_interrupted=*/true);
  std::vector<std::string> problems;
  std::vector<LaunchRecord> records = load_launches(impl_->launches_dir, problems);
  for (const auto& p : problems) lines.push_back("launch record skipped: " + p);
  const std::string host = this_host();
  for (auto& r : records) {
    if (r.ended) continue;
    {
      std::lock_guard lock(impl_->mutex);
      if (std::any_of(impl_->watches.begin(), impl_->watches.end(), [&](const auto& w) {
            std::lock_guard wl(w->mutex);
            return w->record.id == r.id;
          }))
        continue;  // adopted by its lease above
    }
    if (r.host == host && is_station_process(r.pid)) {
      // Started, but no lease yet (the run is still opening its links): watch the launch.
      lines.push_back("re-attached to launch " + r.id + " (pid " + std::to_string(r.pid) + ", no run yet)");
      auto w = std::make_shared<Watch>();
      w->record = r;
      if (!w->record.log_file.empty()) w->log.emplace(w->record.log_file);
      std::lock_guard lock(impl_->mutex);
      impl_->watches.push_back(std::move(w));
      continue;
    }
    r.ended = true;  // its process is gone
    (void)save_launch(impl_->launches_dir, r);
  }
  impl_->scan_leases.store(true);
  impl_->wake();
  return lines;
}

std::string Supervisor::Impl::busy_locked(const StationResources& r) const {
  for (const auto& w : watches) {
    const std::string shared = shared_resource(r, w->record.resources);
    if (shared.empty()) continue;
    const db::RowId id = w->run_id.load();
    return shared + " is in use by " + (id > 0 ? "run " + std::to_string(id) : "launch " + w->record.id);
  }
  return "";
}

std::string Supervisor::busy_with(const StationResources& r) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->busy_locked(r);
}

thermal::Result<StartedRun> Supervisor::start(const Plan& plan, const std::string& plan_name, const std::string& by,
                                              const std::string& remote) {
  auto w = std::make_shared<Watch>();
  w->own_child = true;
  w->record.id = new_launch_id();
  w->record.resources = resources_of(plan);
  {
    std::lock_guard lock(impl_->mutex);  // busy check and reservation in one step
    if (const std::string busy = impl_->busy_locked(w->record.resources); !busy.empty()) return fatal(busy);
    impl_->watches.push_back(w);
  }
  std::unique_lock lock(w->mutex);
  auto launched = launch_locked(*w, plan, plan_name, by);
  if (!launched) {
    lock.unlock();  // lock order: never a watch's mutex before Impl::mutex
    std::lock_guard list(impl_->mutex);
    std::erase(impl_->watches, w);
    return std::unexpected(launched.error());
  }
  impl_->wake();
  const bool reported = w->changed.wait_for(lock, options_.start_timeout, [&] { return w->view.has_value() || w->ended; });
  if (w->ended && !w->view) return fatal("the station process ended before the run started (" + w->end_reason + ")");
  if (!reported)
    return fatal("the station process (pid " + std::to_string(w->record.pid) + ") did not report a run within " +
                 std::to_string(options_.start_timeout.count() / 1000) + " s; it is still watched as launch " +
                 w->record.id);
  // `ats run` reports its GUID before it installs its signal handlers: a pause or abort
  // sent in between would kill it (the default action of SIGINT). Its first state line
  // comes after them; the run is started either way, so this wait only delays.
  (void)w->changed.wait_for(lock, kEngineStartWait, [&] { return w->engine_started || w->ended; });
  StartedRun out{w->view->run_id(), w->view->guid(), w->record.id, w->record.pid};
  lock.unlock();
  json serials = json::array();
  for (const auto& d : plan.devices) serials.push_back(d.serial);
  (void)record_operator_event(options_.db_path, out.run_id, 0.0, "start of plan " + plan_name, by, remote,
                              {{"plan", plan_name}, {"serials", serials}, {"launch", out.launch_id},
                               {"lot", plan.devices.empty() ? "" : plan.devices.front().lot}});
  return out;
}

thermal::Status Supervisor::launch_locked(Watch& w, const Plan& plan, const std::string& plan_name, const std::string& by) {
  LaunchRecord& rec = w.record;
  rec.host = this_host();
  rec.plan_name = plan_name;
  rec.operator_name = by;
  rec.started_at_utc = db::utc_now_iso8601();
  rec.log_file = impl_->launches_dir / (rec.id + ".jsonl");
  rec.err_file = impl_->launches_dir / (rec.id + ".err");
  const fs::path folder = impl_->plans_dir / rec.id;
  if (auto st = ensure_private_dir(folder); !st) return st;
  rec.plan_file = folder / plan_name;
  {
    std::ofstream f(rec.plan_file, std::ios::binary);
    f << plan.source_text;
    if (!f) return fatal(rec.plan_file.string() + ": cannot write the plan");
  }
  SpawnSpec spec{options_.ats_program,
                 {"run", rec.plan_file.string(), "--db", fs::absolute(options_.db_path).string(), "--json"},
                 rec.log_file,
                 rec.err_file};
  // The start form's operator is the run's (`ats run --operator`), whatever the plan says.
  if (!by.empty()) spec.args.insert(spec.args.end(), {"--operator", by});
  auto pid = spawn_detached(spec);
  if (!pid) return std::unexpected(pid.error());
  rec.pid = pid.value();
  w.log.emplace(rec.log_file);
  // Without its record a restarted ats serve would not find the run; the run itself
  // goes on either way, so a failure here is reported and not fatal.
  if (auto st = save_launch(impl_->launches_dir, rec); !st) std::fprintf(stderr, "ats serve: %s\n", st.error().message.c_str());
  return {};
}

thermal::Status Supervisor::act(db::RowId run_id, RunAction action, const std::string& by, const std::string& remote) {
  std::shared_ptr<Watch> w;
  {
    std::lock_guard lock(impl_->mutex);
    w = impl_->live_watch_locked(run_id);
  }
  if (!w) return fatal("run " + std::to_string(run_id) + " is not live in this ats serve");
  pid_t pid = 0;
  double time_s = 0.0;
  {
    std::lock_guard lock(w->mutex);
    if (w->ended) return fatal("run " + std::to_string(run_id) + " has ended");
    pid = w->record.pid;
    if (w->view) time_s = std::max(0.0, w->view->time_s());
    if (!w->own_child && !Impl::holder_alive(*w)) return fatal("run " + std::to_string(run_id) + ": its process is gone");
  }
  if (auto st = record_operator_event(options_.db_path, run_id, time_s, std::string(action_name(action)) + " request", by,
                                      remote);
      !st)
    return fatal("run " + std::to_string(run_id) + ": cannot store the operator event: " + st.error().message);
  const int sig = action == RunAction::pause ? SIGUSR1 : action == RunAction::resume ? SIGUSR2 : SIGINT;
  if (::kill(pid, sig) != 0) return fatal("run " + std::to_string(run_id) + ": cannot signal pid " + std::to_string(pid));
  return {};
}

bool Supervisor::is_live(db::RowId run_id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->live_watch_locked(run_id) != nullptr;
}

json Supervisor::live_runs() const {
  json out = json::array();
  std::lock_guard lock(impl_->mutex);
  for (const auto& w : impl_->watches) {
    std::lock_guard wl(w->mutex);
    if (!w->view || w->ended) continue;
    json b = w->view->brief();
    b["launch"] = w->record.id;
    b["pid"] = w->record.pid;
    b["plan"] = w->record.plan_name.empty() ? b["plan"] : json(w->record.plan_name);
    out.push_back(b);
  }
  return out;
}

std::shared_ptr<Supervisor::Watch> Supervisor::Impl::live_watch_locked(db::RowId run_id) const {
  for (const auto& w : watches)
    if (w->run_id.load() == run_id) return w;
  return nullptr;
}

std::optional<json> Supervisor::Impl::snapshot_locked(const Watch& w) {
  if (!w.view || w.ended) return std::nullopt;
  json snap = w.view->snapshot();
  snap["live"] = true;
  snap["launch"] = w.record.id;
  snap["pid"] = w.record.pid;
  return snap;
}

std::optional<std::pair<json, std::shared_ptr<Subscriber>>> Supervisor::subscribe(db::RowId run_id) {
  std::lock_guard lock(impl_->mutex);
  auto w = impl_->live_watch_locked(run_id);
  if (!w) return std::nullopt;
  std::lock_guard wl(w->mutex);  // no update is published between the snapshot and the subscription
  auto snap = Impl::snapshot_locked(*w);
  if (!snap) return std::nullopt;
  auto sub = w->broadcast.subscribe(sse_frame("snapshot", *snap));
  return std::make_pair(std::move(*snap), std::move(sub));
}

std::optional<json> Supervisor::live_snapshot(db::RowId run_id) const {
  std::lock_guard lock(impl_->mutex);
  auto w = impl_->live_watch_locked(run_id);
  if (!w) return std::nullopt;
  std::lock_guard wl(w->mutex);
  return Impl::snapshot_locked(*w);
}

void Supervisor::close_subscribers() {
  std::lock_guard lock(impl_->mutex);
  for (const auto& w : impl_->watches) w->broadcast.close_all();
}

db::Result<json> snapshot_of_stored_run(db::Database& db, db::RowId run_id) {
  auto view = RunView::open(db, run_id);
  if (!view) return std::unexpected(view.error());
  RunTail tail(run_id);
  db::RunStatus status = db::RunStatus::running;
  for (bool more = true; more;) {
    auto delta = tail.poll(db);
    if (!delta) return std::unexpected(delta.error());
    (void)view.value().apply_delta(delta.value());
    status = delta.value().status;
    more = delta.value().more;
  }
  if (status != db::RunStatus::running) (void)view.value().mark_ended(status, "");
  json snap = view.value().snapshot();
  snap["live"] = false;
  auto dead = held_by_a_dead_process(db, run_id, db::unix_now_s());
  if (!dead) return std::unexpected(dead.error());
  if (dead.value()) show_interrupted(snap);
  return snap;
}

db::Status record_operator_event(const fs::path& db_path, db::RowId run_id, double time_s, const std::string& what,
                                 const std::string& by, const std::string& remote, const json& extra) {
  auto database = db::Database::open(db_path);
  if (!database) return std::unexpected(database.error());
  json detail = extra;
  detail["action"] = what;
  detail["by"] = by;
  detail["via"] = "ats serve";
  detail["remote"] = remote;
  db::NewEvent e;
  e.run_id = run_id;
  e.time_s = time_s;
  e.kind = db::EventKind::operator_action;
  e.message = what + " by " + by + " (ats serve, " + remote + ")";
  e.detail_json = detail.dump(-1, ' ', false, json::error_handler_t::replace);
  auto r = db::add_event(database.value(), e);
  if (!r) return std::unexpected(r.error());
  return {};
}

}  // namespace ats::station::serve
