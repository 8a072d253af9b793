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
// 4. Analysis, each as its own `ats` command on the stored run (what a user
//    would type): `ats fit --run ID`, `ats report --run ID`, `ats report
//    --device SN` for the first device, from the second run on `ats trend
//    --device SN --param bias_tref_g --html …` (the trend page beside the run
//    reports), `ats export --device SN --format bin` for every device.
//    `--run-only` stops after step 3.
// 5. Prints where everything went: database, report files, coefficient blobs
//    (reports/ and export/ beside the database: out/ for the default out/ats.db),
//    and what to try next, `ats serve` on the same database among it.
// Exit code: the run's (0 completed; 1 bad plan / device failed; 3 runtime),
// else the first failing analysis step's.
#include "command_registry.hpp"

#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/rig/rig.hpp"
#include "ats/thermal/timeline.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string plan_path = std::string(ATS_SOURCE_DIR) + "/fixtures/plans/demo.toml";
  std::string db_path;
  bool run_only = false;
  std::optional<std::uint64_t> rig_seed;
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

/// How many runs of device `serial` have fitted parameters (0 when the store cannot say).
std::int64_t runs_with_parameters(const fs::path& db_path, const std::string& serial) {
  ats::db::OpenOptions ro;
  ro.read_only = true;
  auto db = ats::db::Database::open(db_path, ro);
  if (!db) return 0;
  auto st = ats::db::Statement::prepare(
      db.value(), "SELECT count(DISTINCT p.run_id) FROM run_parameters p JOIN devices d ON d.id = p.device_id "
                  "WHERE d.serial = ? AND p.name = 'bias_tref_g'");
  if (!st) return 0;
  st.value().bind(1, serial);
  return st.value().step_row() ? st.value().column_int(0) : 0;
}

std::string trend_page_name(const std::string& serial) { return "trend-" + serial + "-bias_tref_g.html"; }

/// Step 4: fit, reports and export of run `run_id`, each a separate `ats`
/// command. Returns 0 or the first failing step's exit code.
int run_analysis(const fs::path& db_path, std::int64_t run_id, const ats::station::Plan& plan) {
  const std::string db = db_path.string();
  const fs::path out_dir = fs::absolute(db_path).parent_path();
  const std::string run = std::to_string(run_id);
  // The folders the analysis writes into (ats report / export refuse a folder that does not exist).
  std::error_code ec;
  for (const char* folder : {"reports", "export"}) {
    fs::create_directories(out_dir / folder, ec);
    if (ec) {
      std::cerr << "ats demo: " << (out_dir / folder).string() << ": cannot create folder: " << ec.message() << "\n";
      return ats::app::kExitRuntime;
    }
  }
  std::cout << "\n== 4/4 analysis of run " << run << "\n-- ats fit --run " << run << "\n" << std::flush;
  if (int c = run_self({"fit", "--run", run, "--db", db}); c != 0) return c;
  std::cout << "-- ats report --run " << run << "\n" << std::flush;
  if (int c = run_self({"report", "--run", run, "--db", db, "-o", (out_dir / "reports" / ("run-" + run + ".html")).string()});
      c != 0) {
    return c;
  }
  if (!plan.devices.empty()) {
    std::cout << "-- ats report --device " << plan.devices.front().serial << "\n" << std::flush;
    const std::string& serial = plan.devices.front().serial;
    if (int c = run_self({"report", "--device", serial, "--db", db, "-o",
                          (out_dir / "reports" / ("device-" + serial + ".html")).string()});
        c != 0) {
      return c;
    }
  }
  if (!plan.devices.empty() && runs_with_parameters(db_path, plan.devices.front().serial) >= 2) {
    // Two or more runs of a unit: its trend page beside the run reports (links to run-<ID>.html work).
    const std::string& serial = plan.devices.front().serial;
    std::cout << "-- ats trend --device " << serial << " --param bias_tref_g\n" << std::flush;
    if (int c = run_self({"trend", "--device", serial, "--param", "bias_tref_g", "--db", db, "--html",
                          (out_dir / "reports" / trend_page_name(serial)).string()});
        c != 0) {
      return c;
    }
  }
  for (const auto& device : plan.devices) {
    std::cout << "-- ats export --device " << device.serial << " --format bin\n" << std::flush;
    if (int c = run_self({"export", "--device", device.serial, "--format", "bin", "--by", "ats-demo", "--db", db, "-o",
                          (out_dir / "export").string() + "/"});
        c != 0) {
      return c;
    }
  }
  return 0;
}

