// logged_model.hpp — the chamber model behind a simulated controller, logging
// every setpoint that reaches it with the time it arrived. Shared by the
// runner safety tests and the cross-library rig tests (tests/), which check
// the rate limit on what the controller received.
#pragma once

#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/sim_control.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace ats::thermal::testing {

struct LoggedModel final : SimulatedController {
  explicit LoggedModel(const ChamberParams& p) : m(p) {}
  /// When set, writes are logged at this clock's time (the model's own time moves in 0.5 s steps).
  const Clock* clock = nullptr;
  void advance_s(double dt) override { m.advance_s(dt); }
  double sim_time_s() const override { return m.sim_time_s(); }
  double air_temp_c() const override { return m.air_temp_c(); }
  double product_temp_c() const override { return m.product_temp_c(); }
  double device_temp_c(int i) const override { return m.device_temp_c(i); }
  int device_count() const override { return m.device_count(); }
  double setpoint_c() const override { return m.setpoint_c(); }
  double working_setpoint_c() const override { return m.working_setpoint_c(); }
  void set_setpoint_c(double v) override {
    m.set_setpoint_c(v);
    writes.push_back({clock ? clock->now_s() : m.sim_time_s(), v});
  }
  double ramp_rate_c_per_min() const override { return m.ramp_rate_c_per_min(); }
  void set_ramp_rate_c_per_min(double r) override { m.set_ramp_rate_c_per_min(r); }
  bool running() const override { return m.running(); }
  void set_running(bool r) override { m.set_running(r); }
  std::uint32_t alarm_bits() const override { return m.alarm_bits(); }
  void set_alarm_bits(std::uint32_t b) override { m.set_alarm_bits(b); }
  ChamberModel m;
  std::vector<std::pair<double, double>> writes;  ///< (s, °C) in arrival order
};

}  // namespace ats::thermal::testing
