// cmd_central.cpp — `ats central`: set up and inspect the factory's central store.
//
//   ats central init --db postgresql://OWNER@HOST/DB       create / migrate the central schema
//   ats central grant LOGIN (--station NAME | --engineer | --exporter) --db URL
//   ats central info --db URL [--json]                     version, row counts, partitions, logins
//
// init and grant run as the store's owner (a role that owns DB and may create roles).
// Passwords are set outside ats (psql: \password LOGIN) and kept in ~/.pgpass.
// Exit codes: 0 ok; 1 bad input (URL, names); 2 usage; 3 server failure.
// Documentation: docs/central-store.md.
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/db/central/admin.hpp"
#include "ats/db/central/migrations.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

namespace central = ats::db::central;
using ats::app::kExitBadInput;
using ats::app::kExitOk;
using ats::app::kExitRuntime;

int fail(const central::Error& e) {
  std::cerr << "ats central: " << e.message << "\n";
  return e.code == central::ErrorCode::invalid_argument ? kExitBadInput : kExitRuntime;
}

int run_init(const std::string& url) {
  auto c = central::Connection::open(url);
  if (!c) return fail(c.error());
  auto before = central::schema_version(c.value());
  if (!before) return fail(before.error());
  auto v = central::migrate(c.value());
  if (!v) return fail(v.error());
  std::cout << "central store: " << c.value().describe() << "\ncentral schema version: " << v.value();
  if (before.value() != v.value()) std::cout << " (migrated from " << before.value() << ")";
  std::cout << "\n";
  return kExitOk;
}

struct GrantArgs {
  std::string url, login, station;
  bool engineer = false, exporter = false;
};

int run_grant(const GrantArgs& a) {
  const int roles = !a.station.empty() + a.engineer + a.exporter;
  if (roles != 1) {
    std::cerr << "ats central grant: give exactly one of --station NAME, --engineer, --exporter\n";
    return ats::app::kExitUsage;
  }
  auto c = central::Connection::open(a.url);
  if (!c) return fail(c.error());
  const auto role = !a.station.empty() ? central::LoginRole::station
                    : a.engineer       ? central::LoginRole::engineer
                                       : central::LoginRole::exporter;
  if (auto s = central::grant_login(c.value(), a.login, role, a.station); !s) return fail(s.error());
  std::cout << a.login << ": "
            << (!a.station.empty() ? "station login, writes for station " + a.station
                : a.engineer       ? std::string("engineer login, reads everything, writes nothing")
                                   : std::string("exporter login, reads everything, records exports"))
            << "\nset its password with: psql \"" << central::redacted_url(a.url) << "\" -c '\\password " << a.login
            << "'\n";
  return kExitOk;
}

int run_info(const std::string& url, bool as_json) {
  auto c = central::Connection::open(url);
  if (!c) return fail(c.error());
  auto s = central::summarize(c.value());
  if (!s) return fail(s.error());
  const auto& x = s.value();
  if (as_json) {
    nlohmann::json j = {{"central", c.value().describe()}, {"schema_version", x.schema_version},
                        {"supported_schema_version", central::kCentralSchemaVersion}};
    for (const auto& [t, n] : x.counts) j["counts"][t] = n;
    for (const auto& [p, n] : x.sample_partitions) j["sample_partitions"][p] = n;
    for (const auto& [l, st] : x.station_logins) j["station_logins"][l] = st;
    std::cout << ats::app::json_text(j) << "\n";
    return kExitOk;
  }
  std::printf("central store: %s\ncentral schema version: %d (this ats supports %d)\n", c.value().describe().c_str(),
              x.schema_version, central::kCentralSchemaVersion);
  for (const auto& [t, n] : x.counts) std::printf("  %-17s %lld\n", t.c_str(), n);
  std::printf("sample partitions:");
  for (const auto& [p, n] : x.sample_partitions) std::printf(" %s (%lld)", p.c_str(), n);
  std::printf("\nstation logins:");
  for (const auto& [l, st] : x.station_logins) std::printf(" %s -> %s", l.c_str(), st.c_str());
  std::printf("\n");
  return kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("central", 91, [](CLI::App& app) {
  auto* cmd = app.add_subcommand("central", "Set up and inspect the factory's central PostgreSQL store "
                                            "(docs/central-store.md)");
  cmd->require_subcommand(1);
  const std::string url_help = "central store, postgresql://USER@HOST[:PORT]/DB (password from ~/.pgpass)";

  auto* init = cmd->add_subcommand("init", "Create or migrate the central schema (as the store's owner)");
  auto init_url = std::make_shared<std::string>();
  init->add_option("--db", *init_url, url_help)->required();
  ats::app::set_run(init, [init_url] { return run_init(*init_url); });

  auto* grant = cmd->add_subcommand("grant", "Give a login its role: a station's writer, an engineer (read-only), "
                                             "an exporter");
  auto g = std::make_shared<GrantArgs>();
  grant->add_option("login", g->login, "login role name (created without a password when missing)")->required();
  grant->add_option("--station", g->station, "the station this login writes for");
  grant->add_flag("--engineer", g->engineer, "read-only");
  grant->add_flag("--exporter", g->exporter, "reads, and records exports (ats export --db postgresql://…)");
  grant->add_option("--db", g->url, url_help)->required();
  ats::app::set_run(grant, [g] { return run_grant(*g); });

  auto* info = cmd->add_subcommand("info", "Central schema version, row counts, sample partitions, station logins");
  auto info_url = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  info->add_option("--db", *info_url, url_help)->required();
  info->add_flag("--json", *info_json, "print JSON");
  ats::app::set_run(info, [info_url, info_json] { return run_info(*info_url, *info_json); });
});
