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
//
// Partial scans: a channel whose reading is faulted (overload, out of range:
// a loose cable) is read again on its own plan.recovery.channel_retries times
// (Scanner::read_channel); if it is still faulted, the readings that need it
// have no value (recorded as missing for that device and sample) and the
// channel is listed in RunSample::channel_faults. The other devices' readings
// are kept.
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

/// A channel still faulted after its retries, in one sample.
struct ChannelFault {
  int channel = 0;
  std::string message;  ///< the scanner's reason, with the raw reply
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
  std::vector<ChannelFault> channel_faults;  ///< channels still faulted after their retries
  thermal::Status scanner_status;        ///< worst scanner outcome of this sample (ok when not asked)
  thermal::Status positioner_status;     ///< worst positioner outcome of this sample
};

/// Which instrument links the sampler may use (a lost link is left alone
/// until LinkSupervisor has reopened it).
struct LinksUp {
  bool scanner = true;
  bool positioner = true;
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

  /// Visit every angle (move, wait settled, scan, retry faulted channels) and
  /// fill `sample.readings`, `fixture_temp_c`, `errors`, `channel_faults` and
  /// the per-instrument statuses. Never throws for instrument failures: a
  /// failed scan leaves that position's readings without values and adds an
  /// error line; an instrument whose link is not up is not asked (its
  /// readings are missing). The returned Status is the worst outcome seen (ok
  /// when every call succeeded; faulted channels do not count).
  [[nodiscard]] thermal::Status take(RunSample& sample, LinksUp up = {});

 private:
  const Plan& plan_;
  Scanner& scanner_;
  Positioner* positioner_;
  thermal::Clock& clock_;
  std::vector<double> angles_deg_;
  std::vector<int> used_channels_;  ///< channels a reading or the fixture needs

  /// Read each faulted channel the plan uses again (channel_retries times);
  /// what stays faulted goes to sample.channel_faults.
  void retry_faulted(Scan& scan, RunSample& sample, thermal::Status& worst);
};

}  // namespace ats::station
