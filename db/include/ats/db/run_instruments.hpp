// run_instruments.hpp — which instruments measured a run (table run_instruments,
// docs/schema.md "Instruments and firmware loads (v6)").
//
// A row holds what the instrument reported about itself (its identity text and
// the serial in it), the endpoint it was reached at, and — when the station file
// (station.toml) names it — the asset number, the serial the file gives, the
// calibration due date and state, and what it provides. Rows are written when a
// run starts and again when a reconnect finds a different identity at the
// endpoint; they are never updated.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/error.hpp"
#include "ats/db/records.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::db {

struct RunInstrument {
  RowId id = 0;                 ///< set by the store
  RowId run_id = 0;
  std::string role;             ///< "chamber", "scanner" or "positioner"
  std::string endpoint;         ///< as the driver names it, e.g. "scpi:/dev/pts/7@9600 8N1"
  std::string identity;         ///< as reported ("" when the protocol has no identity query)
  std::optional<std::string> serial;           ///< the serial field of the identity
  std::optional<std::string> asset;            ///< station file: asset number
  std::optional<std::string> asset_serial;     ///< station file: serial
  std::optional<std::string> calibration_due;  ///< station file: YYYY-MM-DD
  std::optional<std::string> provides_json;    ///< station file: JSON array of channels / sensors
  std::string matched_by = "none";             ///< "serial", "role" or "none"
  std::string calibration = "unknown";         ///< "ok", "expired" or "unknown"
  bool expired_allowed = false;                ///< the run went on past an expired calibration
  double time_s = 0.0;                         ///< run time when recorded, s
  std::string recorded_at_utc;                 ///< set by the store when empty
};

/// Append a row. Fails invalid_argument when role, matched_by or calibration is
/// not one of its values or provides_json is not valid JSON (the CHECKs of the
/// table), with the store's constraint error when the run does not exist;
/// returns run_instruments.id.
[[nodiscard]] Result<RowId> add_run_instrument(Database& db, const RunInstrument& row);

/// The rows of a run in the order they were recorded.
[[nodiscard]] Result<std::vector<RunInstrument>> run_instruments_for_run(Database& db, RowId run_id);

}  // namespace ats::db
