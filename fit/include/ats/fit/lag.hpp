// lag.hpp — first-order thermal lag of the sensing element behind the case.
//
//   dT/dt = (T_case − T)/τ,  T_case linear between samples (first-order hold).
// Exact step from t_{i−1} to t_i (h = t_i − t_{i−1}, α = e^{−h/τ}, c = T_case):
//   T_i = c_i + (T_{i−1} − c_{i−1})·α − (c_i − c_{i−1})·(τ/h)·(1 − α)
// Start of every series: T_0 = c_0 (element in equilibrium with the case).
// τ ≤ 0 means no lag (T = T_case). Steps with h ≤ 0 keep α = 0 (T = c_i).
#pragma once

#include <vector>

namespace ats::fit {

struct LaggedTemperature {
  std::vector<double> temp_c;         ///< T_i, °C
  std::vector<double> dtemp_dtau_c_per_s;  ///< ∂T_i/∂τ, °C/s (same recursion, differentiated)
};

/// Lag one series (time_s ascending). Sizes must match (programmer error otherwise: throws
/// std::invalid_argument).
LaggedTemperature lag_temperature(const std::vector<double>& time_s,
                                  const std::vector<double>& case_temp_c, double tau_s);

}  // namespace ats::fit
