// cmd_import.cpp — `ats import CSV`: bring in a run measured at another station.
//
//   ats import FILE.csv [--db FILE] [--station S] [--lot L] [--model M] [--operator O]
//                       [--load-ohm OHM] [--json]
//
// Format: docs/csv-format.md. Every line is checked first; a file with any
// problem imports nothing. On success prints one line
//   imported FILE: run 7 (guid …), 2 devices, 2400 samples, output in mA
// (or, with --json, {"ok": true, "run_id": …}) and exits 0. On failure prints
// one line per problem on stderr, "FILE:LINE: column 'NAME': what was expected,
// got …" (at most 20, then "… and N more"), then "N errors; nothing was imported"
// (with --json: {"ok": false, "errors": [...]} on stdout) and exits 1.
// Exit codes: 0 imported; 1 bad input, unreadable file or duplicate; 3 the
// database failed (nothing written).
#include "command_registry.hpp"
#include "text_argument.hpp"
#include "json_output.hpp"

#include "ats/db/csv_import.hpp"
#include "ats/db/database.hpp"

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

namespace {

using ats::db::CsvImportFailure;

struct ImportArgs {
  std::string file;
  std::string db;
  ats::db::CsvImportOptions options;
  double load_ohm = 0;
  bool json = false;
};

nlohmann::json issues_json(const std::string& file, const ats::db::CsvCheck& check) {
  nlohmann::json errors = nlohmann::json::array();
  for (const auto& i : check.issues) {
    errors.push_back({{"file", file},
                      {"line", i.line},
                      {"column", i.column},
                      {"message", i.message},
                      {"text", ats::db::format_csv_issue(file, i)}});
  }
  return errors;
}

int report_failure(const ImportArgs& args, const ats::db::CsvImportResult& r) {
  const int code = r.failure == CsvImportFailure::store ? ats::app::kExitRuntime : ats::app::kExitBadInput;
  const char* kind = r.failure == CsvImportFailure::store       ? "store"
                     : r.failure == CsvImportFailure::duplicate  ? "duplicate"
                     : r.failure == CsvImportFailure::unreadable ? "unreadable"
                                                                  : "bad_input";
  if (args.json) {
    nlohmann::json out{{"ok", false}, {"failure", kind}, {"file", args.file}};
    if (r.store_error) {
      out["errors"] = nlohmann::json::array({{{"file", args.file}, {"message", r.store_error->message}}});
      out["error_count"] = 1;
    } else {
      out["errors"] = issues_json(args.file, r.check);
      out["error_count"] = r.check.issue_count;
    }
    if (r.existing) out["existing_run"] = {{"run_id", r.existing->id}, {"guid", r.existing->guid}};
    std::cout << ats::app::json_text(out) << "\n";
    return code;
  }
  if (r.store_error) {
    std::cerr << "ats import: " << args.file << ": " << r.store_error->message << "; nothing was imported\n";
    return code;
  }
  for (const auto& i : r.check.issues) std::cerr << ats::db::format_csv_issue(args.file, i) << "\n";
  const std::size_t n = r.check.issue_count;
  if (n > r.check.issues.size()) std::cerr << "… and " << (n - r.check.issues.size()) << " more\n";
  if (r.failure == CsvImportFailure::bad_input) {
    std::cerr << n << (n == 1 ? " error" : " errors") << "; nothing was imported\n";
  }
  return code;
}

int run_import(ImportArgs& args) {
  if (args.load_ohm != 0) args.options.load_ohm = args.load_ohm;
  const auto db_path = args.db.empty() ? ats::db::default_database_path() : std::filesystem::path(args.db);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(args.file, ec)) {
    ats::db::CsvImportResult missing;
    missing.failure = CsvImportFailure::unreadable;
    missing.check.issue_count = 1;
    missing.check.issues = {{0, "", std::filesystem::exists(args.file, ec) ? "not a regular file" : "no such file"}};
    return report_failure(args, missing);
  }
  auto db = ats::db::Database::open(db_path);
  if (!db) {
    std::cerr << "ats import: " << db.error().message << "\n";
    return db.error().code == ats::db::ErrorCode::schema_too_new ? ats::app::kExitBadInput
                                                                 : ats::app::kExitRuntime;
  }
  const auto r = ats::db::import_csv(db.value(), args.file, args.options);
  if (!r.ok()) return report_failure(args, r);

  std::int64_t samples = 0;
  for (const auto& d : r.check.devices) samples += d.samples;
  if (args.json) {
    nlohmann::json devices = nlohmann::json::array();
    for (const auto& d : r.check.devices) {
      devices.push_back({{"serial", d.serial},
                         {"samples", d.samples},
                         {"first_time_s", d.first_time_s},
                         {"last_time_s", d.last_time_s},
                         {"load_ohm", d.load_ohm ? nlohmann::json(*d.load_ohm) : nlohmann::json(nullptr)}});
    }
    std::cout << ats::app::json_text(nlohmann::json{{"ok", true},
                                {"db", db_path.string()},
                                {"file", args.file},
                                {"run_id", r.run.id},
                                {"guid", r.run.guid},
                                {"station", r.check.station},
                                {"output_unit", r.check.output_unit},
                                {"temperature_source", r.check.temperature_source},
                                {"samples", samples},
                                {"content_fnv1a64", r.check.content_hash},
                                {"devices", devices}})
              << "\n";
    return ats::app::kExitOk;
  }
  std::cout << "imported " << args.file << ": run " << r.run.id << " (guid " << r.run.guid << "), "
            << r.check.devices.size() << (r.check.devices.size() == 1 ? " device, " : " devices, ") << samples
            << " readings, output in " << r.check.output_unit
            << (r.check.temperature_source == "case" ? ", case temperature only (the fit finds the lag)" : "")
            << (r.check.started_at_utc.empty()
                                                                     ? " (no started_at in the file: import time used)"
                                                                     : "")
            << "\n";
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("import", 40, [](CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  auto* sub = app.add_subcommand("import", "Import a run measured elsewhere from a CSV file (docs/csv-format.md); "
                                           "a file with any error imports nothing");
  sub->add_option("CSV", args->file, "CSV file: '# key: value' lines, a header, one row per reading")->required();
  sub->add_option("--db", args->db, "database file (default: $ATS_DB, else out/ats.db)");
  sub->add_option("--station", args->options.station, "station name (overrides '# station:')")
      ->check(ats::app::text_argument());
  sub->add_option("--lot", args->options.lot, "lot of every device in the file (overrides '# lot:')")
      ->check(ats::app::text_argument());
  sub->add_option("--model", args->options.model, "device model (overrides '# model:')")
      ->check(ats::app::text_argument());
  sub->add_option("--operator", args->options.operator_name, "operator (overrides '# operator:')")
      ->check(ats::app::text_argument());
  sub->add_option("--load-ohm", args->load_ohm,
                  "load resistor, ohm, for output[V] (overrides '# load_ohm:'; a load_ohm column wins)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--json", args->json, "print the result (or the errors) as JSON on stdout");
  ats::app::set_run(sub, [args] { return run_import(*args); });
});
