// run_lease.cpp — the run's lease and its heartbeat thread (run_lease.hpp).
#include "ats/station/run/run_lease.hpp"

#include <chrono>
#include <cmath>

namespace ats::station {

db::Result<std::unique_ptr<RunLease>> RunLease::acquire(db::Database& db, const std::filesystem::path& db_path,
                                                        const db::NewSession& session) {
  auto got = db::acquire_run_lease(db, session);
  if (!got) return std::unexpected(got.error());
  auto beat_db = db::Database::open(db_path);
  if (!beat_db) {
    (void)db::end_run_lease(db, session.run_id, got.value().session, "heartbeat connection failed");
    return std::unexpected(beat_db.error());
  }
  auto lease = std::unique_ptr<RunLease>(new RunLease());
  lease->run_id_ = session.run_id;
  lease->session_ = got.value().session;
  lease->taken_over_ = got.value().taken_over;
  lease->heartbeat_db_.emplace(std::move(beat_db).value());
  RunLease* self = lease.get();
  lease->thread_ = std::thread([self] { self->beat(); });
  return lease;
}

RunLease::~RunLease() { stop(); }

void RunLease::on_lost(std::function<void()> f) {
  std::lock_guard lock(mutex_);
  on_lost_ = std::move(f);
}

void RunLease::beat() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, std::chrono::duration<double>(kHeartbeat_s), [this] { return stopping_; });
    if (stopping_) break;
    const double t = run_time_s_.load();
    lock.unlock();
    auto st = db::renew_run_lease(*heartbeat_db_, run_id_, session_,
                                  std::isfinite(t) ? std::optional<double>(t) : std::nullopt);
    lock.lock();
    // busy/io: try again next beat; held: someone else drives the run now.
    if (!st && st.error().code == db::ErrorCode::held && !lost_.exchange(true) && on_lost_) on_lost_();
  }
}

void RunLease::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

db::Status RunLease::end(db::Database& db, std::string_view reason) {
  stop();
  if (lost_.load()) return {};  // another session holds the run: ours ended when it was taken over
  const double t = run_time_s_.load();
  if (std::isfinite(t)) (void)db::renew_run_lease(db, run_id_, session_, t);
  return db::end_run_lease(db, run_id_, session_, reason);
}

}  // namespace ats::station
