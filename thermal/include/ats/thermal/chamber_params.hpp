// chamber_params.hpp — physical parameters of the simulated chamber, from TOML.
//
// All values are *illustrative* (DOMAIN.md): orders of magnitude for a small
// test chamber with an aluminium fixture, not vendor data. The default file is
// fixtures/rig/chamber.toml; every field is documented there and below.
#pragma once

#include "ats/thermal/error.hpp"

#include <cstdint>
#include <string>

namespace ats::thermal {

struct ChamberParams {
  // [simulation]
  double step_s = 0.5;               ///< fixed integration step, s
  std::uint64_t seed = 1;            ///< sensor noise and device-spread seed
  double ambient_temp_c = 22.0;      ///< laboratory air outside the chamber, °C
  double initial_temp_c = 20.0;      ///< every mass starts here, °C
  // [air]  (air + inner lining lumped)
  double air_capacity_j_per_k = 20000.0;
  double air_ambient_conductance_w_per_k = 10.0;  ///< through the walls
  double heater_max_w = 3000.0;
  double cooler_max_w = 3000.0;
  double air_sensor_noise_c = 0.05;  ///< rms, per integration step
  // [controller]  the chamber's own PID on air temperature
  double pid_kp_w_per_k = 400.0;
  double pid_ti_s = 120.0;           ///< integral time, s (0 = no integral)
  double pid_td_s = 0.0;             ///< derivative time on the measurement, s
  double ramp_rate_c_per_min = 0.0;  ///< controller-side SP ramp at start (0 = off)
  // [fixture]
  double fixture_capacity_j_per_k = 30000.0;
  double fixture_air_conductance_w_per_k = 50.0;  ///< τ = C/G = 600 s
  double fixture_sensor_noise_c = 0.02;           ///< product probe rms
  // [devices]
  int device_count = 4;
  double device_capacity_j_per_k = 150.0;
  double device_fixture_conductance_w_per_k = 1.0;  ///< τ = 150 s
  double device_coupling_spread = 0.05;             ///< each device's G × (1 + spread·u), u ∈ [−1, 1] seeded

  double fixture_tau_s() const { return fixture_capacity_j_per_k / fixture_air_conductance_w_per_k; }
  double device_tau_s() const { return device_capacity_j_per_k / device_fixture_conductance_w_per_k; }
};

/// Checks ranges: step_s in (0, 10], capacities and conductances > 0, powers
/// >= 0, noise >= 0, device_count in [1, 64], spread in [0, 0.5), pid_kp > 0,
/// pid_ti_s, pid_td_s, ramp >= 0, temperatures finite. Fatal Error naming
/// the TOML key ("[devices] count: ...") otherwise.
[[nodiscard]] Status validate_chamber_params(const ChamberParams& p);

/// Load a TOML file with the tables [simulation], [air], [controller],
/// [fixture], [devices]; missing keys keep the defaults above, unknown keys
/// are an error (typo protection). Fails fatal with "<path>:<line>:<col>:
/// <what>" on a parse error, "<path>: [table] key: expected ..." on a wrong
/// type or range, "<path>: cannot open" when unreadable.
[[nodiscard]] Result<ChamberParams> load_chamber_params(const std::string& path);

}  // namespace ats::thermal
