// chamber_watch.hpp — the controller's loop mode and alarm word, watched once
// per control period while a run expects the loop to be running. Pure class,
// no I/O: the profile runner feeds it the period's reading and carries out
// what it says (emit events, one restore write, suspension condition).
//
// Loop not running while expected (e.g. switched Off at the front panel):
//   period k    event mode_lost; when the controller allows it (may_restore),
//               one restore attempt (write the run value) — else the
//               condition holds at once;
//   period k+1… still not running: condition "controller loop not running …
//               after one restore attempt" (the runner's safe state / the
//               engine's suspension); no further restore attempts;
//   running again: event mode_restored, the condition clears. The next loss
//               gets its own restore attempt.
// Alarm word ≠ 0: event alarm (once per episode) and the condition holds at
// once while it stays set; 0 again: event alarm_cleared.
// Time accounting: every period in which the loop was seen not running while
// expected adds the time since the previous observation to loop_off_s(); the
// same for alarm_s(). A verdict must never pass over such time.
#pragma once

#include "ats/thermal/thermal_event.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ats::thermal {

struct WatchInput {
  double t_s = 0.0;
  bool link_ok = false;          ///< false: nothing was read this period (nothing is concluded)
  bool running = false;          ///< ChamberReading::running
  std::string mode;              ///< ChamberReading::mode, for messages
  std::uint32_t alarm_bits = 0;  ///< ChamberReading::alarm_bits
  bool loop_expected = false;    ///< the run has started the loop and has not stopped it
  bool may_restore = true;       ///< Chamber::may_restore_mode()
};

struct WatchVerdict {
  std::vector<ThermalEvent> events;  ///< to emit, in order
  bool restore = false;              ///< write the run value (start()) once, now
  std::string condition;             ///< non-empty: a suspension condition holds, and why
};

class ChamberWatch {
 public:
  WatchVerdict observe(const WatchInput& in);
  /// The restore write asked for by the last observe() failed (its error):
  /// the condition then holds from the next period on, without a second attempt.
  void restore_failed(const std::string& error);
  double loop_off_s() const { return loop_off_s_; }
  double alarm_s() const { return alarm_s_; }
  bool loop_lost() const { return loop_lost_; }

 private:
  bool loop_lost_ = false;
  bool restore_tried_ = false;
  std::string restore_error_;
  double lost_since_s_ = 0.0;
  std::uint32_t alarm_bits_ = 0;
  double alarm_since_s_ = 0.0;
  std::optional<double> last_t_s_;
  double loop_off_s_ = 0.0;
  double alarm_s_ = 0.0;
};

}  // namespace ats::thermal
