// cmd_sync.cpp — `ats sync`: push this station's finished runs to the central store.
//
//   ats sync [--to postgresql://USER@HOST[:PORT]/DB] [--db FILE] [--station-config FILE]
//            [--include-interrupted] [--insert-baseline] [--json]
//
// The URL comes from --to, else from [central] url of the station config (central_config.hpp).
// Passwords come from ~/.pgpass or $PGPASSFILE (or a service file), never from the URL.
// What is carried, in which transactions, and what is refused: db/central/sync.hpp and
// docs/central-store.md. Safe from cron or after every run: a second sync writes nothing,
// a cut one continues where it stopped.
// Exit codes: 0 synced; 1 something refused, or bad input; 2 usage; 3 server / store failure.
#include "cmd_sync.hpp"

#include "central_config.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/db/central/connection.hpp"
#include "ats/db/central/sync.hpp"
#include "ats/db/database.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace ats::app {
namespace {

using nlohmann::json;
namespace central = ats::db::central;

int fail(int code, const std::string& msg) {
  std::cerr << "ats sync: " << msg << "\n";
  return code;
}

double per_s(std::int64_t rows, double s) { return s > 0.0 ? static_cast<double>(rows) / s : 0.0; }

void print_text(const central::SyncReport& r, bool copy) {
  std::printf("sync %s -> %s%s\n", r.local.c_str(), r.central.c_str(),
              r.login_station.empty() ? "" : (" (station " + r.login_station + ")").c_str());
  std::printf("runs: %d new, %d already central, %d not finished (left for a later sync), %d refused\n", r.runs_new,
              r.runs_present, r.runs_unfinished, r.runs_refused);
  if (r.sample_rows > 0)
    std::printf("samples: %lld rows by %s in %.3f s (%.0f rows/s)\n", static_cast<long long>(r.sample_rows),
                copy ? "COPY" : "multi-row INSERT", r.sample_seconds, per_s(r.sample_rows, r.sample_seconds));
  std::printf("fits: %d new, %d already central, %d waiting for their runs; parameters: %d run(s) new, %d replaced "
              "by a refit; exports: %d new, %d already central; firmware loads: %d new, %d already central\n",
              r.fits_new, r.fits_present, r.fits_waiting, r.parameter_runs_new, r.parameter_runs_replaced,
              r.exports_new, r.exports_present, r.loads_new, r.loads_present);
  std::printf("done: %lld rows in %.3f s (%.0f rows/s)\n", static_cast<long long>(r.rows), r.seconds,
              per_s(r.rows, r.seconds));
  for (const auto& x : r.refusals)
    std::printf("refused %s %s: %s\n", x.what.c_str(), x.key.c_str(), x.reason.c_str());
}

json summary_json(const central::SyncReport& r, bool copy) {
  return {{"type", "sync_summary"},
          {"local", r.local},
          {"central", r.central},
          {"login_station", r.login_station},
          {"runs_new", r.runs_new},
          {"runs_present", r.runs_present},
          {"runs_unfinished", r.runs_unfinished},
          {"runs_refused", r.runs_refused},
          {"fits_new", r.fits_new},
          {"fits_present", r.fits_present},
          {"fits_waiting", r.fits_waiting},
          {"parameter_runs_new", r.parameter_runs_new},
          {"parameter_runs_replaced", r.parameter_runs_replaced},
          {"exports_new", r.exports_new},
          {"exports_present", r.exports_present},
          {"loads_new", r.loads_new},
          {"loads_present", r.loads_present},
          {"devices_new", r.devices_new},
          {"rows", r.rows},
          {"sample_rows", r.sample_rows},
          {"sample_loader", copy ? "copy" : "insert"},
          {"sample_seconds", r.sample_seconds},
          {"sample_rows_per_s", per_s(r.sample_rows, r.sample_seconds)},
          {"seconds", r.seconds},
          {"refused", r.refusals.size()}};
}

}  // namespace

int run_sync(const SyncArgs& a) {
  std::string error;
  const auto target = resolve_central_target(a.to, a.station_config, error);
  if (!target) return fail(kExitBadInput, error);
  const std::filesystem::path path = a.db.empty() ? db::default_database_path() : std::filesystem::path(a.db);
  if (!std::filesystem::exists(path)) return fail(kExitBadInput, path.string() + ": no such station store (give --db FILE)");
  db::OpenOptions ro;
  ro.read_only = true;
  auto local = db::Database::open(path, ro);
  if (!local) return fail(kExitBadInput, local.error().message);
  auto conn = central::Connection::open(target->url);
  if (!conn) {
    const auto& e = conn.error();
    return fail(e.code == central::ErrorCode::invalid_argument ? kExitBadInput : kExitRuntime,
                e.message + (e.code == central::ErrorCode::connection ? "; nothing was synced" : ""));
  }

  central::SyncOptions o;
  o.include_interrupted = a.include_interrupted;
  o.loader = a.insert_baseline ? central::SampleLoader::insert : central::SampleLoader::copy;
  o.on_run = [&](const central::RunSynced& r) {
    if (a.json)
      std::cout << ats::app::json_text(json{{"type", "sync_run"}, {"guid", r.guid}, {"station", r.station},
                                            {"central_id", r.central_id}, {"samples", r.samples}},
                                       -1)
                << std::endl;
  };
  auto report = central::sync_store(local.value(), conn.value(), o);
  if (!report) {
    const auto& e = report.error();
    return fail(e.code == central::ErrorCode::invalid_argument ? kExitBadInput : kExitRuntime,
                e.message + "; every run committed before this stays, run `ats sync` again to continue");
  }
  const central::SyncReport& r = report.value();
  if (a.json) {
    for (const auto& x : r.refusals)
      std::cout << ats::app::json_text(json{{"type", "sync_refusal"}, {"what", x.what}, {"key", x.key}, {"reason", x.reason}}, -1)
                << "\n";
    std::cout << ats::app::json_text(summary_json(r, !a.insert_baseline), -1) << std::endl;
  } else {
    print_text(r, !a.insert_baseline);
  }
  return r.refusals.empty() ? kExitOk : kExitBadInput;
}

}  // namespace ats::app

ATS_REGISTER_COMMAND("sync", 35, [](CLI::App& app) {
  auto a = std::make_shared<ats::app::SyncArgs>();
  auto* sub = app.add_subcommand("sync", "Push this station's finished runs (and their fits, parameters, exports) "
                                         "to the central PostgreSQL store (docs/central-store.md)");
  sub->add_option("--to", a->to, "central store, postgresql://USER@HOST[:PORT]/DB (default: [central] url of the "
                                 "station config); the password comes from ~/.pgpass or $PGPASSFILE");
  sub->add_option("--db", a->db, "station store (default $ATS_DB, else out/ats.db)");
  sub->add_option("--station-config", a->station_config,
                  "station config with a [central] section (default $ATS_STATION_CONFIG, else ./station.toml)");
  sub->add_flag("--include-interrupted", a->include_interrupted,
                "also sync interrupted runs (by default they wait: they may still be resumed)");
  sub->add_flag("--insert-baseline", a->insert_baseline,
                "send samples by plain multi-row INSERT instead of COPY (the baseline COPY is measured against)");
  sub->add_flag("--json", a->json, "one JSON line per synced run, refusal and the summary");
  ats::app::set_run(sub, [a] { return ats::app::run_sync(*a); });
});
