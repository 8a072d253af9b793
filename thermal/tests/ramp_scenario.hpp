// ramp_scenario.hpp — the reference ramp, shared by the in-process
// runner tests, the over-Modbus end-to-end test and the ramp-uniformity bench,
// so all three measure the same scenario.
//
// Profile: start +20 °C, ramp to +70 °C at 1 °C/min, soak at +70 °C until
// |dT/dt| < 0.05 °C/min for 10 min (at most 3 h).
#pragma once

#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/profile_spec.hpp"
#include "segments.hpp"

namespace ats::thermal::testing {

// Figure of merit (docs/thermal-control.md): least-squares slope of each
// device's noise-free temperature over 5-min windows (stride 30 s), from 5 min
// after the ramp starts until the reference reaches the target.
inline constexpr double kSettleS = 300.0;
inline constexpr double kWindowS = 300.0;
inline constexpr double kStrideS = 30.0;
// Requirement: the devices' rate stays within 3 % of nominal in cascade mode.
inline constexpr double kRateTolerance = 0.03;

/// Limits with room for the air lead: the air must lead the devices by R·τ ≈ 13 °C
/// at the top of a 1 °C/min ramp to +70 °C; with the default +75 °C air limit
/// the last minutes of the ramp would slow down. The setpoint may move at
/// 5 °C/min: building that lead at 3 °C/min takes 4.3 min, after which the
/// devices cannot be at rate 5 min into the ramp (best open-loop shape on the
/// chamber model: 2.96 % rate error; docs/thermal-control.md).
inline ThermalLimits ramp_limits() {
  ThermalLimits l;
  l.max_air_temp_c = 90.0;
  l.max_dut_temp_c = 80.0;
  l.max_rate_c_per_min = 5.0;
  return l;
}

/// The runner of the outage scenarios (the link silent for 30 or 60 s from 1200 s into
/// the ramp): the safe state after 20 s without answers, resuming when the link is clear
/// or not; everything else the defaults.
inline RunnerConfig outage_runner_config(bool resume_when_clear) {
  RunnerConfig cfg;
  cfg.max_outage_s = 20.0;
  cfg.safe.resume_when_clear = resume_when_clear;
  return cfg;
}

/// +20 → +70 °C at 1 °C/min, then a soak at +70 °C.
inline ProfileSpec ramp_20_to_70() {
  ProfileSpec p;
  p.start_temp_c = 20.0;
  p.segments = {ramp(70.0, 1.0, "up"), soak(70.0, 600.0, 3 * 3600.0)};
  return p;
}

}  // namespace ats::thermal::testing
