// cmd_run.cpp — `ats run PLAN [--db FILE] [--json] [--clock auto|real|rig] [--chamber ENDPOINT]`
//               `ats run --resume RUN [--db FILE] [--json] ...`
//               [--sync [--sync-to URL]] [--station FILE] [--allow-expired-calibration] [--operator NAME]
//
// The station file (--station FILE, alias --station-config; station_file.hpp) names the
// station's instruments with asset numbers and calibration due dates: once the links are
// open (identified, nothing driven) each instrument is matched to it by the serial of its
// identity and recorded in run_instruments; one past its due date refuses the run (stored
// as aborted with the reason, exit 1) unless --allow-expired-calibration (then recorded).
// --sync: then `ats sync` (cmd_sync.hpp) to the [central] of the same file.
//
// Validates the plan (every error, then exit 1, before anything moves),
// checks the sampling interval against one sample's duration, connects the
// chamber, scanner and positioner, creates the run (GUID) and runs the engine
// (station/include/ats/station/run/engine.hpp) to its end, then prints a verdict
// per device. --resume continues an interrupted run with the same GUID and
// the plan snapshot stored with it, on the chamber endpoint the run used
// (stored in run_sessions; --chamber overrides it), on the run's one time axis.
//
// One process per run: the run's lease (db/leases.hpp, station RunLease) is
// taken before a resume opens any link — refused, naming pid and host, while a
// live process holds it; taken over (with an event) when that process is gone.
//
// When the plan has [acceptance], every device is fitted at the end and the fit
// judged (station/jobs run_acceptance.hpp: the firmware residual of the blob
// `ats export` would write); the verdict per device lists the station's checks,
// then the acceptance checks.
//
// Operator actions (documented in docs/run-engine.md):
//   SIGINT  (Ctrl-C)   abort: chamber to its safe state, run marked aborted
//   SIGTERM / SIGHUP   stop leaving the run resumable (marked interrupted), the
//                      chamber left in the plan's stop hold (safe_state.on_stop)
//   SIGUSR1 / SIGUSR2  pause / resume
// Before it ends, the engine brings the chamber to the hold it is left in at
// the rate limit (station/run/chamber_policy.hpp); a second SIGINT / SIGTERM
// cuts that short (the controller's own ramp finishes it where the map has one).
// The handlers are installed first thing: a signal that comes while the station
// connects is kept and delivered when the run starts (a second stop signal then
// quits at once).
// Output: a live status line (rewritten with '\r' on a tty, one line per
// second otherwise), or with --json one JSON object per line: "run" first
// (session, pid, host), "state" at every state change, "progress",
// "message", then one "verdict" per device and a "summary"; every line but
// "message" carries "run_id" (the integer runs.id) and "guid" (the GUID).
// Exit codes: 0 completed and no device failed; 1 bad plan / infeasible
// sampling / a device failed its verdict; 3 connection or store failure,
// aborted or interrupted run.
#include "central_config.hpp"
#include "cli_common.hpp"
#include "cmd_sync.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"
#include "text_argument.hpp"

#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/jobs/run_acceptance.hpp"
#include "ats/station/run/deadline.hpp"
#include "ats/station/run/engine.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_chamber.hpp"
#include "ats/station/run/progress.hpp"
#include "ats/db/leases.hpp"
#include "ats/station/run/run_db.hpp"
#include "ats/station/run/run_lease.hpp"
#include "ats/station/run/run_instruments.hpp"
#include "ats/station/run/run_session.hpp"
#include "ats/station/run/version.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iterator>
#include <cstdio>
#include <iostream>
#include <map>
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
  std::string station_config;   ///< --station FILE (also --station-config): assets, calibration, [central]
  bool allow_expired = false;   ///< --allow-expired-calibration
  std::string operator_name;    ///< --operator NAME (the plan's [station] operator when not given)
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
// Signals that arrived before the engine existed (connecting, preconditioning the
// store): one bit per signal, delivered to the engine as soon as it exists, so an
// abort sent right after the start (ats serve does) is never lost and never kills
// the process with the default action. A second SIGINT/SIGTERM/SIGHUP before
// then quits at once (a hung connect must stay interruptible).
std::atomic<unsigned> g_pending_signals{0};
std::atomic<bool> g_engine_done{false};  // after the run: signals are ignored, as before it printed its summary
constexpr int kHandledSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2};

