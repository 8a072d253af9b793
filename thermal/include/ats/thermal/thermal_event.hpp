// thermal_event.hpp — what the profile runner tells the operator / run log.
//
// Events are values handed to a callback (ProfileRunner's EventFn); the
// runner does no I/O itself. `kind` is a short machine-readable word, the
// message one human-readable line.
//
// Kinds emitted by ProfileRunner:
//   run_start, precondition_done, cycle_start, segment_start, segment_end,
//   soak_stable, soak_timeout, link_error (first failure of an outage),
//   outage_start, bad_reading, limit_clip (guard started clipping),
//   safe_state (with the reason), resumed, stopped (chamber stopped after
//   safe_hold_s or on fatal error), completed.
#pragma once

#include <functional>
#include <string>

namespace ats::thermal {

struct ThermalEvent {
  double time_s = 0.0;   ///< clock time of the event, s (Clock::now_s())
  std::string kind;      ///< one of the kinds listed above
  std::string message;   ///< one line for the operator
};

using EventFn = std::function<void(const ThermalEvent&)>;

}  // namespace ats::thermal
