// run_lease.hpp — this process's lease on a run (db/leases.hpp), kept alive
// by a heartbeat thread on its own store connection.
//
// acquire() starts a session holding the run's lease (a stale lease — its
// process gone — is taken over, and taken_over() says whose). Every
// kHeartbeat_s of wall time the thread renews it with the run time last
// given to set_run_time_s(). When a renewal finds the lease gone (another
// process took it over, believing this one dead) on_lost is called once, from
// the heartbeat thread: the caller must stop driving the run. end() ends the
// session with the run's final state; the destructor stops the heartbeat
// without ending it (a crash leaves the lease for the next resume to take over).
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/leases.hpp"

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace ats::station {

class RunLease {
 public:
  /// Wall time between heartbeats, s (db::kLeaseStaleAfter_s is many of these).
  static constexpr double kHeartbeat_s = 2.0;

  /// Take the lease through `db` (this thread's connection) and start the
  /// heartbeat on a new connection to `db_path`. Fails with the store's error;
  /// ErrorCode::held names the live holder (pid, host).
  [[nodiscard]] static db::Result<std::unique_ptr<RunLease>> acquire(db::Database& db, const std::filesystem::path& db_path,
                                                                     const db::NewSession& session);
  ~RunLease();
  RunLease(const RunLease&) = delete;             // owns a thread and a connection
  RunLease& operator=(const RunLease&) = delete;

  db::RowId run_id() const { return run_id_; }
  int session() const { return session_; }
  /// The stale session this one took over, if any.
  const std::optional<db::RunSession>& taken_over() const { return taken_over_; }

  /// Run time to store with the next heartbeat, s (any thread).
  void set_run_time_s(double t_s) { run_time_s_.store(t_s); }
  /// Called once, from the heartbeat thread, when the lease was found gone.
  void on_lost(std::function<void()> f);
  bool lost() const { return lost_.load(); }

  /// Stop the heartbeat and end the session with `reason` (the final state).
  [[nodiscard]] db::Status end(db::Database& db, std::string_view reason);

 private:
  RunLease() = default;
  void beat();
  void stop();

  db::RowId run_id_ = 0;
  int session_ = 0;
  std::optional<db::RunSession> taken_over_;
  std::optional<db::Database> heartbeat_db_;
  std::atomic<double> run_time_s_{std::nan("")};
  std::atomic<bool> lost_{false};
  std::function<void()> on_lost_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace ats::station
