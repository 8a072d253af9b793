// sim_accelerometer_bank.hpp — the simulated devices of a rig as a ScanSource.
//
// Wires SimAccelerometers to scanner channels the way devices.toml says:
// a device's output_channel reads its load-resistor volts, its temp_channel
// its internal sensor (°C), and the fixture channels the fixture temperature.
// The physics (case temperature of each device, fixture temperature, table
// angle) comes from callbacks the rig provides, evaluated at the sample time
// the simulated scanner asks for.
//
// Thread safety: value() is called from the scanner server's thread and
// serialises access to the devices with a mutex; the callbacks must be safe to
// call from that thread. start_run() may be called from any thread.
#pragma once

#include "ats/station/instruments/positioner.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/station/rig/sim_scanner_server.hpp"
#include "ats/station/instruments/scanner.hpp"

#include <functional>
#include <map>
#include <mutex>
#include <vector>

namespace ats::station {

struct BankPhysics {
  /// Case temperature of device `index` (order of devices.toml) at sim time t_s, °C.
  std::function<double(std::size_t index, double t_s)> case_temp_c;
  /// Fixture sensor temperature at t_s, °C.
  std::function<double(double t_s)> fixture_temp_c;
  /// Table angle at t_s, degrees (gravity_at_angle gives a_i, a_p, a_o). Empty: 0°.
  std::function<double(double t_s)> table_angle_deg;
};

class SimAccelerometerBank final : public ScanSource {
 public:
  /// Throws std::invalid_argument when a device's parameters are unusable
  /// (load_devices_toml() has already refused those with a clear message).
  SimAccelerometerBank(const RigDevices& rig, BankPhysics physics);

  /// Volts on a device's output channel, °C on its internal-sensor channel or
  /// on a fixture channel. A channel nothing is wired to reads 0.0 (an open,
  /// shorted input on a real meter reads about 0 V).
  double value(int channel, ChannelKind kind, double time_s) override;

  /// Start run `run_number` on every device (see SimAccelerometer::start_run).
  void start_run(int run_number);

  /// Scan configuration covering every wired channel of the rig.
  ScanConfig scan_config(double nplc = 10) const;

  std::size_t size() const { return devices_.size(); }
  /// Truth of device `index` in the current run (copy, taken under the lock).
  AccelTruth truth(std::size_t index) const;

 private:
  struct Wire {
    std::size_t device;
    bool is_output;
  };
  BankPhysics physics_;
  mutable std::mutex mutex_;
  std::vector<SimAccelerometer> devices_;
  std::map<int, Wire> wiring_;
  std::vector<int> fixture_channels_;
};

}  // namespace ats::station
