// run_instruments.hpp — an instrument row as `ats run` records it (db/run_instruments.hpp),
// for tests of what reads those rows (the run report, the central sync).
#pragma once

#include "ats/db/run_instruments.hpp"

namespace ats::test {

/// A LAN scanner of run `run_id` matched by role to a station-file asset whose serial
/// differs, calibration expired and allowed: every optional column set, a TAB in its
/// identity (text a COPY or an HTML page must carry exactly).
inline db::RunInstrument expired_scanner_row(db::RowId run_id) {
  db::RunInstrument r;
  r.run_id = run_id;
  r.role = "scanner";
  r.endpoint = "scpi:/dev/ttyUSB0@9600 8N1";
  r.identity = "Keysight Technologies,DAQ970A,MY59001234,A.03.02\twith a tab";
  r.serial = "MY59001234";
  r.asset = "AT-0042";
  r.asset_serial = "MY59009999";
  r.calibration_due = "2001-02-03";
  r.provides_json = R"({"channels":[101,102],"sensors":[]})";
  r.matched_by = "role";
  r.calibration = "expired";
  r.expired_allowed = true;
  r.recorded_at_utc = "2026-03-30T08:00:01.250Z";
  return r;
}

/// A Modbus chamber without an identity query and no station-file match, recorded at `time_s`.
inline db::RunInstrument bare_chamber_row(db::RowId run_id, double time_s) {
  db::RunInstrument r;
  r.run_id = run_id;
  r.role = "chamber";
  r.endpoint = "tcp://10.0.0.5:502 unit 1";
  r.time_s = time_s;
  r.recorded_at_utc = "2026-03-30T09:00:01.000Z";
  return r;
}

}  // namespace ats::test
