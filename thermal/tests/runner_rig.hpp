// runner_rig.hpp — what the ProfileRunner tests share (thermal/tests and
// tests/thermal_over_modbus_test.cpp): the rig's chamber physics, the log of a
// runner's events, and a chamber that passes every call to another one, for the
// test chambers that make some calls fail.
#pragma once

#include "ats/thermal/chamber.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/thermal_event.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace ats::thermal::testing {

inline const std::string kRigChamberToml = std::string(ATS_SOURCE_DIR) + "/fixtures/rig/chamber.toml";

/// The virtual rig's chamber physics; throws when the fixture does not load (no test can run then).
inline ChamberParams rig_params() {
  auto p = load_chamber_params(kRigChamberToml);
  if (!p) throw std::runtime_error(p.error().message);
  return p.value();
}

/// Every event a runner reported, in order.
struct EventLog {
  std::vector<ThermalEvent> events;
  EventFn recorder() {
    return [this](const ThermalEvent& e) { events.push_back(e); };
  }
  int count(const std::string& kind) const {
    return static_cast<int>(std::count_if(events.begin(), events.end(), [&](const auto& e) { return e.kind == kind; }));
  }
  /// The first event of `kind`, nullptr when there is none.
  const ThermalEvent* first(const std::string& kind) const {
    for (const auto& e : events)
      if (e.kind == kind) return &e;
    return nullptr;
  }
};

/// Passes read, setpoint and ramp-rate writes, start, stop and endpoint to `inner`
/// (the rest is Chamber's default); a test chamber derives from it and overrides
/// the calls it makes fail.
class ForwardingChamber : public Chamber {
 public:
  explicit ForwardingChamber(Chamber& inner) : inner_(inner) {}
  Result<ChamberReading> read() override { return inner_.read(); }
  Status write_setpoint_c(double sp) override { return inner_.write_setpoint_c(sp); }
  bool has_ramp_rate() const override { return inner_.has_ramp_rate(); }
  Status write_ramp_rate_c_per_min(double r) override { return inner_.write_ramp_rate_c_per_min(r); }
  Status start() override { return inner_.start(); }
  Status stop() override { return inner_.stop(); }
  std::string endpoint() const override { return inner_.endpoint(); }

 protected:
  Chamber& inner_;
};

}  // namespace ats::thermal::testing
