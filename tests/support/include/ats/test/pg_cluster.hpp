// pg_cluster.hpp — a throw-away PostgreSQL 15 server for one test process or bench.
//
// PgCluster() makes a cluster in a fresh $TMPDIR folder and starts it on a free port
// (listening on 127.0.0.1 and on a unix socket in that folder), with
//   - superuser "postgres", trusted over the unix socket only (admin_url());
//   - every other login by password (scram-sha-256) over TCP (tcp_url()), so tests
//     exercise the libpq password file the way a station does;
//   - fsync off unless PgClusterOptions::durable (tests do not need crash safety of
//     the server's own files; benchmarks measure with it on).
// initdb refuses to run as root: when the process is root, initdb and pg_ctl run as
// the unprivileged user "nobody" (runuser), which owns the cluster folder. One initdb
// per build tree is kept (build/test-pg-template, made under a file lock the first
// time) and copied for each cluster: a cluster starts in about half a second.
// The destructor stops the server (immediate) and removes the folder.
// Failures to set up throw std::runtime_error with the server's log: a test that needs
// a server cannot run without one (ATS's own code reports errors as values).
#pragma once

#include "ats/test/temp_dir.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace ats::test {

struct PgClusterOptions {
  bool durable = false;  ///< fsync and synchronous_commit on (benchmarks)
};

class PgCluster {
 public:
  explicit PgCluster(PgClusterOptions options = {});
  ~PgCluster();
  PgCluster(const PgCluster&) = delete;             // owns a server process and its folder
  PgCluster& operator=(const PgCluster&) = delete;

  int port() const { return port_; }
  const std::filesystem::path& socket_dir() const { return dir_.path(); }

  /// postgresql://USER@127.0.0.1:PORT/DB — password login (from PGPASSFILE).
  std::string tcp_url(std::string_view db, std::string_view user) const;
  /// postgresql:///DB?host=SOCKETDIR&port=PORT&user=postgres — the superuser, no password.
  std::string admin_url(std::string_view db = "postgres") const;

  /// A new empty database (name `prefix` + a counter); returns its name.
  std::string create_database(std::string_view prefix = "ats");
  /// Runs `sql` as the superuser on `db`; throws std::runtime_error with the server's message.
  void exec(std::string_view db, std::string_view sql) const;
  /// The first field of the first row of `sql` as text ("" when no row or NULL).
  std::string query_text(std::string_view db, std::string_view sql) const;
  /// Sets (or creates) login `role` with `password` and appends its line to the libpq
  /// password file `pgpass` (created with mode 0600), for TCP logins on this server.
  void set_password(std::string_view role, std::string_view password, const std::filesystem::path& pgpass) const;

  /// Stops the server at once (pg_ctl stop -m immediate): the network outage of a test.
  void stop();
  /// Starts it again on the same port and socket.
  void start();
  bool running() const { return running_; }
  /// The server's log so far (for failure messages).
  std::string log() const;

 private:
  void start_server();
  TempDir dir_;
  PgClusterOptions options_;
  int port_ = 0;
  bool running_ = false;
  int next_db_ = 0;
};

}  // namespace ats::test
