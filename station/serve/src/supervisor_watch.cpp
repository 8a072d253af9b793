// supervisor_watch.cpp — the watcher thread: lines, database and process of every
// live run (supervisor.hpp).
#include "supervisor_state.hpp"

#include "ats/db/repository.hpp"
#include "ats/station/serve/run_leases.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace ats::station::serve {

namespace {

/// A wait of the watcher never exceeds this, so a run's end is seen within it even
/// without a file event (an adopted run that died without writing a last line).
constexpr std::chrono::milliseconds kMaxWait{250};

void drain(int fd) {
  std::array<char, 4096> buf{};
  while (::read(fd, buf.data(), buf.size()) > 0) {
  }
}

/// Why a process ended, from its wait status.
std::string exit_text(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + ::strsignal(WTERMSIG(status));
  return "ended";
}

}  // namespace

void Supervisor::Impl::wake() const {
  const char b = 1;
  (void)!::write(wake_fd[1], &b, 1);
}

void Supervisor::Impl::publish(Watch& w, const std::vector<ViewUpdate>& updates) {
  for (const auto& u : updates) w.broadcast.publish(sse_frame(u.event, u.data));
}

void Supervisor::Impl::on_guid(Watch& w, const std::string& guid) {
  auto run = db::find_run_by_guid(db, guid);
  if (!run) return;  // not committed yet: the next line will try again
  auto view = RunView::open(db, run.value().id);
  if (!view) return;
  w.record.guid = guid;
  w.record.run_id = run.value().id;
  w.run_id.store(run.value().id);
  w.view = std::move(view).value();
  w.tail.emplace(run.value().id);
  for (const auto& l : w.early_lines) (void)w.view->apply_line(l);
  w.early_lines.clear();
  if (!w.record.log_file.empty()) (void)save_launch(launches_dir, w.record);
  w.changed.notify_all();
}

void Supervisor::Impl::poll_database(Watch& w) {
  if (!w.view || !w.tail) return;
  for (int pass = 0; pass < 64; ++pass) {  // bounded: a huge backlog continues next time
    auto delta = w.tail->poll(db);
    if (!delta) return;
    publish(w, w.view->apply_delta(delta.value()));
    if (!w.view->knows_all_devices()) (void)w.view->reload_devices(db);
    if (!delta.value().more) return;
  }
}

void Supervisor::Impl::finish(Watch& w, const std::string& why) {
  if (w.log)
    for (const auto& line : w.log->read_new_lines())
      if (auto l = parse_run_line(line)) {
        if (w.view) publish(w, w.view->apply_line(*l));
      }
  poll_database(w);
  w.ended = true;
  w.end_reason = why;
  if (w.view) {
    const auto run = db::find_run(db, w.view->run_id());
    const db::RunStatus status = run ? run.value().status : db::RunStatus::interrupted;
    // Gone without storing its end (killed, crashed): the run can be resumed.
    if (status == db::RunStatus::running)
      publish(w, w.view->mark_ended(db::RunStatus::interrupted, why + "; " + interrupted_note(w.view->guid())));
    else
      publish(w, w.view->mark_ended(status, why));
  }
  w.broadcast.close_all();
  w.record.ended = true;
  if (!w.record.log_file.empty()) (void)save_launch(launches_dir, w.record);
  w.changed.notify_all();
}

void Supervisor::Impl::step(Watch& w, const SupervisorOptions& options, std::chrono::steady_clock::time_point now) {
  std::lock_guard lock(w.mutex);
  if (w.ended) return;
  if (w.log) {
    for (const auto& text : w.log->read_new_lines()) {
      auto line = parse_run_line(text);
      if (!line) continue;
      if (!w.engine_started && (line->type == RunLineType::progress || line->object.value("type", "") == "state")) {
        w.engine_started = true;
        w.changed.notify_all();
      }
      if (!w.view)
        if (const auto guid = run_guid_of(*line)) on_guid(w, *guid);
      if (w.view) publish(w, w.view->apply_line(*line));
      else w.early_lines.push_back(std::move(*line));
    }
  }
  if (!w.view && !w.record.guid.empty()) on_guid(w, w.record.guid);
  if (now >= w.next_db_poll) {
    poll_database(w);
    w.next_db_poll = now + options.db_poll;
  }
  // Is the process still there? (pid 0: start() has not spawned it yet)
  if (w.record.pid <= 0) return;
  if (w.own_child) {
    int status = 0;
    const pid_t r = ::waitpid(w.record.pid, &status, WNOHANG);
    if (r == w.record.pid) {
      std::string why = exit_text(status);
      if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
        if (const std::string last = last_line_of(w.record.err_file); !last.empty()) why += ": " + last;
      finish(w, why);
    } else if (r < 0 && errno == ECHILD) {
      finish(w, "the station process is gone");
    }
  } else if (!holder_alive(w)) {
    finish(w, "the station process (pid " + std::to_string(w.record.pid) + ") is gone");
  }
}

void Supervisor::Impl::loop(const SupervisorOptions& options) {
  while (!stop.load()) {
    std::array<pollfd, 2> fds{{{inotify_fd, POLLIN, 0}, {wake_fd[0], POLLIN, 0}}};
    const auto wait = std::min(kMaxWait, options.db_poll);
    (void)::poll(fds.data(), fds.size(), static_cast<int>(wait.count()));
    if (inotify_fd >= 0) drain(inotify_fd);
    drain(wake_fd[0]);
    std::vector<std::shared_ptr<Watch>> list;
    {
      std::lock_guard lock(mutex);
      list = watches;
    }
    const auto now = std::chrono::steady_clock::now();
    if (scan_leases.load() && now >= next_lease_scan) {  // runs started elsewhere (a terminal, another UI that died)
      for (const auto& line : adopt_leases(db, /*with_interrupted=*/false)) std::printf("ats serve: %s\n", line.c_str());
      std::fflush(stdout);
      next_lease_scan = now + kLeaseScan;
    }
    for (auto& w : list) step(*w, options, now);
    std::lock_guard lock(mutex);
    std::erase_if(watches, [](const auto& w) {
      std::lock_guard wl(w->mutex);
      return w->ended;
    });
  }
}

}  // namespace ats::station::serve