unsigned signal_bit(int sig) {
  for (unsigned i = 0; i < std::size(kHandledSignals); ++i)
    if (kHandledSignals[i] == sig) return 1u << i;
  return 0;
}

void deliver(station::RunEngine& e, int sig) {
  switch (sig) {
    case SIGINT: e.request_abort(); break;
    case SIGTERM:
    case SIGHUP: e.request_interrupt(); break;
    case SIGUSR1: e.request_pause(); break;
    case SIGUSR2: e.request_resume(); break;
    default: break;
  }
}

extern "C" void on_signal(int sig) {
  if (station::RunEngine* e = g_engine.load()) return deliver(*e, sig);
  if (g_engine_done.load()) return;
  const unsigned bit = signal_bit(sig);
  const bool again = (g_pending_signals.fetch_or(bit) & bit) != 0;
  const bool stop = sig == SIGINT || sig == SIGTERM || sig == SIGHUP;
  if (stop && again) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  if (stop) {
    static constexpr char kLine[] =
        "ats run: stop requested before the run started: it stops as soon as it starts (again to quit now)\n";
    (void)!::write(STDERR_FILENO, kLine, sizeof kLine - 1);
  }
}

/// From the start of the command: every handled signal is caught (see g_pending_signals).
void install_signals() {
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : kHandledSignals) sigaction(s, &sa, nullptr);
}

/// The engine exists: it takes the signals, and gets those that came before.
void attach_engine(station::RunEngine& engine) {
  g_engine.store(&engine);
  const unsigned pending = g_pending_signals.exchange(0);
  for (int s : kHandledSignals)
    if (pending & signal_bit(s)) deliver(engine, s);
}

int fail(int code, const std::string& line) {
  std::cerr << "ats run: " << line << "\n";
  return code;
}

double wall_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

/// A run refused before anything was driven (an instrument past its calibration): the
/// run is stored as aborted with its instruments and the reason, nothing else.
/// The run record of a new run of `plan`: the operator from --operator, else the plan's.
db::NewRun new_run(const station::Plan& plan, const RunArgs& a) {
  db::NewRun nr;
  nr.station = plan.station_id;
  nr.operator_name = a.operator_name.empty() ? plan.operator_name : a.operator_name;
  nr.plan_path = plan.path.string();
  nr.plan_toml = plan.source_text;
  nr.software_version = station::software_version();
  return nr;
}

int refuse_run(db::Database& dbh, const std::filesystem::path& db_path, const station::Plan& plan, const RunArgs& a,
               const station::InstrumentCheck& instruments, const std::string& why) {
  auto ref = db::create_run(dbh, new_run(plan, a));
  if (!ref) return fail(app::kExitRuntime, ref.error().message);
  if (auto st = station::record_run_instruments(dbh, ref.value().id, 0.0, instruments); !st)
    return fail(app::kExitRuntime, st.error().message);
  db::NewEvent ev;
  ev.run_id = ref.value().id;
  ev.kind = db::EventKind::fault;
  ev.message = "refused: " + why;
  ev.detail_json = ats::app::json_text(nlohmann::json{{"refused", "calibration_expired"}, {"expired", instruments.expired}}, -1);
  if (auto e = db::add_event(dbh, ev); !e) return fail(app::kExitRuntime, e.error().message);
  if (auto st = db::set_run_status(dbh, ref.value().id, db::RunStatus::aborted); !st)
    return fail(app::kExitRuntime, st.error().message);
  if (a.json)
    std::cout << ats::app::json_text(nlohmann::json{{"type", "summary"}, {"run_id", ref.value().id},
                                                    {"guid", ref.value().guid}, {"status", "aborted"},
                                                    {"reason", "refused: " + why}, {"samples", 0}},
                                     -1)
              << std::endl;
  return fail(app::kExitBadInput, "run " + ref.value().guid + " refused (" + db_path.string() + "): " + why);
}

