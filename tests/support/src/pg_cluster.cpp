// pg_cluster.cpp — throw-away PostgreSQL server (see ats/test/pg_cluster.hpp).
#include "ats/test/pg_cluster.hpp"

#include "ats/test/child.hpp"
#include "ats/test/files.hpp"

#include <libpq-fe.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace ats::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUnprivilegedUser = "nobody";  // initdb and the server refuse root
constexpr int kStartAttempts = 5;                    // a free port can be taken before we bind it
constexpr auto kCommandLimit = std::chrono::seconds(120);  // initdb on a loaded 2-core machine: ~5 s

fs::path pg_bin() {
  if (const char* d = std::getenv("ATS_PG_BIN"); d != nullptr && *d != '\0') return d;
  return "/usr/lib/postgresql/15/bin";
}

bool as_root() { return ::geteuid() == 0; }

/// Runs a PostgreSQL program (as "nobody" when we are root); returns its exit code and output.
Ran run_pg(const std::string& program, const std::vector<std::string>& args) {
  std::vector<std::string> argv;
  fs::path exe = pg_bin() / program;
  if (as_root()) {
    argv = {"-u", kUnprivilegedUser, "--", exe.string()};
    exe = fs::exists("/usr/sbin/runuser") ? "/usr/sbin/runuser" : "/sbin/runuser";
  }
  argv.insert(argv.end(), args.begin(), args.end());
  SpawnOptions o;
  o.merge_stderr = true;
  Child c = Child::spawn(exe, argv, o);
  Ran r;
  r.code = c.wait(kCommandLimit);
  r.out = c.stdout_text();
  return r;
}

void give_to_server_user(const fs::path& p) {
  if (!as_root()) return;
  const passwd* pw = ::getpwnam(kUnprivilegedUser);
  if (pw == nullptr) throw std::runtime_error(std::string("PgCluster: no user '") + kUnprivilegedUser + "' to run PostgreSQL as");
  if (::chown(p.c_str(), pw->pw_uid, pw->pw_gid) != 0)
    throw std::runtime_error("PgCluster: chown " + p.string() + ": " + std::strerror(errno));
}

void copy_tree(const fs::path& from, const fs::path& to) {
  // cp -a keeps the owner (nobody) and the 0700 mode PostgreSQL insists on.
  SpawnOptions o;  // not a designated initializer: g++ 12 warns of each member it leaves out
  o.merge_stderr = true;
  Child c = Child::spawn("/bin/cp", {"-a", from.string(), to.string()}, o);
  if (c.wait(kCommandLimit) != 0) throw std::runtime_error("PgCluster: cp -a " + from.string() + ": " + c.stdout_text());
}

/// The initdb of this build tree, made once under a file lock: build/test-pg-template/data.
fs::path template_data() {
  const fs::path root = bin_dir().parent_path() / "test-pg-template";
  const fs::path data = root / "data";
  const Ran version = run_pg("postgres", {"--version"});
  const std::string stamp = version.out;
  std::error_code ec;
  fs::create_directories(root, ec);
  const int lock = ::open((root.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
  if (lock < 0) throw std::runtime_error("PgCluster: cannot open " + root.string() + ".lock: " + std::strerror(errno));
  ::flock(lock, LOCK_EX);
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }
  } unlock{lock};
  if (fs::exists(data / "PG_VERSION") && fs::exists(root / "stamp") && read_file(root / "stamp") == stamp) return data;
  fs::remove_all(data, ec);
  TempDir work("ats-pginit");
  give_to_server_user(work.path());
  const Ran init = run_pg("initdb", {"-D", (work.path() / "data").string(), "-U", "postgres", "--auth-local=trust",
                                     "--auth-host=scram-sha-256", "-N", "-E", "UTF8", "--locale=C"});
  if (init.code != 0)
    throw std::runtime_error("PgCluster: initdb failed (exit " + std::to_string(init.code) + "; is " +
                             work.path().string() + " reachable by '" + kUnprivilegedUser + "'?): " + init.out);
  copy_tree(work.path() / "data", data);
  write_file(root / "stamp", stamp);
  return data;
}

int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (s >= 0) ::close(s);
    throw std::runtime_error(std::string("PgCluster: no free port: ") + std::strerror(errno));
  }
  ::close(s);
  return ntohs(a.sin_port);
}

struct Conn {
  PGconn* c;
  ~Conn() { PQfinish(c); }
};

}  // namespace

PgCluster::PgCluster(PgClusterOptions options) : dir_("ats-pg"), options_(options) {
  give_to_server_user(dir_.path());
  copy_tree(template_data(), dir_.path() / "data");
  std::string conf = read_file(dir_.path() / "data" / "postgresql.conf");
  conf += "\ninclude 'ats_test.conf'\n";
  write_file(dir_.path() / "data" / "postgresql.conf", conf);
  for (int attempt = 1;; ++attempt) {
    port_ = free_port();
    try {
      start_server();
      return;
    } catch (const std::runtime_error&) {
      if (attempt >= kStartAttempts || log().find("could not bind") == std::string::npos) throw;
    }
  }
}

