// cmd_trend.cpp — `ats trend`: stability trends and SPC of one per-run parameter.
//
//   ats trend (--device SN | --lot L | --station S) --param P [--since DATE]
//             [--baseline N | --baseline-runs A:B] [--last N] [--spec FILE|auto|none]
//             [--json | --csv] [--html FILE] [--db FILE]
//   ats trend --param P --compare lot|station [--lot L | --station S] [--since DATE]
//             [--alpha A] [--json | --csv] [--db FILE]
//   --db FILE or --db postgresql://… (the central store: every station's runs).
//
// Chart mode prints every run (value ± σ, moving range, Nelson and MR flags) in display
// units, the I-MR limits from the baseline, repeatability and where the model's spec
// limits stand (a unit's margin; Pp/Ppk of the device means for a lot or station, whose
// values are charted about each device's mean); compare mode prints the groups side by
// side and the test — stations paired by device (docs/spc.md).
// Exit codes: 0 ok; 1 unknown device/lot/station/parameter (with "did you mean"; the
// parameters available are listed), a bad date, spec file or baseline, --html into a
// missing folder; 2 usage; 3 the store cannot be opened or read.
#include "cli_common.hpp"
#include "cmd_trend_analysis.hpp"
#include "cmd_trend_spec.hpp"
#include "cmd_trend_text.hpp"
#include "command_registry.hpp"
#include "text_argument.hpp"
#include "json_output.hpp"

#include "ats/db/central/store_reader.hpp"
#include "ats/db/trend.hpp"
#include "ats/reports/html_trend.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <string>

namespace {

using ats::app::kExitBadInput;
using ats::app::kExitOk;
using ats::app::kExitRuntime;
using ats::app::kExitUsage;
using nlohmann::json;

struct Options {
  std::string device, lot, station, param, since, baseline_runs, spec = "auto", compare, db, html;
  std::size_t baseline = 0;
  std::size_t last_n = 5;
  double alpha = 0.05;
  bool as_json = false, as_csv = false;
};

int fail(int code, const std::string& msg) { return ats::app::fail("trend", code, msg); }

// Write the trend page (reports/html_trend) to `file`; "" = not asked.
int write_html(const std::string& file, const json& chart, const json& compare) {
  if (file.empty()) return kExitOk;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << ats::reports::render_trend_page(chart, compare);
  out.close();
  if (!out) return fail(kExitRuntime, file + ": cannot write the trend page");
  std::cerr << "ats trend: trend page written to " << file << "\n";
  return kExitOk;
}

int run(const Options& o) {
  const int scopes = !o.device.empty() + !o.lot.empty() + !o.station.empty();
  if (o.compare.empty() && scopes != 1) return fail(kExitUsage, "give exactly one of --device, --lot, --station");
  if (!o.compare.empty() && (!o.device.empty() || scopes > 1)) {
    return fail(kExitUsage, "--compare takes at most one of --lot / --station as a filter, and no --device");
  }
  if (o.as_json && o.as_csv) return fail(kExitUsage, "--json and --csv exclude each other");
  if (!o.since.empty())
    if (auto why = ats::app::check_utc_date(o.since)) return fail(kExitBadInput, "--since " + *why);
  if (!o.html.empty())
    if (auto why = ats::app::check_output_folder(o.html)) return fail(kExitBadInput, "--html " + *why);
  // Either store: a station's file or the central store (docs/central-store.md).
  const bool central = ats::db::central::is_central_url(o.db);
  if (!central) {  // a station's file: missing (1) and unreadable (3) said as every command says them
    const std::filesystem::path path = ats::app::database_path(o.db);
    auto db = ats::app::open_existing_store("trend", path, true);
    if (!db) return db.error();
    if (db.value().schema_version() < 3) {
      return fail(kExitRuntime, path.string() + ": schema version " + std::to_string(db.value().schema_version()) +
                                    " has no trend views; migrate it with `ats db init --db " + path.string() + "`");
    }
  }
  auto store = ats::db::central::open_store_reader(o.db, true);
  if (!store) return fail(ats::app::exit_code_for(store.error()), store.error().message);

  ats::db::TrendQuery q;
  q.parameter = o.param;
  if (!o.since.empty()) q.since_utc = o.since;
  if (!o.compare.empty()) {
    q.scope = ats::db::TrendScope::all;
    q.lot_filter = o.lot;
    q.station_filter = o.station;
    if (!o.lot.empty()) { q.scope = ats::db::TrendScope::lot; q.key = o.lot; }
    if (!o.station.empty()) { q.scope = ats::db::TrendScope::station; q.key = o.station; }
  } else {
    q.scope = !o.device.empty() ? ats::db::TrendScope::device
              : !o.lot.empty()  ? ats::db::TrendScope::lot
                                : ats::db::TrendScope::station;
    q.key = !o.device.empty() ? o.device : !o.lot.empty() ? o.lot : o.station;
  }
  auto series = store.value()->parameter_series(q);
  if (!series) return fail(ats::app::exit_code_for(series.error()), series.error().message);
  const auto& points = series.value();
  if (points.empty()) return fail(kExitBadInput, "no runs with " + o.param + " since " + o.since);

  std::string error;
  if (!o.compare.empty()) {
    auto doc = ats::app::trend::compare_document(points, o.compare, o.alpha, error);
    if (!doc) return fail(kExitBadInput, error);
    (*doc)["parameter"] = o.param;
    if (o.as_json) std::cout << ats::app::json_text(*doc) << "\n";
    else if (o.as_csv) ats::app::trend::print_compare_csv(*doc);
    else ats::app::trend::print_compare_text(*doc);
    return write_html(o.html, json(), *doc);
  }

  ats::app::trend::ChartOptions co;
  co.last_n = o.last_n;
  co.centre_by_device = o.device.empty();  // lot / station: each value about its device's mean
  if (o.baseline > 0) {
    co.baseline_first = 1;
    co.baseline_last = o.baseline;
  }
  if (!o.baseline_runs.empty()) {
    unsigned a = 0, b = 0;
    char tail = 0;
    if (std::sscanf(o.baseline_runs.c_str(), "%u:%u%c", &a, &b, &tail) != 2) {
      return fail(kExitUsage, "--baseline-runs '" + o.baseline_runs + "': expected A:B (1-based run indexes)");
    }
    co.baseline_first = a;
    co.baseline_last = b;
  }
  std::string spec_note;
  if (o.spec != "none") {
    std::filesystem::path spec_path;
    if (o.spec == "auto") {
      std::set<std::string> models;
      for (const auto& p : points) models.insert(p.model);
      if (models.size() == 1 && !models.begin()->empty()) {
        spec_path = ats::app::trend::default_models_dir() / (*models.begin() + ".toml");
        if (!std::filesystem::exists(spec_path)) {
          spec_note = "no spec file for model " + *models.begin() + " (" + spec_path.string() + ")";
          spec_path.clear();
        }
      } else {
        spec_note = models.size() == 1 ? "device model unknown, no spec limits"
                                       : "devices of several models, no spec limits (give --spec FILE)";
      }
    } else {
      spec_path = o.spec;
    }
    if (!spec_path.empty()) {
      auto spec = ats::app::trend::load_spec_file(spec_path, error);
      if (!spec) return fail(kExitBadInput, error);
      auto it = spec->limits.find(o.param);
      if (it == spec->limits.end()) {
        spec_note = spec_path.string() + " has no limits for " + o.param;
      } else {
        co.spec = it->second;
        co.spec_source = spec_path.string();
      }
    }
  }
  auto doc = ats::app::trend::chart_document(points, co, error);
  if (!doc) return fail(kExitBadInput, error);
  (*doc)["parameter"] = o.param;
  (*doc)["scope"] = !o.device.empty() ? "device" : !o.lot.empty() ? "lot" : "station";
  (*doc)["key"] = q.key;
  (*doc)["since"] = o.since.empty() ? json() : json(o.since);
  if (!spec_note.empty()) (*doc)["spec_note"] = spec_note;
  if (o.as_json) std::cout << ats::app::json_text(*doc) << "\n";
  else if (o.as_csv) ats::app::trend::print_chart_csv(*doc);
  else ats::app::trend::print_chart_text(*doc);
  return write_html(o.html, *doc, json());
}

}  // namespace

