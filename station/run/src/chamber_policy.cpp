// chamber_policy.cpp — the hold the chamber is left in, and the chamber verdict check (chamber_policy.hpp).
#include "ats/station/run/chamber_policy.hpp"

#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ats::station {

namespace {
double clamp_dut(const Plan& plan, double c) {
  return std::clamp(c, plan.limits.min_dut_temp_c, plan.limits.max_dut_temp_c);
}
}  // namespace

ExitPlan exit_plan_for(const Plan& plan, const thermal::RunnerState& st, double final_target_c, ExitCause cause) {
  ExitPlan e;
  const auto& safe = plan.safe_state;
  switch (cause) {
    case ExitCause::stop:
      e.why = "station stopping (run resumable)";
      if (safe.on_stop == thermal::StopHold::stop_chamber) {
        e.hold = false;
        e.stop_chamber = true;
      } else if (safe.on_stop == thermal::StopHold::safe_temp) {
        e.target_c = safe.safe_temp_c;
      } else {
        const double from_c = std::isfinite(st.device_temp_c) ? st.device_temp_c
                              : std::isfinite(st.air_temp_c)   ? st.air_temp_c
                                                               : safe.safe_temp_c;
        e.target_c = clamp_dut(plan, from_c);
      }
      break;
    case ExitCause::abort:
      e.why = "run aborted";
      e.target_c = safe.action == thermal::SafeAction::go_to_safe_temp
                       ? safe.safe_temp_c
                       : clamp_dut(plan, std::isfinite(st.air_setpoint_c) ? st.air_setpoint_c : safe.safe_temp_c);
      e.stop_chamber = safe.safe_hold_s <= 0.0;
      break;
    case ExitCause::end:
      e.why = "profile complete";
      e.target_c = clamp_dut(plan, final_target_c);
      break;
  }
  return e;
}

bool drive_exit_hold(thermal::ProfileRunner& runner, thermal::Chamber& chamber, const Plan& plan, const ExitPlan& exit,
                     const std::function<void()>& wait_period, const std::function<bool()>& cut_short,
                     const ExitEventFn& event) {
  bool reached = true;
  if (exit.hold) {
    runner.begin_exit_hold(exit.target_c, exit.why);
    const thermal::RunnerState& st = runner.state();
    const double from_c = std::isfinite(st.air_setpoint_c) ? st.air_setpoint_c : exit.target_c;
    const double bound_s = std::abs(exit.target_c - from_c) / plan.limits.max_rate_c_per_min * 60.0 +
                           std::max(plan.chamber.outage_to_safe_s, 3.0 * plan.interval_s) + plan.interval_s;
    const double start_s = st.time_s;
    bool cut = false;
    while (!runner.exit_hold_reached()) {
      if (cut_short && cut_short()) {
        cut = true;
        break;
      }
      runner.step();
      if (runner.exit_hold_reached() || runner.state().time_s - start_s > bound_s) break;
      wait_period();
    }
    reached = runner.exit_hold_reached();
    if (!reached) {
      const double held_c = runner.state().air_setpoint_c;
      std::string msg = std::string(cut ? "exit hold cut short by the operator" : "exit hold not reached in " +
                                                                                     thermal::format_duration_s(bound_s)) +
                        ": the controller holds " + thermal::format_temp_c(held_c) + " on its way to " + thermal::format_temp_c(exit.target_c);
      if (chamber.has_ramp_rate()) {
        // The controller finishes the ramp by itself, at the plan's rate.
        const auto r = chamber.write_ramp_rate_c_per_min(plan.limits.max_rate_c_per_min);
        const auto w = r ? chamber.apply_setpoint_c(exit.target_c) : thermal::Result<double>(std::unexpected(r.error()));
        msg += w ? "; the controller ramps the rest at its own ramp rate" : "; handing the ramp to the controller failed: " + w.error().message;
      } else {
        msg += " (no controller ramp register: left at the last rate-limited setpoint)";
      }
      event(true, msg);
    }
    runner.flush_reports();
  }
  if (exit.stop_chamber) {
    if (auto st = chamber.stop(); !st) event(true, exit.why + ": chamber stop failed: " + st.error().message);
    else event(false, exit.why + ": chamber stopped (heater and cooler off)");
  }
  return reached;
}

VerdictCheck chamber_control_check(const thermal::RunnerState& st) {
  VerdictCheck c;
  c.name = "chamber_control";
  c.unit = "s";
  c.limit = 0.0;
  c.value = st.loop_off_s + st.alarm_s;
  c.status = c.value > 0.0 ? CheckStatus::fail : CheckStatus::pass;
  char b[200];
  if (c.value > 0.0)
    std::snprintf(b, sizeof b, "the chamber controller's loop was not running for %.0f s and its alarm word set for %.0f s while the run expected it",
                  st.loop_off_s, st.alarm_s);
  else
    std::snprintf(b, sizeof b, "controller loop running and no alarm whenever it was read");
  c.detail = b;
  return c;
}

}  // namespace ats::station