PgCluster::~PgCluster() {
  if (running_) (void)run_pg("pg_ctl", {"-D", (dir_.path() / "data").string(), "-m", "immediate", "-w", "stop"});
}

void PgCluster::start_server() {
  const bool d = options_.durable;
  std::string conf = "listen_addresses = '127.0.0.1'\n"
                     "port = " + std::to_string(port_) + "\n"
                     "unix_socket_directories = '" + dir_.path().string() + "'\n"
                     "fsync = " + (d ? "on" : "off") + "\n"
                     "synchronous_commit = " + (d ? "on" : "off") + "\n"
                     "full_page_writes = " + (d ? "on" : "off") + "\n"
                     "shared_buffers = 64MB\n"
                     "max_connections = 40\n"
                     "log_min_messages = warning\n";
  const fs::path file = dir_.path() / "data" / "ats_test.conf";
  write_file(file, conf);
  ::chmod(file.c_str(), 0644);
  const Ran r = run_pg("pg_ctl", {"-D", (dir_.path() / "data").string(), "-l", (dir_.path() / "server.log").string(),
                                  "-w", "-t", "60", "start"});
  if (r.code != 0) throw std::runtime_error("PgCluster: pg_ctl start failed: " + r.out + "\n" + log());
  running_ = true;
}

void PgCluster::stop() {
  if (!running_) return;
  const Ran r = run_pg("pg_ctl", {"-D", (dir_.path() / "data").string(), "-m", "immediate", "-w", "stop"});
  if (r.code != 0) throw std::runtime_error("PgCluster: pg_ctl stop failed: " + r.out);
  running_ = false;
}

void PgCluster::start() {
  if (!running_) start_server();
}

std::string PgCluster::log() const {
  std::error_code ec;
  const fs::path p = dir_.path() / "server.log";
  return fs::exists(p, ec) ? read_file(p) : std::string();
}

std::string PgCluster::tcp_url(std::string_view db, std::string_view user) const {
  return "postgresql://" + std::string(user) + "@127.0.0.1:" + std::to_string(port_) + "/" + std::string(db);
}

std::string PgCluster::admin_url(std::string_view db) const {
  return "postgresql:///" + std::string(db) + "?host=" + dir_.path().string() + "&port=" + std::to_string(port_) +
         "&user=postgres";
}

void PgCluster::exec(std::string_view db, std::string_view sql) const {
  Conn c{PQconnectdb(admin_url(db).c_str())};
  if (PQstatus(c.c) != CONNECTION_OK) throw std::runtime_error("PgCluster: connect " + admin_url(db) + ": " + PQerrorMessage(c.c));
  PGresult* r = PQexec(c.c, std::string(sql).c_str());
  const auto st = PQresultStatus(r);
  const std::string msg = PQresultErrorMessage(r);
  PQclear(r);
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK)
    throw std::runtime_error("PgCluster: " + std::string(sql.substr(0, 80)) + ": " + msg);
}

std::string PgCluster::query_text(std::string_view db, std::string_view sql) const {
  Conn c{PQconnectdb(admin_url(db).c_str())};
  if (PQstatus(c.c) != CONNECTION_OK) throw std::runtime_error("PgCluster: connect " + admin_url(db) + ": " + PQerrorMessage(c.c));
  PGresult* r = PQexec(c.c, std::string(sql).c_str());
  if (PQresultStatus(r) != PGRES_TUPLES_OK) {
    const std::string msg = PQresultErrorMessage(r);
    PQclear(r);
    throw std::runtime_error("PgCluster: " + std::string(sql.substr(0, 80)) + ": " + msg);
  }
  std::string out = PQntuples(r) > 0 && !PQgetisnull(r, 0, 0) ? PQgetvalue(r, 0, 0) : "";
  PQclear(r);
  return out;
}

std::string PgCluster::create_database(std::string_view prefix) {
  const std::string name = std::string(prefix) + "_" + std::to_string(++next_db_);
  exec("postgres", "CREATE DATABASE " + name);
  return name;
}

void PgCluster::set_password(std::string_view role, std::string_view password, const fs::path& pgpass) const {
  const std::string r(role), p(password);
  exec("postgres", "DO $$BEGIN IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = '" + r + "') THEN CREATE ROLE " + r +
                       " LOGIN; END IF; END$$; ALTER ROLE " + r + " LOGIN PASSWORD '" + p + "'");
  std::string lines;
  std::error_code ec;
  if (fs::exists(pgpass, ec)) lines = read_file(pgpass);
  lines += "127.0.0.1:" + std::to_string(port_) + ":*:" + r + ":" + p + "\n";
  write_file(pgpass, lines);
  ::chmod(pgpass.c_str(), 0600);
}

}  // namespace ats::test
