// cmd_db.cpp — `ats db init` and `ats db info`: create/migrate and inspect the store.
//
//   ats db init [--db FILE]          create the file (and its directories) or migrate it
//                                    to the current schema; prints path and version
//   ats db info [--db FILE] [--json] schema version and row counts, read-only
//
// FILE defaults to $ATS_DB, else out/ats.db (ats::db::default_database_path()).
// Exit codes: 0 ok; 1 `info` on a file that does not exist; 3 the store could not be
// created, migrated, opened or read (not a database, corrupt, from a newer ATS, I/O,
// permissions) — docs/cli.md.
#include "cli_common.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/db/database.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace {

using ats::db::Database;

int run_init(const std::string& db_option) {
  const auto path = ats::app::database_path(db_option);
  auto before = std::filesystem::exists(path) ? ats::db::read_schema_version(path) : ats::db::Result<int>(0);
  auto db = Database::open(path);
  if (!db) {
    std::cerr << "ats db init: " << db.error().message << "\n";
    return ats::app::kExitRuntime;
  }
  const int from = before ? before.value() : 0;
  std::cout << "database: " << path.string() << "\n"
            << "schema version: " << db.value().schema_version();
  if (from != db.value().schema_version()) std::cout << " (migrated from " << from << ")";
  std::cout << "\n";
  return ats::app::kExitOk;
}

int run_info(const std::string& db_option, bool json) {
  const auto path = ats::app::database_path(db_option);
  auto db = ats::app::open_existing_store("db info", path, true);
  if (!db) return db.error();
  nlohmann::json out;
  out["path"] = path.string();
  out["schema_version"] = db.value().schema_version();
  out["supported_schema_version"] = ats::db::kSchemaVersion;
  for (const char* table : {"stations", "lots", "devices", "runs", "samples", "chamber_log", "events",
                            "fits", "coefficient_sets", "run_parameters", "run_instruments", "firmware_loads"}) {
    auto n = db.value().query_int(std::string("SELECT count(*) FROM ") + table);
    if (!n) {
      std::cerr << "ats db info: " << n.error().message << "\n";
      return ats::app::kExitRuntime;
    }
    out["counts"][table] = n.value();
  }
  for (const char* status : {"running", "completed", "aborted", "interrupted"}) {
    auto n = db.value().query_int(std::string("SELECT count(*) FROM runs WHERE status = '") + status + "'");
    out["runs_by_status"][status] = n ? n.value() : 0;
  }
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  out["file_bytes"] = ec ? 0 : bytes;

  if (json) {
    std::cout << ats::app::json_text(out) << "\n";
    return ats::app::kExitOk;
  }
  const auto& c = out["counts"];
  const auto& r = out["runs_by_status"];
  std::cout << "database: " << path.string() << "\n"
            << "schema version: " << out["schema_version"] << " (this ats supports " << ats::db::kSchemaVersion
            << ")\n"
            << "runs: " << c["runs"] << " (running " << r["running"] << ", completed " << r["completed"]
            << ", aborted " << r["aborted"] << ", interrupted " << r["interrupted"] << ")\n"
            << "readings (table samples): " << c["samples"] << "\n"
            << "events: " << c["events"] << "\n"
            << "devices: " << c["devices"] << ", lots: " << c["lots"] << ", stations: " << c["stations"] << "\n"
            << "fits: " << c["fits"] << ", coefficient sets: " << c["coefficient_sets"]
            << ", run parameters: " << c["run_parameters"] << "\n"
            << "file size: " << out["file_bytes"] << " bytes (without -wal)\n";
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("db", 90, [](CLI::App& app) {
  auto* db = app.add_subcommand("db", "Create, migrate and inspect the SQLite store");
  db->require_subcommand(1);
  const std::string db_help = "database file (default: $ATS_DB, else out/ats.db)";

  auto* init = db->add_subcommand("init", "Create the database (and its directories) or migrate it to the current schema");
  auto init_db = std::make_shared<std::string>();
  init->add_option("--db", *init_db, db_help);
  ats::app::set_run(init, [init_db] { return run_init(*init_db); });

  auto* info = db->add_subcommand("info", "Show schema version and row counts (read-only)");
  auto info_db = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  info->add_option("--db", *info_db, db_help);
  info->add_flag("--json", *info_json, "print JSON for other programs");
  ats::app::set_run(info, [info_db, info_json] { return run_info(*info_db, *info_json); });
});
