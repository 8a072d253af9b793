// sim_accelerometer_bank.cpp — SimAccelerometers behind the simulated scanner.
#include "ats/station/rig/sim_accelerometer_bank.hpp"

#include <algorithm>

namespace ats::station {

SimAccelerometerBank::SimAccelerometerBank(const RigDevices& rig, BankPhysics physics)
    : physics_(std::move(physics)), fixture_channels_(rig.fixture_temp_channels) {
  for (std::size_t i = 0; i < rig.devices.size(); ++i) {
    const auto& p = rig.devices[i];
    devices_.emplace_back(p);
    if (p.output_channel != 0) wiring_[p.output_channel] = {i, true};
    if (p.temp_channel != 0) wiring_[p.temp_channel] = {i, false};
  }
}

double SimAccelerometerBank::value(int channel, ChannelKind /*kind*/, double time_s) {
  std::lock_guard lock(mutex_);
  if (std::find(fixture_channels_.begin(), fixture_channels_.end(), channel) != fixture_channels_.end()) {
    return physics_.fixture_temp_c ? physics_.fixture_temp_c(time_s) : 0.0;
  }
  const auto it = wiring_.find(channel);
  if (it == wiring_.end()) return 0.0;
  auto& dev = devices_[it->second.device];
  const double case_c = physics_.case_temp_c(it->second.device, time_s);
  if (!it->second.is_output) return dev.internal_temp_c(time_s, case_c);
  const auto g = gravity_at_angle(physics_.table_angle_deg ? physics_.table_angle_deg(time_s) : 0.0);
  return dev.output_volts(time_s, case_c, g.a_i_g, g.a_p_g, g.a_o_g);
}

void SimAccelerometerBank::start_run(int run_number) {
  std::lock_guard lock(mutex_);
  for (auto& d : devices_) d.start_run(run_number);
}

ScanConfig SimAccelerometerBank::scan_config(double nplc) const {
  ScanConfig c;
  c.nplc = nplc;
  for (const auto& [channel, wire] : wiring_) {
    (wire.is_output ? c.volts_channels : c.temp_channels).push_back(channel);
  }
  c.temp_channels.insert(c.temp_channels.end(), fixture_channels_.begin(), fixture_channels_.end());
  return c;
}

AccelTruth SimAccelerometerBank::truth(std::size_t index) const {
  std::lock_guard lock(mutex_);
  return devices_.at(index).truth();
}

}  // namespace ats::station
