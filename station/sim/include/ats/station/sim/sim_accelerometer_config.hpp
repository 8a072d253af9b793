// sim_accelerometer_config.hpp — read the simulated devices of the virtual rig
// from TOML (fixtures/rig/devices.toml; format in docs/instruments.md).
//
// Layout: optional top-level `fixture_temp_channels = [117]`, an optional
// [defaults] table, and one [[device]] table per unit. A key missing from a
// device is taken from [defaults]; missing from both, it keeps the default of
// SimAccelerometerParams, except the required `serial`, `seed`, `bias_g`,
// `k1_ref_ma_per_g`. Run-to-run keys live in [defaults.run_to_run] or
// [device.run_to_run].
#pragma once

#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/thermal/error.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace ats::station {

struct RigDevices {
  std::vector<SimAccelerometerParams> devices;
  std::vector<int> fixture_temp_channels;  ///< PT100 channels on the fixture (scanner °C channels)
};

/// Load and validate a devices file. Fails fatal with one line naming the file,
/// the line (when known), the device (index and serial) and the field, and what
/// was expected: e.g. "devices.toml:14: device[2] (SIM-0003): tau_s: expected a
/// number >= 0, got -5". Also refuses duplicate serials and channels.
[[nodiscard]] thermal::Result<RigDevices> load_devices_toml(const std::string& path);

/// The same from text; `source_name` is used in messages in place of a path.
[[nodiscard]] thermal::Result<RigDevices> parse_devices_toml(std::string_view text, const std::string& source_name);

}  // namespace ats::station
