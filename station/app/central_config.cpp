// central_config.cpp — the [central] section of the station config (central_config.hpp).
#include "central_config.hpp"

#include "toml_file.hpp"

#include "ats/station/plan/station_file.hpp"
#include "ats/input/text.hpp"

#include <cstdlib>

namespace ats::app {
namespace {

std::string at(const std::filesystem::path& p, const toml::node& n) {
  return p.string() + ":" + std::to_string(n.source().begin.line);
}

}  // namespace

std::filesystem::path station_config_path(const std::string& given) { return station::find_station_file(given); }

std::optional<CentralTarget> read_central_config(const std::filesystem::path& path, std::string& error) {
  error.clear();
  const auto root = read_toml_file(path, error);
  if (!root) return std::nullopt;
  const toml::node* section = root->get("central");
  if (section == nullptr) return std::nullopt;
  if (!section->is_table()) {
    error = at(path, *section) + ": 'central' must be a table: [central] with url = \"postgresql://…\"";
    return std::nullopt;
  }
  CentralTarget t;
  t.from = path.string();
  for (const auto& [k, v] : *section->as_table()) {
    const std::string key(k.str());
    if (key == "url" && v.is_string()) {
      t.url = *v.value<std::string>();
      if (const auto problem = input::one_line_problem(t.url)) {
        error = at(path, v) + ": [central] url: " + *problem + "; expected \"postgresql://…\"";
        return std::nullopt;
      }
    } else if (key == "sync_after_run" && v.is_boolean()) {
      t.sync_after_run = *v.value<bool>();
    } else {
      error = at(path, v) + ": [central] key '" + key +
              (key == "url" ? "': expected a string \"postgresql://…\""
               : key == "sync_after_run" ? "': expected true or false"
                                         : "': unknown (expected url, sync_after_run)");
      return std::nullopt;
    }
  }
  if (t.url.empty()) {
    error = at(path, *section) + ": [central] needs url = \"postgresql://user@host/db\"";
    return std::nullopt;
  }
  return t;
}

std::optional<CentralTarget> resolve_central_target(const std::string& to, const std::string& config, std::string& error) {
  error.clear();
  std::optional<CentralTarget> from_file;
  const auto path = station_config_path(config);
  if (!path.empty()) {
    from_file = read_central_config(path, error);
    if (!error.empty()) return std::nullopt;
  }
  if (!to.empty()) return CentralTarget{to, from_file ? from_file->sync_after_run : false, "--to"};
  if (from_file) return from_file;
  error = "no central store: give --to postgresql://user@host/db, or url in the [central] section of the station "
          "config (--station-config FILE, $ATS_STATION_CONFIG or ./station.toml)";
  return std::nullopt;
}

}  // namespace ats::app
