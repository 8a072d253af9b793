// repository.hpp — stations, lots, devices, runs, run devices and events.
//
// Free functions on an open Database (one connection, one thread). Each call is
// atomic on its own (a SAVEPOINT when it writes more than one row), and works
// inside a caller's transaction too. Every failure is a value: constraint (a
// UNIQUE/CHECK rule), not_found (no such run/device), invalid_argument (empty
// serial, bad JSON, …), busy, io or internal; messages name the file and table.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace ats::db {

/// A new random RFC 4122 version-4 UUID, lowercase text
/// "xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx" (y in 8, 9, a, b). 122 random bits from
/// std::random_device.
std::string generate_guid_v4();

// ---- stations, lots, devices ------------------------------------------------

/// Insert the station `name` or, if it exists, update its location when a
/// non-empty one is given. Returns stations.id. invalid_argument on empty name.
[[nodiscard]] Result<RowId> upsert_station(Database& db, std::string_view name, std::string_view location = "");

/// Insert the lot `name` if missing. Returns lots.id. invalid_argument on empty name.
[[nodiscard]] Result<RowId> upsert_lot(Database& db, std::string_view name);

/// Insert the device by serial or update its model and lot (a non-empty lot is
/// upserted; an empty model/lot leaves the stored one unchanged). Returns devices.id.
[[nodiscard]] Result<RowId> upsert_device(Database& db, const DeviceInfo& device);

/// The device with this serial; not_found if none.
[[nodiscard]] Result<DeviceRecord> find_device(Database& db, std::string_view serial);
/// The device with this id; not_found if none.
[[nodiscard]] Result<DeviceRecord> find_device(Database& db, RowId device_id);
/// Devices of a lot, by serial; empty if the lot has none or does not exist.
[[nodiscard]] Result<std::vector<DeviceRecord>> list_devices_in_lot(Database& db, std::string_view lot);

// ---- runs -------------------------------------------------------------------

/// Create a run in status `running` with a new GUID; upserts the station.
[[nodiscard]] Result<RunRef> create_run(Database& db, const NewRun& run);

/// Set a run's status. For completed/aborted/interrupted ended_at is set to
/// `ended_at_utc` (empty = now); for running it is cleared. not_found if no such run.
[[nodiscard]] Status set_run_status(Database& db, RowId run_id, RunStatus status,
                                    std::string_view ended_at_utc = "");

/// Mark every run still `running` (optionally only of `station`) as
/// `interrupted` with ended_at = now (the crash time is not known), except
/// runs whose lease a live process holds (leases.hpp): those are running.
/// Call at station start-up, before starting a new run. Returns how many runs changed.
[[nodiscard]] Result<int> mark_interrupted_runs(Database& db, std::string_view station = "");

[[nodiscard]] Result<RunRecord> find_run(Database& db, RowId run_id);            ///< not_found if none
[[nodiscard]] Result<RunRecord> find_run_by_guid(Database& db, std::string_view guid);  ///< not_found if none

/// Runs a device took part in (through run_devices), oldest first.
[[nodiscard]] Result<std::vector<RunRecord>> list_runs_for_device(Database& db, RowId device_id);
/// Runs with at least one device of lot `lot`, oldest first.
[[nodiscard]] Result<std::vector<RunRecord>> list_runs_for_lot(Database& db, std::string_view lot);
/// Runs of station `station`, oldest first.
[[nodiscard]] Result<std::vector<RunRecord>> list_runs_for_station(Database& db, std::string_view station);

/// Register (or update slot/channel/load of) a device in a run. SampleWriter
/// also registers every (run, device) pair it sees, without slot/channel.
/// not_found if the run or device does not exist.
[[nodiscard]] Status add_run_device(Database& db, const RunDevice& rd);
/// Devices of a run, by device id.
[[nodiscard]] Result<std::vector<RunDevice>> list_run_devices(Database& db, RowId run_id);

// ---- events -----------------------------------------------------------------

/// Append an event; created_at is now (UTC). invalid_argument if detail_json is
/// not valid JSON; not_found if the run does not exist. Returns events.id.
[[nodiscard]] Result<RowId> add_event(Database& db, const NewEvent& event);
/// Events of a run ordered by time_s, then id.
[[nodiscard]] Result<std::vector<EventRecord>> events_for_run(Database& db, RowId run_id);

}  // namespace ats::db
