// cmd_run.cpp — `ats run PLAN [--db FILE] [--json] [--clock auto|real|rig] [--chamber ENDPOINT]`
//               `ats run --resume RUN [--db FILE] [--json] ...`
//               [--sync [--sync-to URL] [--station-config FILE]]: then `ats sync` (cmd_sync.hpp)
//
// Validates the plan (every error, then exit 1, before anything moves),
// checks the sampling interval against one sample's duration, connects the
// chamber, scanner and positioner, creates the run (GUID) and runs the engine
// (station/include/ats/station/run/engine.hpp) to its end, then — when the plan
// has [acceptance] — fits every device and judges the fit (station/jobs
// run_acceptance.hpp: the firmware residual of the blob `ats export` would
// write), then prints a verdict per device (the station's checks, then the
// acceptance checks). --resume continues an interrupted run from where its data ends,
// with the same GUID and the plan snapshot stored with it.
//
// Operator actions (documented in docs/run-engine.md):
//   SIGINT  (Ctrl-C)   abort: chamber to its safe state, run marked aborted
//   SIGTERM / SIGHUP   stop leaving the run resumable (marked interrupted)
//   SIGUSR1 / SIGUSR2  pause / resume
// Output: a live status line (rewritten with '\r' on a tty, one line per
// second otherwise), or with --json one JSON object per line: "progress",
// "message", then one "verdict" per device and a "summary".
// Exit codes: 0 completed and no device failed; 1 bad plan / infeasible
// sampling / a device failed its verdict; 3 connection or store failure,
// aborted or interrupted run.
#include "central_config.hpp"
#include "cmd_sync.hpp"
#include "command_registry.hpp"

#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/jobs/run_acceptance.hpp"
#include "ats/station/run/engine.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/run/progress.hpp"
#include "ats/station/run/run_db.hpp"
#include "ats/station/run/run_session.hpp"
#include "ats/station/run/version.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

namespace {

using namespace ats;
using station::RunState;

struct RunArgs {
  std::string plan_path;
  std::string db_path;
  std::string resume_guid;
  std::string clock = "auto";
  std::string chamber;
  bool json = false;
  bool sync = false;            ///< --sync: push the finished run to the central store
  std::string sync_to;          ///< --sync-to URL (default: [central] of the station config)
  std::string station_config;   ///< --station-config FILE
};

/// After the run: sync the store when asked (--sync, --sync-to, or [central] sync_after_run).
/// A failed sync leaves the run safe in the local store and does not change the run's exit code.
void sync_if_asked(const RunArgs& a, const std::filesystem::path& db_path) {
  std::string error;
  const auto target = app::resolve_central_target(a.sync_to, a.station_config, error);
  const bool asked = a.sync || !a.sync_to.empty() || (target && target->sync_after_run);
  if (!asked) return;
  if (!target) {
    std::cerr << "ats run: --sync: " << error << "\n";
    return;
  }
  app::SyncArgs s;
  s.to = target->url;
  s.db = db_path.string();
  s.station_config = a.station_config;
  s.json = a.json;
  if (app::run_sync(s) == app::kExitRuntime)
    std::cerr << "ats run: the run is kept in " << db_path.string() << "; `ats sync` later pushes it\n";
}

std::atomic<station::RunEngine*> g_engine{nullptr};

extern "C" void on_signal(int sig) {
  station::RunEngine* e = g_engine.load();
  if (!e) return;
  switch (sig) {
    case SIGINT: e->request_abort(); break;
    case SIGTERM:
    case SIGHUP: e->request_interrupt(); break;
    case SIGUSR1: e->request_pause(); break;
    case SIGUSR2: e->request_resume(); break;
    default: break;
  }
}

void install_signals() {
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2}) sigaction(s, &sa, nullptr);
}

int fail(int code, const std::string& line) {
  std::cerr << "ats run: " << line << "\n";
  return code;
}

