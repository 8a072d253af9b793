// cmd_trend.cpp — `ats trend`: stability trends and SPC of one per-run parameter.
//
//   ats trend (--device SN | --lot L | --station S) --param P [--since DATE]
//             [--baseline N | --baseline-runs A:B] [--last N] [--spec FILE|auto|none]
//             [--json | --csv] [--html FILE] [--db FILE]
//   ats trend --param P --compare lot|station [--lot L | --station S] [--since DATE]
//             [--alpha A] [--json | --csv] [--db FILE]
//   --db FILE or --db postgresql://… (the central store: every station's runs).
//
// Chart mode prints every run (value ± σ, moving range, Nelson rules flagged), the
// I-MR limits from the baseline, repeatability and Cp/Cpk against the model's spec
// file; compare mode prints the groups side by side and the test (docs/spc.md).
// Exit codes: 0 ok; 1 unknown device/lot/station/parameter (the parameters
// available are listed), bad spec file or baseline; 2 usage; 3 database failure.
#include "cmd_trend_analysis.hpp"
#include "cmd_trend_spec.hpp"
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

std::string num(const json& v, const char* f = "%.7g") {
  if (v.is_null()) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v.get<double>());
  return buf;
}

std::string csv_field(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_float()) return num(v, "%.17g");
  return ats::app::json_text(v, -1);
}

std::string flags_text(const json& f) {
  std::string s;
  for (const auto& r : f) s += (s.empty() ? "" : ";") + std::to_string(r.get<int>());
  return s;
}

void print_chart_text(const json& d, const Options& o) {
  const bool many = d["devices"].get<int>() > 1;
  std::printf("%s %s, parameter %s (%s): %d runs, baseline runs %d-%d\n",
              !o.device.empty() ? "device" : !o.lot.empty() ? "lot" : "station",
              d["key"].get<std::string>().c_str(), o.param.c_str(), d["unit"].get<std::string>().c_str(),
              d["runs"].get<int>(), d["baseline"]["first_run"].get<int>(), d["baseline"]["last_run"].get<int>());
  std::printf("%5s  %-24s %-9s %s%15s %11s %11s  %s\n", "run", "started_at", "station", many ? "serial    " : "",
              "value", "sigma", "MR", "flags");
  for (const auto& p : d["points"]) {
    std::printf("%5d  %-24s %-9s %s%15s %11s %11s  %s\n", p["index"].get<int>(),
                p["started_at"].get<std::string>().c_str(), p["station"].get<std::string>().c_str(),
                many ? (p["serial"].get<std::string>() + std::string(10 - std::min<std::size_t>(10, p["serial"].get<std::string>().size()), ' ')).c_str() : "",
                num(p["value"]).c_str(), num(p["sigma"], "%.3g").c_str(), num(p["moving_range"], "%.4g").c_str(),
                p["flags"].empty() ? "" : ("rule " + flags_text(p["flags"])).c_str());
  }
  const json& l = d["limits"];
  const json& s = d["summary"];
  std::printf("I chart: centre %s, UCL %s, LCL %s (sigma_within %s); MR chart: MR-bar %s, UCL %s\n",
              num(l["centre"]).c_str(), num(l["ucl"]).c_str(), num(l["lcl"]).c_str(),
              num(l["sigma_within"], "%.4g").c_str(), num(l["mr_bar"], "%.4g").c_str(),
              num(l["mr_ucl"], "%.4g").c_str());
  std::printf("repeatability: mean %s, sigma %s over %d runs, sigma %s over the last %d\n",
              num(s["mean"]).c_str(), num(s["stddev"], "%.4g").c_str(), s["n"].get<int>(),
              num(s["stddev_last"], "%.4g").c_str(), s["last_n"].get<int>());
  if (!d["capability"].is_null()) {
    const json& c = d["capability"];
    std::printf("capability vs spec [%s, %s] %s (%s): Cp %s, Cpk %s, Pp %s, Ppk %s\n",
                num(d["spec"]["lower"]).c_str(), num(d["spec"]["upper"]).c_str(),
                d["spec"]["unit"].get<std::string>().c_str(), d["spec"]["file"].get<std::string>().c_str(),
                num(c["cp"], "%.3f").c_str(), num(c["cpk"], "%.3f").c_str(), num(c["pp"], "%.3f").c_str(),
                num(c["ppk"], "%.3f").c_str());
  } else if (d.contains("spec_note")) {
    std::printf("capability: %s\n", d["spec_note"].get<std::string>().c_str());
  }
  std::printf("flagged runs: %d", d["flagged_runs"].get<int>());
  for (const auto& p : d["points"])
    if (!p["flags"].empty())
      std::printf("%s run %d (rule %s)", "", p["index"].get<int>(), flags_text(p["flags"]).c_str());
  std::printf("\n");
}

void print_chart_csv(const json& d) {
  std::printf("index,run_id,guid,serial,lot,station,started_at,value,sigma,unit,moving_range,flags,in_baseline\n");
  for (const auto& p : d["points"]) {
    std::printf("%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", csv_field(p["index"]).c_str(),
                csv_field(p["run_id"]).c_str(), csv_field(p["guid"]).c_str(), csv_field(p["serial"]).c_str(),
                csv_field(p["lot"]).c_str(), csv_field(p["station"]).c_str(), csv_field(p["started_at"]).c_str(),
                csv_field(p["value"]).c_str(), csv_field(p["sigma"]).c_str(), d["unit"].get<std::string>().c_str(),
                csv_field(p["moving_range"]).c_str(), flags_text(p["flags"]).c_str(),
                csv_field(p["in_baseline"]).c_str());
  }
}