ATS_REGISTER_COMMAND("trend", 60, [](CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("trend", "Stability trend and SPC (I-MR, Nelson rules, Cpk) of a per-run parameter; "
                                          "lot/station comparison (docs/spc.md)");
  sub->add_option("--device", o->device, "device serial")->check(ats::app::text_argument());
  sub->add_option("--lot", o->lot, "lot name")->check(ats::app::text_argument());
  sub->add_option("--station", o->station, "station name")->check(ats::app::text_argument());
  sub->add_option("--param", o->param, "parameter, e.g. bias_tref_g, sf_tref, residual_rms_ug")->required();
  sub->add_option("--since", o->since, "only runs started on/after DATE (UTC: YYYY-MM-DD[THH:MM[:SS]][Z], e.g. 2026-11-01)");
  auto* bl = sub->add_option("--baseline", o->baseline, "baseline = the first N runs (default 20, or all if fewer)")
                 ->check(CLI::PositiveNumber);
  sub->add_option("--baseline-runs", o->baseline_runs, "baseline = runs A..B of the selection (1-based, inclusive)")
      ->excludes(bl);
  sub->add_option("--last", o->last_n, "also give the repeatability of the last N runs (default 5)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--spec", o->spec,
                  "spec limits: a file, 'auto' (fixtures/models/<model>.toml or $ATS_MODELS_DIR) or 'none'");
  sub->add_option("--compare", o->compare, "compare groups: lot or station")->check(CLI::IsMember({"lot", "station"}));
  sub->add_option("--alpha", o->alpha, "significance level of the comparison (default 0.05)")
      ->check(CLI::Range(1e-6, 0.5));
  sub->add_flag("--json", o->as_json, "JSON document (docs/spc.md)");
  sub->add_flag("--csv", o->as_csv, "CSV table");
  sub->add_option("--html", o->html, "also write the trend page (one offline HTML file) to FILE, in an existing "
                                     "folder; its run links point at run-<ID>.html beside it");
  sub->add_option("--db", o->db, "database file (default $ATS_DB or out/ats.db), or the central store postgresql://…");
  ats::app::set_run(sub, [o] { return run(*o); });
});