double wall_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int run_command(const RunArgs& a) {
  const auto db_path = a.db_path.empty() ? db::default_database_path() : std::filesystem::path(a.db_path);
  // ---- the plan: from the file (checked before the store is touched), or
  // the snapshot of the run being resumed ----
  std::optional<db::RunRecord> resumed;
  station::PlanLoadResult loaded;
  if (a.resume_guid.empty()) {
    if (a.plan_path.empty()) return fail(app::kExitUsage, "give a PLAN file, or --resume RUN");
    loaded = station::load_plan(a.plan_path);
    if (!loaded.ok()) {
      for (const auto& e : loaded.errors) std::cerr << station::format_plan_error(e) << "\n";
      return app::kExitBadInput;
    }
  }
  auto database = db::Database::open(db_path);
  if (!database) return fail(app::kExitRuntime, database.error().message);
  db::Database& dbh = database.value();
  if (!a.resume_guid.empty()) {
    auto run = db::find_run_by_guid(dbh, a.resume_guid);
    if (!run) return fail(app::kExitBadInput, "--resume " + a.resume_guid + ": " + run.error().message);
    if (run.value().status == db::RunStatus::completed || run.value().status == db::RunStatus::aborted)
      return fail(app::kExitBadInput, "--resume " + a.resume_guid + ": the run is " +
                                          std::string(db::to_string(run.value().status)) + ", only an interrupted run can be resumed");
    resumed = run.value();
    loaded = station::load_plan_text(resumed->plan_toml, resumed->plan_path);
  }
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::cerr << station::format_plan_error(e) << "\n";
    return app::kExitBadInput;
  }
  const station::Plan& plan = *loaded.plan;
  if (const double need_s = station::scan_duration_s(plan); need_s > plan.interval_s) {
    char b[240];
    std::snprintf(b, sizeof b, "%s: sampling.interval_s %.3g s is shorter than one sample, %.3g s "
                  "(%zu channels × (%.3g PLC / %.3g Hz + %.3g ms) per position × %zu position(s)%s)",
                  plan.path.string().c_str(), plan.interval_s, need_s, plan.scanner.channels.size(), plan.scanner.nplc,
                  plan.scanner.mains_hz, plan.scanner.settle_ms, station::sample_angles_deg(plan).size(),
                  plan.positioner ? " + positioner settling" : "");
    return fail(app::kExitBadInput, b);
  }

  // ---- links and clock ------------------------------------------------------
  station::ClockChoice clock = station::ClockChoice::automatic;
  if (a.clock == "real") clock = station::ClockChoice::real;
  else if (a.clock == "rig") clock = station::ClockChoice::rig;
  std::optional<thermal::ModbusEndpoint> chamber_override;
  if (!a.chamber.empty()) {
    auto ep = thermal::parse_modbus_endpoint(a.chamber);
    if (!ep) return fail(app::kExitUsage, "--chamber: " + ep.error().message);
    chamber_override = ep.value();
  }
  station::StationLinks links;
  if (auto st = station::open_station_links(plan, clock, chamber_override, links); !st)
    return fail(app::kExitRuntime, st.error().message);

  // ---- the run record ---------------------------------------------------------
  db::RowId run_id = 0;
  std::string guid;
  if (resumed) {
    run_id = resumed->id;
    guid = resumed->guid;
    if (resumed->status == db::RunStatus::running) (void)db::set_run_status(dbh, run_id, db::RunStatus::interrupted);
    if (auto st = db::set_run_status(dbh, run_id, db::RunStatus::running); !st) return fail(app::kExitRuntime, st.error().message);
  } else {
    (void)db::mark_interrupted_runs(dbh, plan.station_id);
    db::NewRun nr;
    nr.station = plan.station_id;
    nr.operator_name = plan.operator_name;
    nr.plan_path = plan.path.string();
    nr.plan_toml = plan.source_text;
    nr.software_version = station::software_version();
    auto ref = db::create_run(dbh, nr);
    if (!ref) return fail(app::kExitRuntime, ref.error().message);
    run_id = ref.value().id;
    guid = ref.value().guid;
  }
  // A virtual rig draws its devices' run-to-run state from the run's GUID (docs/instruments.md).
  if (links.clock_name.rfind("rig", 0) == 0) {
    if (auto* scpi = dynamic_cast<station::ScpiScanner*>(links.scanner.get()))
      if (auto st = scpi->announce_rig_run(guid); !st && !a.json)
        std::cerr << "ats run: the rig's scanner did not take the run GUID (" << st.error().message
                  << "): its devices keep their previous run-to-run state\n";
  }
  auto device_ids = station::register_run_devices(dbh, run_id, plan);
  if (!device_ids) return fail(app::kExitRuntime, device_ids.error().message);
  auto writer = db::SampleWriter::open(db_path);
  if (!writer) return fail(app::kExitRuntime, writer.error().message);

  station::EngineOptions eo;
  eo.run_id = guid;
  eo.wait_slice_s = links.wait_slice_s;
  if (resumed) {
    auto rp = station::load_resume_point(dbh, run_id, plan, device_ids.value());
    if (!rp) return fail(app::kExitRuntime, rp.error().message);
    eo.resume = rp.value();
    // The grid continues at once: the run-time axis leaves out the interruption.
    eo.epoch_s = links.clock->now_s() - static_cast<double>(eo.resume->next_sample) * plan.interval_s;
  } else {
    eo.epoch_s = links.clock->now_s();
  }

  station::ProgressPrinter printer(std::cout, station::choose_progress_mode(a.json, ::isatty(STDOUT_FILENO) != 0), 1.0);
  eo.on_progress = [&](const station::ProgressSnapshot& p) { printer.update(p, wall_s()); };
  eo.on_message = [&](const std::string& m) { printer.message(m); };

  station::DbRunRecorder recorder(plan, dbh, *writer.value(), run_id, device_ids.value());
  recorder.record_event(0.0, db::EventKind::info,
                        std::string(resumed ? "resumed" : "started") + " by ats " + station::software_version() +
                            ", clock " + links.clock_name,
                        nlohmann::json{{"clock", links.clock_name}, {"epoch_s", eo.epoch_s}}.dump());
  if (!a.json) printer.message("run " + guid + (resumed ? " (resumed)" : "") + ", clock " + links.clock_name);

  station::EngineInstruments io{links.chamber.get(), links.scanner.get(), links.positioner.get()};
  station::RunEngine engine(plan, io, *links.clock, recorder, eo);
  g_engine.store(&engine);
  install_signals();
  const station::RunSummary sum = engine.run();
  g_engine.store(nullptr);
  printer.finish();
  const auto closed = writer.value()->close();

  // [acceptance] is judged on each device's fit of the run, recorded as an event per device.
  std::vector<station::DeviceVerdict> verdicts = sum.verdicts;
  if (closed && sum.final_state == RunState::completed && plan.acceptance) {
    if (!a.json) std::cout << "fitting " << verdicts.size() << " device(s) for [acceptance] …" << std::endl;
    const auto acc = station::accept_run(dbh, run_id, sum.run_time_s);
    if (acc.failure != station::FitJobFailure::none)
      return fail(acc.failure == station::FitJobFailure::runtime ? app::kExitRuntime : app::kExitBadInput,
                  "acceptance: " + acc.message);
    for (const auto& d : acc.devices) {
      for (auto& v : verdicts) {
        if (v.serial != d.verdict.serial) continue;
        v.checks.insert(v.checks.end(), d.verdict.checks.begin(), d.verdict.checks.end());
        v.overall = station::overall_of(v.checks);
      }
    }
  }

  bool any_fail = false;
  for (const auto& v : verdicts) {
    any_fail = any_fail || v.overall == station::OverallVerdict::fail;
    if (a.json) {
      std::cout << nlohmann::json{{"type", "verdict"}, {"serial", v.serial}, {"verdict", station::to_string(v.overall)},
                                  {"checks", station::to_json(v.checks)}}.dump() << "\n";
    } else {
      std::cout << station::format_verdict_line(v) << "\n";
    }
  }
  const std::string status(station::to_string(sum.final_state));
  if (a.json)
    std::cout << nlohmann::json{{"type", "summary"}, {"run_id", guid}, {"status", status}, {"reason", sum.reason},
                                {"samples", sum.samples}, {"missed_deadlines", sum.missed_deadlines},
                                {"suspensions", sum.suspensions}, {"run_time_s", sum.run_time_s}}.dump() << std::endl;
  else
    std::cout << "run " << guid << " " << status << " (" << sum.reason << "): " << sum.samples << " samples, "
              << sum.missed_deadlines << " missed deadlines" << std::endl;
  if (!closed) return fail(app::kExitRuntime, "store: " + closed.error().message);
  sync_if_asked(a, db_path);
  if (sum.final_state != RunState::completed) return app::kExitRuntime;
  return any_fail ? app::kExitBadInput : app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("run", 30, [](CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand("run", "Run a thermal test plan (or --resume an interrupted run)");
  sub->add_option("plan", args->plan_path, "plan file (TOML)");
  sub->add_option("--db", args->db_path, "database file (default $ATS_DB, else out/ats.db)");
  sub->add_flag("--json", args->json, "progress, verdicts and summary as JSON lines");
  sub->add_option("--resume", args->resume_guid, "GUID of an interrupted run to continue");
  sub->add_option("--clock", args->clock, "auto (rig time when a virtual rig answers), real or rig")
      ->check(CLI::IsMember({"auto", "real", "rig"}));
  sub->add_option("--chamber", args->chamber, "override the plan's chamber endpoint, e.g. tcp://127.0.0.1:15020");
  sub->add_flag("--sync", args->sync, "when the run ends, sync the store to the central store (ats sync)");
  sub->add_option("--sync-to", args->sync_to, "central store for --sync (default: [central] url of the station config)");
  sub->add_option("--station-config", args->station_config,
                  "station config with a [central] section (default $ATS_STATION_CONFIG, else ./station.toml)");
  ats::app::set_run(sub, [args] { return run_command(*args); });
});