void print_compare_text(const json& d, const Options& o) {
  std::printf("parameter %s (%s) by %s; observation = a device's mean over its runs in the group\n",
              o.param.c_str(), d["unit"].get<std::string>().c_str(), d["by"].get<std::string>().c_str());
  std::printf("%-12s %8s %8s %16s %16s %16s\n", d["by"].get<std::string>().c_str(), "devices", "values",
              "device mean", "sd of devices", "repeatability");
  for (const auto& g : d["groups"]) {
    std::printf("%-12s %8d %8d %16s %16s %16s%s\n", g["group"].get<std::string>().c_str(), g["devices"].get<int>(),
                g["values"].get<int>(), num(g["device_mean"]).c_str(), num(g["device_mean_stddev"], "%.4g").c_str(),
                num(g["repeatability_pooled"], "%.4g").c_str(), g["in_test"].get<bool>() ? "" : "  (not tested: < 2 devices)");
  }
  const json& t = d["test"];
  std::printf("%s (%s %s = %.4g, df = %.4g%s)\n", d["verdict"].get<std::string>().c_str(),
              t["method"].get<std::string>() == "welch_t" ? "Welch t-test" : "Welch ANOVA",
              t["method"].get<std::string>() == "welch_t" ? "t" : "F", t["statistic"].get<double>(),
              t["df1"].get<double>(),
              t["df2"].get<double>() > 0 ? (", " + num(t["df2"], "%.4g")).c_str() : "");
  if (d.contains("anova")) {
    std::printf("classic one-way ANOVA: F = %.4g, df = %g, %g, p = %.4g\n", d["anova"]["statistic"].get<double>(),
                d["anova"]["df1"].get<double>(), d["anova"]["df2"].get<double>(), d["anova"]["p_value"].get<double>());
  }
}

void print_compare_csv(const json& d) {
  const json& t = d["test"];
  std::printf("group,devices,values,device_mean,device_mean_stddev,repeatability_pooled,in_test,test,statistic,df1,df2,p_value\n");
  for (const auto& g : d["groups"]) {
    std::printf("%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", csv_field(g["group"]).c_str(), csv_field(g["devices"]).c_str(),
                csv_field(g["values"]).c_str(), csv_field(g["device_mean"]).c_str(),
                csv_field(g["device_mean_stddev"]).c_str(), csv_field(g["repeatability_pooled"]).c_str(),
                csv_field(g["in_test"]).c_str(), csv_field(t["method"]).c_str(), csv_field(t["statistic"]).c_str(),
                csv_field(t["df1"]).c_str(), csv_field(t["df2"]).c_str(), csv_field(t["p_value"]).c_str());
  }
}

int fail(int code, const std::string& msg) {
  std::cerr << "ats trend: " << msg << "\n";
  return code;
}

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

int exit_for(const ats::db::Error& e) {
  return e.code == ats::db::ErrorCode::not_found || e.code == ats::db::ErrorCode::invalid_argument ? kExitBadInput
                                                                                                  : kExitRuntime;
}

int run(const Options& o) {
  const int scopes = !o.device.empty() + !o.lot.empty() + !o.station.empty();
  if (o.compare.empty() && scopes != 1) return fail(kExitUsage, "give exactly one of --device, --lot, --station");
  if (!o.compare.empty() && (!o.device.empty() || scopes > 1)) {
    return fail(kExitUsage, "--compare takes at most one of --lot / --station as a filter, and no --device");
  }
  if (o.as_json && o.as_csv) return fail(kExitUsage, "--json and --csv exclude each other");
  // Either store: a station's file or the central store (docs/central-store.md).
  const bool central = ats::db::central::is_central_url(o.db);
  if (!central) {
    const std::filesystem::path path = o.db.empty() ? ats::db::default_database_path() : std::filesystem::path(o.db);
    if (!std::filesystem::exists(path)) return fail(kExitBadInput, path.string() + ": no such file");
    auto version = ats::db::read_schema_version(path);
    if (version && version.value() < 3) {
      return fail(kExitBadInput, path.string() + ": schema version " + std::to_string(version.value()) +
                                     " has no trend views; migrate it with `ats db init --db " + path.string() + "`");
    }
  }
  auto store = ats::db::central::open_store_reader(o.db, true);
  if (!store) return fail(central && store.error().code == ats::db::ErrorCode::io ? kExitRuntime : kExitBadInput,
                          store.error().message);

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
  if (!series) return fail(exit_for(series.error()), series.error().message);
  const auto& points = series.value();
  if (points.empty()) return fail(kExitBadInput, "no runs with " + o.param + " since " + o.since);

  std::string error;
  if (!o.compare.empty()) {
    auto doc = ats::app::trend::compare_document(points, o.compare, o.alpha, error);
    if (!doc) return fail(kExitBadInput, error);
    (*doc)["parameter"] = o.param;
    if (o.as_json) std::cout << ats::app::json_text(*doc) << "\n";
    else if (o.as_csv) print_compare_csv(*doc);
    else print_compare_text(*doc, o);
    return write_html(o.html, json(), *doc);
  }

  ats::app::trend::ChartOptions co;
  co.last_n = o.last_n;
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
  else if (o.as_csv) print_chart_csv(*doc);
  else print_chart_text(*doc, o);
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
  sub->add_option("--since", o->since, "only runs started on/after DATE (UTC, ISO-8601, e.g. 2026-11-01)");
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
  sub->add_option("--html", o->html, "also write the trend page (one offline HTML file) to FILE");
  sub->add_option("--db", o->db, "database file (default $ATS_DB or out/ats.db), or the central store postgresql://…");
  ats::app::set_run(sub, [o] { return run(*o); });
});
