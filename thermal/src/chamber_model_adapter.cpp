#include "ats/thermal/chamber_model_adapter.hpp"

#include <cmath>

namespace ats::thermal {

InProcessChamber::InProcessChamber(SimulatedController& sim, ChamberFaults faults)
    : sim_(sim), faults_(std::move(faults)), rng_(faults_.seed) {}

std::optional<Error> InProcessChamber::fault(const char* what) {
  ++calls_;
  const double t_s = sim_.sim_time_s();
  for (const auto& w : faults_.outages) {
    if (t_s >= w.from_s && t_s < w.to_s) {
      ++failed_;
      return Error{OutcomeKind::retryable, std::string(what) + ": no reply (link down) from " + endpoint()};
    }
  }
  if (faults_.drop_probability > 0.0 && uniform_(rng_) < faults_.drop_probability) {
    ++failed_;
    return Error{OutcomeKind::retryable, std::string(what) + ": reply dropped from " + endpoint()};
  }
  return std::nullopt;
}

Result<ChamberReading> InProcessChamber::read() {
  if (auto e = fault("read")) return std::unexpected(*e);
  ChamberReading r;
  r.air_temp_c = sim_.air_temp_c();
  r.setpoint_c = sim_.setpoint_c();
  r.running = sim_.running();
  r.mode = r.running ? "run" : "stop";
  r.alarm_bits = sim_.alarm_bits();
  r.product_temp_c = sim_.product_temp_c();
  r.has_product_temp = true;
  return r;
}

Status InProcessChamber::write_setpoint_c(double setpoint_c) {
  if (!std::isfinite(setpoint_c)) return fatal("write_setpoint_c: value not representable");
  if (auto e = fault("write_setpoint_c")) return std::unexpected(*e);
  sim_.set_setpoint_c(setpoint_c);
  written_.push_back(setpoint_c);
  return {};
}

Status InProcessChamber::write_ramp_rate_c_per_min(double rate_c_per_min) {
  if (auto e = fault("write_ramp_rate")) return std::unexpected(*e);
  sim_.set_ramp_rate_c_per_min(rate_c_per_min);
  return {};
}

Status InProcessChamber::start() {
  if (auto e = fault("start")) return std::unexpected(*e);
  sim_.set_running(true);
  return {};
}

Status InProcessChamber::stop() {
  if (auto e = fault("stop")) return std::unexpected(*e);
  sim_.set_running(false);
  return {};
}

}  // namespace ats::thermal
