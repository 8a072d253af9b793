// plan_toml.hpp — the text of the small plans the engine tests run: two QA-3000 devices on a
// three-channel scanner (channels 101, 102; fixture probe on 103), the virtual rig's limits, one
// ramp from 20 °C and a hold. Each test names what it varies; the rest is one text.
#pragma once

#include <string>
#include <string_view>

namespace ats::test {

/// The [limits] table the virtual rig's chamber (fixtures/rig/chamber.toml) is run within
/// (the same numbers as thermal::ThermalLimits' defaults).
inline constexpr std::string_view kRigLimitsToml =
    "[limits]\n"
    "min_air_temp_c = -45\n"
    "max_air_temp_c = 75\n"
    "min_dut_temp_c = -42\n"
    "max_dut_temp_c = 72\n"
    "max_rate_c_per_min = 3.0\n"
    "max_air_dut_diff_c = 15\n";

/// What a two-device plan varies between tests; the defaults are the RunEngine unit tests'
/// plan (station/run/tests/engine_bench.hpp).
struct TwoDevicePlan {
  std::string station_id = "TS-UNIT";  ///< [station] id
  std::string operator_name = "unit";  ///< [station] operator
  std::string serial_prefix = "U";     ///< the devices are <prefix>-1 (channel 101) and <prefix>-2 (channel 102)
  std::string lot = "L-UNIT";          ///< both devices' lot
  double outage_to_safe_s = 6;         ///< [chamber] outage_to_safe_s
  double ramp_target_c = 25;           ///< the ramp from start_temp_c = 20 ends here
  double ramp_rate_c_per_min = 2.0;
  double hold_s = 60;                  ///< the hold after the ramp
  double interval_s = 2;               ///< [sampling] interval_s
  bool cascade = true;                 ///< [control] mode = "cascade"; false: no [control] table (the default mode)
};

/// The plan's TOML: a Watlow F4T chamber over TCP on 127.0.0.1, a scanner at "/tmp/unused"
/// (nplc 1), 1000 Ω loads, kRigLimitsToml, and on an outage: go to 20 °C, hold 600 s, resume
/// when clear. Numbers are written as std::ostream writes a double (2.0 → "2").
std::string two_device_plan_toml(const TwoDevicePlan& p);

}  // namespace ats::test
