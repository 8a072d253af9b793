// chamber_policy.hpp — what the run does with the chamber at its edges: the
// hold the station leaves the chamber in when it stops (operator stop, abort,
// end of the profile or of thermal training), and the verdict check over the
// controller's mode and alarms. The engine calls these; the runner
// (thermal/profile_runner.hpp) does the rate-limited writing.
//
// Leaving the chamber (drive_exit_hold): the runner's exit hold brings the
// setpoint to the target through the setpoint guard (at most
// max_rate_c_per_min, from what the controller holds) and the engine keeps
// stepping the runner, one control period at a time, until the controller
// holds the target — at most the ramp time |target − setpoint| / rate plus
// max(outage_to_safe_s, 3 periods) — or until the operator asks again
// (second Ctrl-C / SIGTERM). When it is cut short or not reached, the
// controller's own ramp rate (maps with one) is set to max_rate_c_per_min and
// the target written, so the controller finishes the ramp by itself; without
// a ramp register the last rate-limited setpoint stays. Either way an event
// says where the chamber was left.
//
// Targets (the clamps make sure no hold can take the devices past their limits):
//   stop (SIGTERM/SIGHUP)  safe_state.on_stop: hold_device_temp = device
//                          temperature clamped into [min_dut, max_dut] (the
//                          last air reading when no device reading), safe_temp
//                          = safe_temp_c, stop_chamber = the loop is stopped;
//   abort / training stop  safe_state.action: go_to_safe_temp = safe_temp_c,
//                          hold = the last setpoint clamped into the DUT limits;
//                          safe_hold_s = 0 then also stops the chamber;
//   end of the profile     the last target, clamped into the DUT limits.
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/station/run/verdict.hpp"
#include "ats/thermal/chamber.hpp"
#include "ats/thermal/profile_runner.hpp"

#include <functional>
#include <string>

namespace ats::station {

enum class ExitCause { stop, abort, end };

struct ExitPlan {
  double target_c = 0.0;
  bool stop_chamber = false;  ///< stop the loop after (or instead of, for on_stop = stop_chamber) the hold
  bool hold = true;           ///< false: no setpoint ramp (stop_chamber only)
  std::string why;            ///< for the events
};

/// The target for `cause` from the plan and the runner's last state (rules above).
ExitPlan exit_plan_for(const Plan& plan, const thermal::RunnerState& state, double final_target_c, ExitCause cause);

/// One line per thing done, for the run's events and the operator.
using ExitEventFn = std::function<void(bool fault, const std::string& message)>;

/// Drive the exit hold (see above): runner.step(), then `wait_period` (the
/// engine waits one control period on its clock; it may return early when an
/// operator request arrives), until reached. `cut_short` is polled between
/// periods. Returns true when the controller holds the target (or there was
/// nothing to hold).
bool drive_exit_hold(thermal::ProfileRunner& runner, thermal::Chamber& chamber, const Plan& plan,
                     const ExitPlan& exit, const std::function<void()>& wait_period,
                     const std::function<bool()>& cut_short, const ExitEventFn& event);

/// Verdict check "chamber_control": fail when the controller's loop was seen
/// not running while the run expected it, or its alarm word was set, for any
/// time (value: seconds, limit 0) — a verdict never passes over such a period.
VerdictCheck chamber_control_check(const thermal::RunnerState& state);

}  // namespace ats::station
