// run_sample.hpp — one sample of a run as the engine takes it, and the
// sampler that takes it (positioner moves, scans, conversion to mA).
//
// A sample is everything read at one deadline t_k = t0 + k·interval_s: the
// chamber state (from the last chamber reading), and for every position of
// the positioner one scan of the scanner, giving for each device read at that
// position its raw volts, its output current
//     output_ma = volts / load_ohm · 1000
// and its temperature (internal sensor channel if the device has one, else
// the fixture channel, else none). Raw readings are kept; derived values are
// recomputable from them.
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/error.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ats::station {

/// One device read at one position in one sample.
struct DeviceSampleReading {
  int device_index = 0;             ///< index into Plan::devices
  int output_channel = 0;
  double position_deg = 0.0;        ///< positioner angle (or the fixed orientation), degrees
  double a_i_g = 0.0;               ///< cos θ, g
  std::optional<double> volts;      ///< raw reading across the load resistor, V (nullopt: scan failed)
  std::optional<double> output_ma;  ///< volts / load_ohm · 1000, mA
  std::optional<double> temp_c;     ///< device temperature used (internal sensor, else fixture), °C
  std::optional<int> temp_channel;  ///< the channel temp_c came from
};

struct RunSample {
  std::uint64_t seq = 0;        ///< k, the sample's index on the run's grid (0-based)
  double time_s = 0.0;          ///< t_k on the run clock, s
  double lateness_s = 0.0;      ///< wake-up minus t_k, s
  std::string state;            ///< RunState name when taken
  int cycle = 0;                ///< 1-based; 0 before the profile
  int segment = 0;              ///< 1-based within the cycle; 0 before the profile
  std::optional<double> air_temp_c;      ///< chamber PV at the last good chamber reading, °C
  std::optional<double> setpoint_c;      ///< chamber setpoint, °C
  std::optional<double> fixture_temp_c;  ///< fixture channel of the scanner (else the controller's product probe), °C
  std::vector<DeviceSampleReading> readings;
  std::vector<std::string> errors;       ///< instrument failures during this sample (one line each)
};

/// Angles visited on each sample: the positioner's positions, or one pseudo
/// position (each device's fixed orientation) without a positioner.
std::vector<double> sample_angles_deg(const Plan& plan);

/// Takes samples for a plan with the given instruments. Does not own them.
class Sampler {
 public:
  /// `positioner` may be null exactly when the plan has no [positioner].
  Sampler(const Plan& plan, Scanner& scanner, Positioner* positioner, thermal::Clock& clock);

  /// Scanner configuration for the plan: volts channels = every device's
  /// output channel, temperature channels = devices' temp channels + fixture.
  static ScanConfig scan_config(const Plan& plan);

  /// Visit every angle (move, wait settled, scan) and fill `sample.readings`,
  /// `fixture_temp_c` and `errors`. Never throws for instrument failures:
  /// a failed scan leaves that position's readings without values and adds
  /// an error line; the returned Status is the worst outcome seen (ok when
  /// every scan succeeded).
  [[nodiscard]] thermal::Status take(RunSample& sample);

 private:
  const Plan& plan_;
  Scanner& scanner_;
  Positioner* positioner_;
  thermal::Clock& clock_;
  std::vector<double> angles_deg_;
};

}  // namespace ats::station
