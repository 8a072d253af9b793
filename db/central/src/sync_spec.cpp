// sync_spec.cpp — the carried tables and columns (see ats/db/central/sync_spec.hpp).
// Order inside a table is the order the sync reads, copies and compares.
#include "ats/db/central/sync_spec.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace ats::db::central {
namespace {

using T = ColumnType;

constexpr std::array kStations{
    SyncColumn{"name", T::text},
    SyncColumn{"location", T::text},
};
constexpr std::array kLots{
    SyncColumn{"name", T::text},
};
constexpr std::array kDevices{
    SyncColumn{"serial", T::text},
    SyncColumn{"model", T::text},
    SyncColumn{"lot_id", T::integer, "lots"},
};
constexpr std::array kRuns{
    SyncColumn{"guid", T::uuid},
    SyncColumn{"station_id", T::integer, "stations"},
    SyncColumn{"operator", T::text},
    SyncColumn{"plan_path", T::text},
    SyncColumn{"plan_toml", T::text},
    SyncColumn{"status", T::text},
    SyncColumn{"software_version", T::text},
    SyncColumn{"started_at", T::timestamp},
    SyncColumn{"ended_at", T::timestamp},
    SyncColumn{"notes", T::text},
    SyncColumn{"source", T::text},
    SyncColumn{"source_file", T::text},
};
constexpr std::array kRunDevices{
    SyncColumn{"run_id", T::integer, "runs"},
    SyncColumn{"device_id", T::integer, "devices"},
    SyncColumn{"slot", T::integer},
    SyncColumn{"channel", T::integer},
    SyncColumn{"load_ohm", T::real},
};
constexpr std::array kSamples{
    SyncColumn{"run_id", T::integer, "runs"},
    SyncColumn{"seq", T::integer},
    SyncColumn{"device_id", T::integer, "devices"},
    SyncColumn{"time_s", T::real},
    SyncColumn{"cycle", T::integer},
    SyncColumn{"segment", T::integer},
    SyncColumn{"setpoint_c", T::real},
    SyncColumn{"air_temp_c", T::real},
    SyncColumn{"fixture_temp_c", T::real},
    SyncColumn{"dut_temp_c", T::real},
    SyncColumn{"position_deg", T::real},
    SyncColumn{"raw_value", T::real},
    SyncColumn{"raw_unit", T::text},
    SyncColumn{"input_g", T::real},
    SyncColumn{"pendulous_g", T::real},
    SyncColumn{"output_axis_g", T::real},
};
constexpr std::array kChamberLog{
    SyncColumn{"run_id", T::integer, "runs"},
    SyncColumn{"time_s", T::real},
    SyncColumn{"setpoint_c", T::real},
    SyncColumn{"air_temp_c", T::real},
    SyncColumn{"product_temp_c", T::real},
};
constexpr std::array kEvents{
    SyncColumn{"run_id", T::integer, "runs"},
    SyncColumn{"time_s", T::real},
    SyncColumn{"kind", T::text},
    SyncColumn{"message", T::text},
    SyncColumn{"detail_json", T::text},
    SyncColumn{"created_at", T::timestamp},
};
constexpr std::array kFits{
    SyncColumn{"device_id", T::integer, "devices"},
    SyncColumn{"model", T::text},
    SyncColumn{"software_version", T::text},
    SyncColumn{"created_at", T::timestamp},
    SyncColumn{"result_json", T::text},
};
constexpr std::array kFitRuns{
    SyncColumn{"fit_id", T::integer, "fits"},
    SyncColumn{"run_id", T::integer, "runs"},
};
constexpr std::array kCoefficientSets{
    SyncColumn{"fit_id", T::integer, "fits"},
    SyncColumn{"device_id", T::integer, "devices"},
    SyncColumn{"format", T::text},
    SyncColumn{"blob", T::blob},
    SyncColumn{"exported_by", T::text},
    SyncColumn{"exported_at", T::timestamp},
    SyncColumn{"crc32", T::integer},
    SyncColumn{"output_path", T::text},
};
constexpr std::array kRunParameters{
    SyncColumn{"run_id", T::integer, "runs"},
    SyncColumn{"device_id", T::integer, "devices"},
    SyncColumn{"name", T::text},
    SyncColumn{"value", T::real},
    SyncColumn{"sigma", T::real},
    SyncColumn{"unit", T::text},
    SyncColumn{"fit_id", T::integer, "fits"},
};

constexpr std::array kRunInstruments{
    SyncColumn{"run_id", T::integer, "runs"},
    SyncColumn{"role", T::text},
    SyncColumn{"endpoint", T::text},
    SyncColumn{"identity", T::text},
    SyncColumn{"serial", T::text},
    SyncColumn{"asset", T::text},
    SyncColumn{"asset_serial", T::text},
    SyncColumn{"calibration_due", T::text},
    SyncColumn{"provides", T::text},
    SyncColumn{"matched_by", T::text},
    SyncColumn{"calibration", T::text},
    SyncColumn{"expired_allowed", T::integer},
    SyncColumn{"time_s", T::real},
    SyncColumn{"recorded_at", T::timestamp},
};
constexpr std::array kFirmwareLoads{
    SyncColumn{"guid", T::uuid},
    SyncColumn{"device_serial", T::text},
    SyncColumn{"crc32", T::integer},
    SyncColumn{"result", T::text},
    SyncColumn{"detail", T::text},
    SyncColumn{"port", T::text},
    SyncColumn{"blob_path", T::text},
    SyncColumn{"loaded_by", T::text},
    SyncColumn{"loaded_at", T::timestamp},
};

const std::array kTables{
    SyncTable{"stations", kStations},
    SyncTable{"lots", kLots},
    SyncTable{"devices", kDevices},
    SyncTable{"runs", kRuns},
    SyncTable{"run_devices", kRunDevices},
    SyncTable{"samples", kSamples},
    SyncTable{"chamber_log", kChamberLog},
    SyncTable{"events", kEvents},
    SyncTable{"fits", kFits},
    SyncTable{"fit_runs", kFitRuns},
    SyncTable{"coefficient_sets", kCoefficientSets},
    SyncTable{"run_parameters", kRunParameters},
    SyncTable{"run_instruments", kRunInstruments},
    SyncTable{"firmware_loads", kFirmwareLoads},
};

constexpr std::string_view kOwnId = "a station's own row id; the central store numbers its rows";
constexpr std::string_view kInResultJson =
    "a copy of result_json's \"incomplete\" / \"temp_range_c\", which the central reader reads (current fit)";
constexpr std::string_view kLocalTime = "when this station's store first saw it; the central store records its own";

constexpr std::array kNotCarried{
    NotCarried{"schema_migrations", "*", "the station store's own version history; the central store has its own"},
    NotCarried{"run_sessions", "*",
               "which process on the station drives a run (pid, host, heartbeat): the station's own; the run's "
               "events (resumed, lease taken over) and its final state are carried"},
    NotCarried{"stations", "id", kOwnId},
    NotCarried{"stations", "created_at", kLocalTime},
    NotCarried{"lots", "id", kOwnId},
    NotCarried{"lots", "created_at", kLocalTime},
    NotCarried{"devices", "id", kOwnId},
    NotCarried{"devices", "created_at", kLocalTime},
    NotCarried{"runs", "id", kOwnId},
    NotCarried{"events", "id", kOwnId},
    NotCarried{"fits", "id", kOwnId},
    NotCarried{"fits", "request_key", "names this store's run ids: `ats fit`'s check for a fit it already stored"},
    NotCarried{"fits", "incomplete", kInResultJson},
    NotCarried{"fits", "temp_min_c", kInResultJson},
    NotCarried{"fits", "temp_max_c", kInResultJson},
    NotCarried{"fit_pins", "*", "a station's hand choice of a current fit (`ats fit --pin`); the central store applies "
                                "the rule to the fits it holds (docs/central-store.md)"},
    NotCarried{"coefficient_sets", "id", kOwnId},
    NotCarried{"run_instruments", "id", kOwnId},
    NotCarried{"firmware_loads", "id", kOwnId},
};

}  // namespace

std::span<const SyncTable> sync_tables() { return kTables; }

const SyncTable& sync_table(std::string_view name) {
  for (const auto& t : kTables)
    if (t.name == name) return t;
  throw std::out_of_range("sync_table: no carried table '" + std::string(name) + "'");
}

std::span<const NotCarried> not_carried() { return kNotCarried; }

std::string column_list(const SyncTable& table, std::string_view prefix) {
  std::string out;
  for (const auto& c : table.columns) {
    if (!out.empty()) out += ", ";
    out += prefix;
    out += c.name;
  }
  return out;
}

}  // namespace ats::db::central