int run_demo(const DemoArgs& args) {
  const fs::path db_path = args.db_path.empty() ? ats::db::default_database_path() : fs::path(args.db_path);

  std::cout << "== ATS demo\n== 1/4 plan " << args.plan_path << "\n";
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

  std::cout << "== 2/4 virtual rig (stepped time)\n";
  ats::station::RigOptions rig_options;
  rig_options.params_dir = ats::station::default_rig_params_dir();
  rig_options.stepped = true;
  rig_options.plan = plan;
  rig_options.port = 0;  // a free port: the run is told the endpoint below
  rig_options.run_seed = args.rig_seed;
  auto rig = ats::station::VirtualRig::start(rig_options);
  if (!rig.has_value()) {
    std::cerr << "ats demo: virtual rig: " << rig.error().message << "\n";
    return ats::app::kExitRuntime;
  }
  auto rig_owner = std::move(rig).value();
  std::cout << rig_owner->endpoints_json() << "\n";

  std::cout << "== 3/4 run (station process: ats run)\n" << std::flush;
  const auto started = std::chrono::steady_clock::now();
  const int code = run_self({"run", args.plan_path, "--db", db_path.string(), "--clock", "rig", "--chamber",
                             rig_owner->endpoints().chamber});
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  rig_owner.reset();

  // The run just stored is the newest one (this demo's station process wrote it).
  std::int64_t run_id = 0;
  if (auto db = ats::db::Database::open(db_path); db.has_value()) {
    if (auto id = db.value().query_int("SELECT coalesce(max(id), 0) FROM runs"); id.has_value()) run_id = id.value();
  }
  int analysis_code = 0;
  // A device that failed its verdict (exit 1) is still analysed: that is when the
  // report matters most. A runtime failure (3) leaves nothing worth fitting.
  if (!args.run_only && run_id > 0 && (code == 0 || code == ats::app::kExitBadInput)) {
    analysis_code = run_analysis(db_path, run_id, plan);
  }

  std::cout << "\n== demo finished in " << wall_s << " s wall (run), run exit code " << code << "\n";
  std::cout << "database: " << fs::absolute(db_path).string() << " (run " << run_id << ")\n";
  if (!args.run_only && analysis_code == 0 && run_id > 0) {
    const fs::path out_dir = fs::absolute(db_path).parent_path();
    const std::string serial = plan.devices.empty() ? "SN" : plan.devices.front().serial;
    std::cout << "reports:  " << (out_dir / "reports").string() << "/run-" << run_id << ".html, device-" << serial
              << ".html";
    if (runs_with_parameters(db_path, serial) >= 2) std::cout << ", " << trend_page_name(serial);
    std::cout << "\n"
              << "blobs:    " << (out_dir / "export").string() << "/<serial>-fit<id>.bin\n";
  }
  std::cout << "try:\n"
            << "  sqlite3 " << db_path.string() << " 'SELECT * FROM v_run_summary ORDER BY run_id DESC LIMIT 1'\n"
            << "  build/bin/ats trend --device " << (plan.devices.empty() ? "SN" : plan.devices.front().serial)
            << " --param bias_tref_g --db " << db_path.string()
            << "   (needs two or more runs: run the demo again; the demo then writes the trend page too)\n"
            << "  build/bin/ats trend-gen --db out/trend.db && build/bin/ats trend --lot TLOT-01 --param bias_tref_g"
               " --db out/trend.db\n"
            << "  build/bin/ats plan check " << args.plan_path << "\n"
            << "  build/bin/ats serve --db " << db_path.string()
            << "   (the station page on http://127.0.0.1:8470/: this run, its devices, starting runs; docs/station-ui.md)\n";
  return code != 0 ? code : analysis_code;
}

}  // namespace

ATS_REGISTER_COMMAND("demo", 90, [](CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  auto* sub = app.add_subcommand("demo", "Run the demo plan on the virtual rig into the database");
  sub->add_option("--plan", args->plan_path, "plan to run (default fixtures/plans/demo.toml)");
  sub->add_option("--db", args->db_path, "database file (default $ATS_DB, else out/ats.db)");
  sub->add_flag("--run-only", args->run_only, "stop after the run (no fit, reports or export)");
  sub->add_option("--rig-seed", args->rig_seed,
                  "the rig draws the run's run-to-run state from this seed instead of the run's GUID (0 = the "
                  "devices' own seeds): the same demo every time");
  ats::app::set_run(sub, [args] { return run_demo(*args); });
});
