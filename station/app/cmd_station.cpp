// cmd_station.cpp — `ats station check [--station FILE] [--json]`: the calibration state of
// every instrument of the station file (station_file.hpp) on today's date (local time).
//
//   ats station check --station /etc/ats/station.toml
//   station ST-01 (/etc/ats/station.toml), 2026-12-18
//   scanner     AT-0042  serial MY59001234  due 2027-03-31  ok
//   chamber     CH-7     serial -           due 2027-01-05  due in 18 days
//
// With --json one object: {"station", "file", "today", "instruments": [{role, asset, serial,
// model, calibration_due, days_left, state ("ok" | "due_soon" | "expired"), text, channels,
// sensors}]}. Exit codes: 0 every instrument ok or due soon; 1 the file is bad or an
// instrument is expired (a run would be refused); 2 no station file (give --station FILE,
// set ATS_STATION_CONFIG, or put one at ./station.toml or /etc/ats/station.toml).
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/input/enum_names.hpp"
#include "ats/station/plan/station_file.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

using namespace ats;

constexpr input::EnumNames<station::CalibrationState, 3> kCalibrationState{{
    {station::CalibrationState::ok, "ok"},
    {station::CalibrationState::due_soon, "due_soon"},
    {station::CalibrationState::expired, "expired"},
}};

int run_check(const std::string& given, bool json) {
  const auto path = station::find_station_file(given);
  if (path.empty()) {
    std::cerr << "ats station check: no station file: give --station FILE, set ATS_STATION_CONFIG, or put one at "
                 "./station.toml or /etc/ats/station.toml (docs/instruments.md \"The station file\")\n";
    return app::kExitUsage;
  }
  const auto loaded = station::load_station_file(path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::cerr << station::format_plan_error(e) << "\n";
    return app::kExitBadInput;
  }
  const station::StationFile& sf = *loaded.station;
  const auto today = station::local_today();
  bool expired = false;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& inst : sf.instruments) {
    const auto state = station::calibration_state(inst, today);
    expired = expired || state == station::CalibrationState::expired;
    list.push_back({{"role", inst.role}, {"asset", inst.asset}, {"serial", inst.serial}, {"model", inst.model},
                    {"calibration_due", station::date_text(inst.calibration_due)},
                    {"days_left", station::days_until_due(inst, today)},
                    {"state", input::name_of(kCalibrationState, state, "ok")},
                    {"text", station::describe_calibration(inst, today)}, {"channels", inst.channels},
                    {"sensors", inst.sensors}});
  }
  if (json) {
    std::cout << app::json_text(nlohmann::json{{"station", sf.station_id}, {"file", path.string()},
                                               {"today", station::date_text(today)}, {"instruments", list}})
              << "\n";
  } else {
    std::cout << "station " << (sf.station_id.empty() ? "(no [station] id)" : sf.station_id) << " (" << path.string()
              << "), " << station::date_text(today) << "\n";
    if (sf.instruments.empty()) std::cout << "no [[instrument]] in the file\n";
    for (const auto& i : list) {
      char line[512];
      std::snprintf(line, sizeof line, "%-11s %-12s serial %-14s due %s  %s", i["role"].get<std::string>().c_str(),
                    i["asset"].get<std::string>().c_str(),
                    i["serial"].get<std::string>().empty() ? "-" : i["serial"].get<std::string>().c_str(),
                    i["calibration_due"].get<std::string>().c_str(), i["text"].get<std::string>().c_str());
      std::cout << line << "\n";
    }
  }
  if (expired && !json)
    std::cerr << "ats station check: an instrument is past its calibration due date: `ats run` refuses to start "
                 "(unless --allow-expired-calibration)\n";
  return expired ? app::kExitBadInput : app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("station", 92, [](CLI::App& app) {
  auto* station = app.add_subcommand("station", "The station file: instruments, asset numbers, calibration dates");
  station->require_subcommand(1);
  auto* check = station->add_subcommand("check", "Print every instrument's calibration state (ok / due in N days / expired)");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  check->add_option("--station", *file,
                    "station file (default $ATS_STATION_CONFIG, else ./station.toml, else /etc/ats/station.toml)");
  check->add_flag("--json", *json, "print JSON for other programs");
  ats::app::set_run(check, [file, json] { return run_check(*file, *json); });
});
