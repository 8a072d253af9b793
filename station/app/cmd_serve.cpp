// cmd_serve.cpp — `ats serve [--db FILE] [--listen 127.0.0.1:8470] [--plans DIR]`:
// the operator's station page (station/serve, docs/station-ui.md).
//
// Prints where it listens, the token actions need (and the file it is kept in), the
// runs it re-attached to, then serves until SIGINT / SIGTERM / SIGHUP. Stopping it
// never stops a run: each run is its own `ats run` process, found again by the next
// `ats serve`. Exit codes: 0 stopped by a signal; 1 bad --listen, --plans or token
// file; 3 the database or the address could not be opened.
#include "command_registry.hpp"

#include "ats/db/database.hpp"
#include "ats/station/serve/server.hpp"

#include <pthread.h>
#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

namespace {

namespace fs = std::filesystem;

struct ServeArgs {
  std::string db_path;
  std::string listen = "127.0.0.1:8470";
  std::string plans_dir;
};

fs::path default_plans_dir() {
  if (const char* env = std::getenv("ATS_PLANS"); env && *env) return env;
  return fs::path(ATS_SOURCE_DIR) / "fixtures" / "plans";
}

int run_serve(const ServeArgs& a) {
  using namespace ats::station::serve;
  auto listen = parse_listen(a.listen);
  if (!listen) {
    std::cerr << "ats serve: " << listen.error().message << "\n";
    return ats::app::kExitUsage;
  }
  ServerOptions o;
  o.db_path = a.db_path.empty() ? ats::db::default_database_path() : fs::path(a.db_path);
  o.plans_dir = a.plans_dir.empty() ? default_plans_dir() : fs::path(a.plans_dir);
  o.listen = listen.value();
  std::error_code ec;
  o.ats_program = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    std::cerr << "ats serve: /proc/self/exe: " << ec.message() << "\n";
    return ats::app::kExitRuntime;
  }

  // Stop signals go to one waiting thread only (blocked everywhere else, also in
  // the server's threads, which inherit this mask; the runs get a clean mask).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&stop_signals, s);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto server = Server::open(o);
  if (!server) {
    const std::string& m = server.error().message;
    std::cerr << "ats serve: " << m << "\n";
    const bool bad_input = m.starts_with("--plans") || m.find("/token") != std::string::npos;
    return bad_input ? ats::app::kExitBadInput : ats::app::kExitRuntime;
  }
  Server& s = *server.value();
  std::cout << "ats serve: " << s.url() << "  (database " << fs::absolute(o.db_path).string() << ", plans "
            << fs::absolute(o.plans_dir).string() << ")\n"
            << "token: " << s.token() << "  (kept in " << s.token_file().string()
            << ", mode 0600; start, pause, resume and abort need it)\n"
            << "open with the token: " << s.url() << "#token=" << s.token() << "\n";
  if (!is_loopback(o.listen.host))
    std::cout << "note: listening on " << o.listen.host
              << ": anyone who can reach this address can watch; actions still need the token\n";
  for (const auto& n : s.startup_notes()) std::cout << n << "\n";
  std::cout << std::flush;

  std::thread waiter([&s, stop_signals] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    std::cout << "ats serve: stopping (" << strsignal(sig) << "); runs go on and are found again by the next ats serve"
              << std::endl;
    s.stop();
  });
  s.run();
  // run() also returns when listening fails after the bind; wake the waiter then.
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("serve", 85, [](CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  auto* sub = app.add_subcommand("serve", "The operator's station page: start, watch and steer runs in a browser");
  sub->add_option("--db", args->db_path, "database file (default $ATS_DB, else out/ats.db)");
  sub->add_option("--listen", args->listen, "HOST:PORT to listen on (default 127.0.0.1:8470; port 0 = any free port)");
  sub->add_option("--plans", args->plans_dir, "folder of the plans that can be started (default $ATS_PLANS, else fixtures/plans)");
  ats::app::set_run(sub, [args] { return run_serve(*args); });
});
