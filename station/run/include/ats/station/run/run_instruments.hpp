// run_instruments.hpp — which instruments a run uses, checked against the station file
// and recorded in run_instruments (docs/instruments.md "Instrument identity").
//
// When the links are open (connected and identified, nothing driven), the identity each
// instrument reported — the scanner's and the positioner's *IDN? answer, the chamber's
// Chamber::identity() ("" when its protocol has none) — and its endpoint are matched to
// the station file (station_file.hpp: by the serial field of the identity, else by role)
// and the calibration due date is judged on the station's date. An instrument past its
// due date refuses the run unless the operator allowed it (--allow-expired-calibration);
// then its row says so (expired_allowed = 1).
//
// After a reconnect the identity is read again (the driver's reconnect asks *IDN?): when
// it differs from the one recorded, another row is written at the run time of the
// reconnect (the instrument at the endpoint was swapped); the same identity writes nothing.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/run_instruments.hpp"
#include "ats/station/plan/station_file.hpp"
#include "ats/station/run/run_session.hpp"
#include "ats/thermal/error.hpp"

#include <chrono>
#include <string>
#include <vector>

namespace ats::station {

/// What one connected instrument says it is.
struct InstrumentIdentity {
  std::string role;      ///< "chamber", "scanner", "positioner"
  std::string endpoint;  ///< the driver's endpoint text
  std::string identity;  ///< as reported; "" when the protocol has none
};

/// The identities of the open links (chamber, scanner, positioner when there is one).
std::vector<InstrumentIdentity> link_identities(const StationLinks& links);

/// The rows of a run's instruments (run_id and time_s left 0) and what the operator is told.
struct InstrumentCheck {
  std::vector<db::RunInstrument> rows;
  std::vector<std::string> notes;    ///< serial mismatches, instruments the file does not name
  std::vector<std::string> expired;  ///< one line per instrument past its due date
  bool allowed = false;              ///< --allow-expired-calibration: expired instruments do not refuse
  bool refused() const { return !expired.empty() && !allowed; }
};

/// Match `identities` to `file` (null: no station file; every row then has no asset data)
/// and judge each matched instrument's calibration on `today`. With `allow_expired` an
/// expired instrument is not a refusal: its line stays in `expired`, its row is marked
/// expired_allowed, and refused() is false.
InstrumentCheck check_instruments(const std::vector<InstrumentIdentity>& identities, const StationFile* file,
                                  std::chrono::year_month_day today, bool allow_expired);

/// Store `check.rows` for run `run_id` at run time `time_s`, s. Fails like the store.
[[nodiscard]] thermal::Status record_run_instruments(db::Database& db, db::RowId run_id, double time_s,
                                                     const InstrumentCheck& check);

/// The scanner's or positioner's identity as its driver holds it now ("" when the driver
/// keeps none); for the check after a reconnect.
std::string current_identity(const StationLinks& links, const std::string& role);

}  // namespace ats::station