int run_command(const RunArgs& a) {
  install_signals();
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
  // ---- the station file: assets and calibration dates (station_file.hpp) ------
  std::optional<station::StationFile> station_file;
  if (const auto sf_path = station::find_station_file(a.station_config); !sf_path.empty()) {
    auto sf = station::load_station_file(sf_path);
    if (!sf.ok()) {
      for (const auto& e : sf.errors) std::cerr << station::format_plan_error(e) << "\n";
      return app::kExitBadInput;
    }
    station_file = std::move(sf.station);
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

  // ---- the lease: one process per run (db/leases.hpp) ---------------------------
  // A resume takes it before any link is opened, so a run still driven by a
  // live process is refused without touching its instruments.
  std::unique_ptr<station::RunLease> lease;
  auto take_lease = [&](db::RowId id) -> std::optional<int> {
    db::NewSession ns;
    ns.run_id = id;
    ns.holder = db::this_process();
    auto got = station::RunLease::acquire(dbh, db_path, ns);
    if (!got) {
      const std::string what = a.resume_guid.empty() ? "run" : "--resume " + a.resume_guid;
      return fail(app::kExitRuntime, what + ": " + got.error().message +
                                         (got.error().code == db::ErrorCode::held ? "; not started" : ""));
    }
    lease = std::move(got).value();
    return std::nullopt;
  };
  if (resumed) {
    if (auto code = take_lease(resumed->id)) return *code;
  }

  // ---- links and clock ------------------------------------------------------
  station::ClockChoice clock = station::ClockChoice::automatic;
  if (a.clock == "real") clock = station::ClockChoice::real;
  else if (a.clock == "rig") clock = station::ClockChoice::rig;
  std::optional<thermal::ModbusEndpoint> chamber_override;
  std::string chamber_source = "the plan's chamber endpoint; --chamber ENDPOINT overrides it";
  if (!a.chamber.empty()) {
    auto ep = thermal::parse_modbus_endpoint(a.chamber);
    if (!ep) return fail(app::kExitUsage, "--chamber: " + ep.error().message);
    chamber_override = ep.value();
    chamber_source = "given with --chamber";
  } else if (resumed && !plan.chamber.is_espec()) {
    // Resume where the run was: the endpoint its last session used (a Modbus chamber's).
    auto stored = station::stored_chamber_endpoint(dbh, resumed->id);
    if (!stored) return fail(app::kExitRuntime, stored.error().message);
    if (!stored.value().empty()) {
      auto ep = thermal::parse_modbus_endpoint(stored.value());
      if (ep) {
        chamber_override = ep.value();
        chamber_source = "the endpoint the run used, stored with it; --chamber ENDPOINT overrides it";
      }
    }
  }
  const std::string chamber_used = plan.chamber.is_espec()
                                       ? "espec:" + station::espec_endpoint(plan)
                                       : chamber_override.value_or(station::modbus_endpoint(plan.chamber)).to_string();
  station::StationLinks links;
  if (auto st = station::open_station_links(plan, clock, chamber_override, links); !st) {
    if (lease) (void)lease->end(dbh, "links not opened: " + st.error().message);
    const bool chamber_failed = st.error().message.find(chamber_used) != std::string::npos;
    return fail(app::kExitRuntime, st.error().message + (chamber_failed ? " (" + chamber_source + ")" : ""));
  }
  // Connected and identified, nothing driven: which instruments these are, and their calibration.
  const std::chrono::year_month_day today = station::local_today();
  const station::StationFile* sf = station_file ? &*station_file : nullptr;
  const station::InstrumentCheck instruments =
      station::check_instruments(station::link_identities(links), sf, today, a.allow_expired);
  if (instruments.refused()) {
    std::string why = "calibration expired: ";
    for (std::size_t i = 0; i < instruments.expired.size(); ++i) why += (i ? "; " : "") + instruments.expired[i];
    why += "; nothing was driven (recalibrate, or give --allow-expired-calibration to run anyway)";
    if (resumed) {
      if (lease) (void)lease->end(dbh, "refused: " + why);
      return fail(app::kExitBadInput, "--resume " + resumed->guid + ": " + why);
    }
    return refuse_run(dbh, db_path, plan, a, instruments, why);
  }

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
    auto ref = db::create_run(dbh, new_run(plan, a));
    if (!ref) return fail(app::kExitRuntime, ref.error().message);
    run_id = ref.value().id;
    guid = ref.value().guid;
    if (auto code = take_lease(run_id)) return *code;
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

  // ---- the time axis: one for the whole run, with the interruption on it ------
  station::EngineOptions eo;
  eo.run_id = guid;
  eo.run_row_id = run_id;
  eo.wait_slice_s = links.wait_slice_s;
  const double unix_now = db::unix_now_s();
  double t_now_s = 0.0;
  nlohmann::json start_detail{{"clock", links.clock_name}, {"session", lease->session()},
                              {"pid", db::this_process().pid}, {"host", db::this_process().host},
                              {"chamber", chamber_used}};
  db::SessionTimeAxis axis;
  if (resumed) {
    auto rp = station::plan_resume(dbh, run_id, plan, device_ids.value(), lease->session(), links.clock_name,
                                   links.clock->now_s(), unix_now);
    if (!rp) return fail(app::kExitRuntime, rp.error().message);
    eo.resume = rp.value().point;
    eo.epoch_s = rp.value().axis.epoch_s;
    t_now_s = rp.value().axis.t_now_s;
    axis.skipped_samples = static_cast<std::int64_t>(rp.value().axis.skipped);
    start_detail["time_axis"] = rp.value().axis.how;
    start_detail["next_sample"] = rp.value().axis.next_k;
    start_detail["skipped_samples"] = rp.value().axis.skipped;
    start_detail["paused"] = eo.resume->paused;
  } else {
    eo.epoch_s = links.clock->now_s();
  }
  start_detail["epoch_s"] = eo.epoch_s;
  axis.chamber_endpoint = chamber_used;
  axis.clock = links.clock_name;
  axis.epoch_clock_s = eo.epoch_s;
  if (links.clock_name == "real") axis.epoch_unix_s = unix_now - t_now_s;
  axis.first_time_s = t_now_s;
  if (auto st = db::record_session_time_axis(dbh, run_id, lease->session(), axis); !st)
    return fail(app::kExitRuntime, st.error().message);
  lease->set_run_time_s(t_now_s);

  station::ProgressPrinter printer(std::cout, station::choose_progress_mode(a.json, ::isatty(STDOUT_FILENO) != 0), 1.0);
  eo.on_progress = [&](const station::ProgressSnapshot& p) {
    lease->set_run_time_s(p.time_s);
    printer.update(p, wall_s());
  };
  eo.on_message = [&](const std::string& m) { printer.message(m); };
  if (a.json) {
    // What a supervisor (ats serve) needs: the run, then every state change.
    eo.on_state = [&](const station::Transition& t) {
      std::cout << ats::app::json_text(nlohmann::json{{"type", "state"}, {"run_id", run_id}, {"guid", guid},
                                                      {"from", station::to_string(t.from)},
                                                      {"state", station::to_string(t.to)}, {"reason", t.reason},
                                                      {"time_s", t.time_s}},
                                       -1)
                << std::endl;
    };
    std::cout << ats::app::json_text(nlohmann::json{{"type", "run"}, {"run_id", run_id}, {"guid", guid},
                                                    {"resumed", resumed.has_value()}, {"session", lease->session()},
                                                    {"pid", db::this_process().pid},
                                                    {"host", db::this_process().host}, {"db", db_path.string()},
                                                    {"plan", plan.path.string()}, {"chamber", chamber_used},
                                                    {"clock", links.clock_name}, {"time_s", t_now_s}},
                                     -1)
              << std::endl;
  }

  station::DbRunRecorder recorder(plan, dbh, *writer.value(), run_id, device_ids.value());
  if (const auto& old = lease->taken_over()) {
    const std::string line = "lease of " + db::describe_holder(*old, unix_now) +
                             " taken over: that process is gone";
    recorder.record_event(t_now_s, db::EventKind::warning, line,
                          ats::app::json_text(nlohmann::json{{"taken_over_session", old->session},
                                                             {"pid", old->holder.pid}, {"host", old->holder.host}},
                                              -1));
    printer.message(line);
  }
  recorder.record_event(t_now_s, db::EventKind::info,
                        std::string(resumed ? "resumed" : "started") + " by ats " + station::software_version() +
                            ", clock " + links.clock_name + ", session " + std::to_string(lease->session()) +
                            (resumed ? ", " + start_detail["time_axis"].get<std::string>() + ", " +
                                           std::to_string(eo.resume->next_sample) + " is the next sample (" +
                                           std::to_string(axis.skipped_samples) + " left out by the interruption)"
                                     : ""),
                        ats::app::json_text(start_detail, -1));
  if (!a.json) printer.message("run " + guid + (resumed ? " (resumed)" : "") + ", clock " + links.clock_name);
  if (auto st = station::record_run_instruments(dbh, run_id, t_now_s, instruments); !st)
    return fail(app::kExitRuntime, st.error().message);
  for (const auto& line : instruments.notes) {
    recorder.record_event(t_now_s, db::EventKind::warning, "instruments: " + line);
    printer.message("instruments: " + line);
  }
  for (const auto& line : instruments.expired) {
    const std::string text = "calibration expired, run allowed by --allow-expired-calibration: " + line;
    recorder.record_event(t_now_s, db::EventKind::warning, text,
                          ats::app::json_text(nlohmann::json{{"allow_expired_calibration", true}}, -1));
    printer.message(text);
  }
  // A reconnect that finds another instrument at the endpoint adds its row (run_instruments.hpp).
  std::map<std::string, std::string> recorded_identity;
  for (const auto& row : instruments.rows) recorded_identity[row.role] = row.identity;
  eo.on_link_restored = [&](const station::LinkChange& c) {
    const std::string role = station::instrument_name(c.which);
    const std::string now_id = station::current_identity(links, role);
    if (now_id == recorded_identity[role]) return;
    const std::string was = recorded_identity[role];
    recorded_identity[role] = now_id;
    std::vector<station::InstrumentIdentity> ids;
    for (const auto& id : station::link_identities(links))
      if (id.role == role) ids.push_back(id);
    const auto again = station::check_instruments(ids, sf, today, a.allow_expired);
    const std::string text = "the " + role + " reconnected as another instrument: \"" + now_id + "\" (was \"" + was +
                             "\"); recorded" + (again.expired.empty() ? "" : "; " + again.expired.front());
    recorder.record_event(c.time_s, db::EventKind::warning, text);
    printer.message(text);
    if (auto st = station::record_run_instruments(dbh, run_id, c.time_s, again); !st)
      printer.message("store: " + st.error().message);
  };

  station::EngineInstruments io{links.chamber.get(), links.scanner.get(), links.positioner.get()};
  station::RunEngine engine(plan, io, *links.clock, recorder, eo);
  attach_engine(engine);
  // Another process took the run over (it believed this one gone): stop driving it.
  lease->on_lost([] {
    if (station::RunEngine* e = g_engine.load()) e->request_interrupt();
  });
  // On real time this thread samples: ask for SCHED_FIFO so a loaded machine
  // does not make it late (docs/run-engine.md "Sampling"); say what was granted.
  if (links.clock_name == "real") {
    const station::RealtimeGrant rt = station::request_realtime_sampling();
    if (!a.json) printer.message(rt.note);
  }
  const station::RunSummary sum = engine.run();
  g_engine_done.store(true);
  g_engine.store(nullptr);
  printer.finish();
  const auto closed = writer.value()->close();
  if (lease->lost()) std::cerr << "ats run: the run's lease was taken over by another process; stopped\n";
  if (auto st = lease->end(dbh, station::to_string(sum.final_state)); !st)
    std::cerr << "ats run: store: " << st.error().message << "\n";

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
      std::cout << ats::app::json_text(nlohmann::json{{"type", "verdict"}, {"run_id", run_id}, {"guid", guid},
                                                      {"serial", v.serial}, {"verdict", station::to_string(v.overall)},
                                                      {"checks", station::to_json(v.checks)}},
                                       -1)
                << "\n";
    } else {
      std::cout << station::format_verdict_line(v) << "\n";
    }
  }
  const std::string status(station::to_string(sum.final_state));
  if (a.json)
    std::cout << ats::app::json_text(nlohmann::json{{"type", "summary"}, {"run_id", run_id}, {"guid", guid},
                                                    {"status", status}, {"reason", sum.reason},
                                                    {"samples", sum.samples}, {"session_samples", sum.session_samples},
                                                    {"session", lease->session()},
                                                    {"missed_deadlines", sum.missed_deadlines},
                                                    {"suspensions", sum.suspensions}, {"run_time_s", sum.run_time_s}},
                                     -1)
              << std::endl;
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
  sub->add_option("--station,--station-config", args->station_config,
                  "station file: instruments, asset numbers, calibration dates, [central] (default "
                  "$ATS_STATION_CONFIG, else ./station.toml, else /etc/ats/station.toml)");
  sub->add_flag("--allow-expired-calibration", args->allow_expired,
                "run even when an instrument is past its calibration due date (recorded with the run)");
  sub->add_option("--operator", args->operator_name, "who runs it (default: the plan's [station] operator)")
      ->check(ats::app::text_argument());
  ats::app::set_run(sub, [args] { return run_command(*args); });
});
