// rig_state.hpp — what a killed virtual rig comes back with (`ats rig --state FILE`).
//
// A real chamber does not forget its setpoint, its loop state or its
// temperature because the station's simulator process died. With a state
// file the rig saves, every kStateSave_s of wall time, the chamber model's
// physical state and its controller's settings; a rig started with an
// existing file restores them (every mass at the devices' mean temperature,
// the setpoint, the ramp rate, the loop running or not) and, on scaled time,
// lets the chamber go on for the wall time it was away × the time scale
// before it serves — so a rig killed and restarted mid-run is, to the
// station, a link outage and nothing more.
#pragma once

#include "ats/thermal/error.hpp"

#include <filesystem>
#include <vector>

namespace ats::station {

struct RigState {
  double sim_time_s = 0.0;
  double air_temp_c = 20.0;
  double fixture_temp_c = 20.0;
  std::vector<double> device_temps_c;
  double setpoint_c = 20.0;
  double ramp_rate_c_per_min = 0.0;
  bool running = false;
  double saved_unix_s = 0.0;  ///< UTC when saved, Unix s
};

/// Wall time between two saves, s.
inline constexpr double kStateSave_s = 0.2;

/// Read a state file. Fails fatal naming the file and the field that is
/// missing or not a finite number.
[[nodiscard]] thermal::Result<RigState> load_rig_state(const std::filesystem::path& path);

/// Write it atomically (a temporary file beside it, then rename): a rig
/// killed while saving leaves the previous state. Fails fatal naming the file.
[[nodiscard]] thermal::Status save_rig_state(const std::filesystem::path& path, const RigState& state);

}  // namespace ats::station
