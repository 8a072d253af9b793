// chamber_model_adapter.hpp — an in-process Chamber over a SimulatedController,
// with fault injection, for tests and benches of the control side without a
// Modbus link (the station's rig serves the same model over real Modbus).
//
// Faults (all retryable, like a real link): each call fails with probability
// drop_probability (seeded), and every call fails while the simulated time
// lies inside one of the outage windows [from_s, to_s).
#pragma once

#include "ats/thermal/chamber.hpp"
#include "ats/thermal/simulated_controller.hpp"

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace ats::thermal {

struct ChamberFaults {
  double drop_probability = 0.0;  ///< per call, 0..1
  std::uint64_t seed = 7;
  struct Window {
    double from_s = 0.0;  ///< simulated time, s
    double to_s = 0.0;
  };
  std::vector<Window> outages;
};

class InProcessChamber final : public Chamber {
 public:
  /// `sim` must outlive this object.
  explicit InProcessChamber(SimulatedController& sim, ChamberFaults faults = {});

  [[nodiscard]] Result<ChamberReading> read() override;
  [[nodiscard]] Status write_setpoint_c(double setpoint_c) override;
  bool has_ramp_rate() const override { return true; }
  [[nodiscard]] Status write_ramp_rate_c_per_min(double rate_c_per_min) override;
  [[nodiscard]] Status start() override;
  [[nodiscard]] Status stop() override;
  std::string endpoint() const override { return "inproc://chamber-model"; }

  std::uint64_t calls() const { return calls_; }
  std::uint64_t failed_calls() const { return failed_; }
  /// Every setpoint that reached the simulator (for limit checks in tests).
  const std::vector<double>& written_setpoints_c() const { return written_; }

 private:
  std::optional<Error> fault(const char* what);

  SimulatedController& sim_;
  ChamberFaults faults_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::uint64_t calls_ = 0;
  std::uint64_t failed_ = 0;
  std::vector<double> written_;
};

}  // namespace ats::thermal
