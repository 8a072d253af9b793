// cmd_demo.cpp — `ats demo [--db FILE] [--plan PLAN]`: the main job on the virtual rig.
//
// 1. Loads the demo plan (fixtures/plans/demo.toml: 4 devices, −40…+70 °C at
//    1 °C/min with soaks, two positions) and prints its timeline.
// 2. Starts the virtual rig in this process, in stepped time: the chamber
//    simulator behind Modbus TCP on 127.0.0.1 and the SCPI scanner and
//    positioner on pseudo-terminals at the plan's device paths.
// 3. Runs `ats run PLAN --db FILE --chamber <rig endpoint>` as a child process
//    (the station proper: it cannot tell the rig from hardware except by the
//    endpoints) and waits for it; the run advances the rig's time itself.
// 4. Prints where everything went: database file, run GUID, queries to try.
// Fit, report and export join this sequence as those issues land.
// Exit code: the run's (0 completed; 1 bad plan / device failed; 3 runtime).
#include "command_registry.hpp"

#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/station/plan.hpp"
#include "ats/station/rig.hpp"
#include "ats/thermal/timeline.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string plan_path = std::string(ATS_SOURCE_DIR) + "/fixtures/plans/demo.toml";
  std::string db_path;
};

/// Run this executable with `args`; returns its exit code (or 128+signal).
int run_self(const std::vector<std::string>& args) {
  std::vector<std::string> argv_text{"/proc/self/exe"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return ats::app::kExitRuntime;
  if (pid == 0) {
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_demo(const DemoArgs& args) {
  const fs::path db_path = args.db_path.empty() ? ats::db::default_database_path() : fs::path(args.db_path);

  std::cout << "== ATS demo\n== 1/3 plan " << args.plan_path << "\n";
  const auto loaded = ats::station::load_plan(args.plan_path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::cerr << ats::station::format_plan_error(e) << "\n";
    return ats::app::kExitBadInput;
  }
  const auto& plan = *loaded.plan;
  if (auto timeline = ats::thermal::build_timeline(plan.profile, plan.limits)) {
    std::cout << ats::thermal::format_timeline(timeline.value());
  } else {
    std::cerr << args.plan_path << ": profile: " << timeline.error().message << "\n";
    return ats::app::kExitBadInput;
  }

  std::cout << "== 2/3 virtual rig (stepped time)\n";
  ats::station::RigOptions rig_options;
  rig_options.params_dir = ats::station::default_rig_params_dir();
  rig_options.stepped = true;
  rig_options.plan = plan;
  rig_options.port = 0;  // a free port: the run is told the endpoint below
  auto rig = ats::station::VirtualRig::start(rig_options);
  if (!rig.is_ok()) {
    std::cerr << "ats demo: virtual rig: " << rig.error().message << "\n";
    return ats::app::kExitRuntime;
  }
  auto rig_owner = rig.take();
  std::cout << rig_owner->endpoints_json() << "\n";

  std::cout << "== 3/3 run (station process: ats run)\n" << std::flush;
  const auto started = std::chrono::steady_clock::now();
  const int code = run_self({"run", args.plan_path, "--db", db_path.string(), "--clock", "rig", "--chamber",
                             rig_owner->endpoints().chamber});
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  rig_owner.reset();

  std::cout << "\n== demo finished in " << wall_s << " s wall, run exit code " << code << "\n";
  std::cout << "database: " << fs::absolute(db_path).string() << "\n";
  if (auto db = ats::db::Database::open(db_path); db.is_ok()) {
    std::cout << "try:\n"
              << "  sqlite3 " << db_path.string() << " 'SELECT * FROM v_run_summary ORDER BY run_id DESC LIMIT 1'\n"
              << "  build/bin/ats db info --db " << db_path.string() << "\n";
  }
  return code;
}

}  // namespace

ATS_REGISTER_COMMAND("demo", 90, [](CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  auto* sub = app.add_subcommand("demo", "Run the demo plan on the virtual rig into the database");
  sub->add_option("--plan", args->plan_path, "plan to run (default fixtures/plans/demo.toml)");
  sub->add_option("--db", args->db_path, "database file (default $ATS_DB, else out/ats.db)");
  ats::app::set_run(sub, [args] { return run_demo(*args); });
});
