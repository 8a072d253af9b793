// time_axis.hpp — where a resumed run's time axis continues (pure logic).
//
// Run time is one axis for the whole run, across sessions (processes), and it
// carries the interruption: a resumed session starts at the run time it is
// NOW, not where the stored data ended, so rates over the gap stay true and
// no stored row (sample, chamber_log, event) is ever met again.
//
//   t_now = clock_now − epoch_clock_s(last session)              "continued"
//       when this session's clock is the last session's and it ran on
//       meanwhile (the same rig process; for wall time, UTC:
//       t_now = unix_now − epoch_unix_s), giving t_now >= last_stored_s;
//   t_now = heartbeat_time_s + (unix_now − heartbeat_unix_s) · rate   "estimated"
//       otherwise (the rig restarted and its time began again): rate = 1 on
//       wall time, the time scale of a scaled rig, 0 on stepped time (it
//       stands still without a station);
//   t_now = max(t_now, last_stored_s)                         never backwards.
//
// The grid continues at
//   next_k = max(last_k + 1, ceil(t_now / interval_s))   (and past last_stored_s)
// and the grid samples in between, skipped = next_k − (last_k + 1), are the
// interruption: left out of the devices' expected readings, said in the
// "resumed" event.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace ats::station {

/// What the last session stored about its time.
struct PriorSession {
  std::string clock;                    ///< "real", "rig-stepped", "rig-scaled x600"
  std::optional<double> epoch_clock_s;  ///< its clock's reading at run time 0, s
  std::optional<double> epoch_unix_s;   ///< UTC (Unix s) at run time 0
  std::optional<double> heartbeat_time_s;  ///< run time at its last heartbeat, s
  std::optional<double> heartbeat_unix_s;  ///< UTC of that heartbeat, Unix s
};

struct TimeAxisInput {
  std::optional<PriorSession> last;       ///< none for runs stored before sessions existed
  double last_stored_s = 0.0;             ///< latest time_s of any stored row (samples, chamber_log, events)
  std::optional<std::int64_t> last_k;     ///< last grid index taken (sample or chamber_log row)
  double interval_s = 10.0;
  std::string clock;                      ///< this session's clock name
  double clock_now_s = 0.0;               ///< this session's clock now, s
  double unix_now_s = 0.0;                ///< UTC now, Unix s
};

struct TimeAxisContinuation {
  double t_now_s = 0.0;           ///< run time now, s
  std::uint64_t next_k = 0;       ///< first grid index this session takes
  std::uint64_t skipped = 0;      ///< grid samples the interruption left out
  double epoch_s = 0.0;           ///< this session's clock reading at run time 0: clock_now − t_now
  bool exact = false;             ///< "continued" (true) or "estimated"
  std::string how;                ///< one line for the "resumed" event
};

/// Clock rate against wall time from the clock's name: 1 for "real", N for
/// "rig-scaled xN", 0 for "rig-stepped".
double clock_rate(const std::string& clock);

TimeAxisContinuation continue_time_axis(const TimeAxisInput& in);

}  // namespace ats::station
