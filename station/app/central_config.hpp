// central_config.hpp — where a station's central store is: `--to URL`, else the
// [central] section of the station config file (docs/central-store.md "Station config").
//
//   [central]
//   url = "postgresql://st_a@central.factory.lan/ats"   # libpq URL; no password in it
//   sync_after_run = true                               # `ats run` syncs when a run ends
//
// The station config is the file given (--station-config FILE), else $ATS_STATION_CONFIG,
// else ./station.toml, else /etc/ats/station.toml when it exists (station::find_station_file).
// Other sections of that file ([station], [[instrument]]: station_file.hpp) belong to other
// commands and are not read here.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace ats::app {

struct CentralTarget {
  std::string url;              ///< libpq URL of the central store
  bool sync_after_run = false;  ///< [central] sync_after_run
  std::string from;             ///< where it came from, for messages: "--to" or the config file
};

/// The station config file to read ("" = none): `given`, else $ATS_STATION_CONFIG, else
/// ./station.toml, else /etc/ats/station.toml if it exists.
std::filesystem::path station_config_path(const std::string& given);

/// The [central] section of `path`. nullopt with `error` = "FILE:LINE: key 'url': …" when
/// the file cannot be read or the section is malformed; nullopt with `error` empty when
/// the file has no [central] section.
std::optional<CentralTarget> read_central_config(const std::filesystem::path& path, std::string& error);

/// `to` when given, else the config's; nullopt with `error` saying what to give when neither.
std::optional<CentralTarget> resolve_central_target(const std::string& to, const std::string& config, std::string& error);

}  // namespace ats::app
