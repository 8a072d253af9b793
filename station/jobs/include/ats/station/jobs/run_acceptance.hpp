// run_acceptance.hpp — [acceptance] at the end of a run: the run's own fit, judged.
//
// The station's end-of-run verdict (verdict.hpp: completeness, temp_band, training) says
// whether the run measured what the plan asked. Whether the device is acceptable is a
// property of its fit: accept_run() fits every device of the run exactly as `ats fit --run`
// does with the plan's defaults (so `ats fit --run ID` afterwards returns the same stored
// fit), and takes each fit's acceptance checks (fit JSON "acceptance": |b0|, |b1|, |s1|,
// firmware residual rms and noise against the plan's [acceptance], verdict.hpp) — the
// numbers `ats export`'s blob delivers in firmware. Each device's outcome is recorded as
// an event of the run, with its numbers:
//
//   message      "acceptance PASS  QA-0001  abs_bias pass  …  residual pass (firmware residual
//                (blob format 2: K0, K1, h) rms 6.1 µg (limit 20))  noise pass"
//   kind         info when it passed, warning otherwise
//   detail_json  {"serial", "overall", "fit_id", "checks": [{name, status, value, limit, unit, detail}]}
#pragma once

#include "ats/db/database.hpp"
#include "ats/station/jobs/fit_job.hpp"
#include "ats/station/run/verdict.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::station {

struct DeviceAcceptance {
  DeviceVerdict verdict;           ///< serial, overall, the acceptance checks
  db::RowId device_id = 0;
  std::optional<db::RowId> fit_id;  ///< the fit judged (none when its fit failed: one not_evaluated "fit" check)
  bool reused = false;              ///< that fit was already stored for the same runs and options
};

struct RunAcceptance {
  FitJobFailure failure = FitJobFailure::none;  ///< the fit job could not run at all
  std::string message;                          ///< one line when failure != none
  std::vector<DeviceAcceptance> devices;
};

/// Judge run `run_id` (completed) as above and record the events at run time `time_s`.
/// A plan without [acceptance] gives no devices and records nothing. Fails (failure set)
/// when the fit job does (unknown run, not completed, store error) or an event cannot be
/// written (runtime).
[[nodiscard]] RunAcceptance accept_run(db::Database& db, db::RowId run_id, double time_s);

}  // namespace ats::station
