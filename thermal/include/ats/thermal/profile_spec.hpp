// profile_spec.hpp — a thermal profile and hard limits as the plan states them.
//
// The plan loader (station) fills these; the timeline builder and the
// controllers (thermal) consume them. Units are in every field name.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace ats::thermal {

enum class SegmentKind {
  hold,  ///< keep the current target for duration_s
  ramp,  ///< move the device temperature to target_c at rate_c_per_min
  soak,  ///< keep target_c until stable (rate below stable_rate_c_per_min for stable_for_s), at most max_duration_s
};

struct SegmentSpec {
  SegmentKind kind = SegmentKind::hold;
  double target_c = 0.0;               ///< ramp/soak: temperature to reach / keep, °C
  double rate_c_per_min = 0.0;         ///< ramp: commanded device-temperature rate magnitude, °C/min (> 0)
  double duration_s = 0.0;             ///< hold: how long, s
  double stable_rate_c_per_min = 0.0;  ///< soak: "stable" means |dT/dt| below this, °C/min
  double stable_for_s = 0.0;           ///< soak: ... continuously for this long, s
  double max_duration_s = 0.0;         ///< soak: give up waiting after this long, s (then event + continue)
  std::string label;                   ///< optional name shown to the operator
};

struct ProfileSpec {
  double start_temp_c = 20.0;          ///< temperature the chamber is brought to before segment 1, °C
  std::vector<SegmentSpec> segments;   ///< one cycle
  int repeat_count = 1;                ///< number of cycles (>= 1)
};

/// Hard limits: no setpoint outside them is ever written; readings outside
/// them send the chamber to its safe state.
struct ThermalLimits {
  double min_air_temp_c = -45.0;
  double max_air_temp_c = 75.0;
  double min_dut_temp_c = -42.0;
  double max_dut_temp_c = 72.0;
  double max_rate_c_per_min = 3.0;       ///< largest commanded setpoint rate, °C/min
  double max_air_dut_diff_c = 15.0;      ///< largest |air − device| the cascade may command, °C
};

enum class ControlMode {
  cascade,      ///< air setpoint driven from the device temperature (outer loop)
  air_following ///< air setpoint follows the profile directly
};

enum class SafeAction {
  hold,          ///< keep the last good setpoint, then stop after safe_hold_s
  go_to_safe_temp ///< command safe_temp_c, then stop after safe_hold_s
};

/// The hold the chamber is left in when the station stops leaving the run
/// resumable (SIGTERM / SIGHUP). Every choice is reached through the setpoint
/// guard (at most max_rate_c_per_min); none can take the devices past their limits.
enum class StopHold {
  device_temp,  ///< setpoint = the device temperature at the stop, clamped into the DUT limits (default)
  safe_temp,    ///< setpoint = safe_temp_c
  stop_chamber  ///< stop the controller's loop (heater and cooler off)
};

/// What to do when the chamber link is lost or a reading is out of band.
struct SafeStateSpec {
  SafeAction action = SafeAction::go_to_safe_temp;
  double safe_temp_c = 20.0;     ///< inside the limits, °C
  double safe_hold_s = 600.0;    ///< after this long in safe state, stop the chamber, s
  bool resume_when_clear = true; ///< resume the profile when the link / reading recovers
  StopHold on_stop = StopHold::device_temp;  ///< the hold left behind by a resumable stop
};

}  // namespace ats::thermal
