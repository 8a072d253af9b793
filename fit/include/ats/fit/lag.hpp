// lag.hpp — first-order thermal lag of the sensing element behind the case.
//
//   dT/dt = (T_case − T)/τ,  T_case linear between samples (first-order hold).
// Exact step from t_{i−1} to t_i (h = t_i − t_{i−1}, α = e^{−h/τ}, β = (τ/h)(1 − α), c = T_case):
//   T_i = c_i + (T_{i−1} − c_{i−1})·α − (c_i − c_{i−1})·β
//       = α·T_{i−1} + (1 − β)·c_i + (β − α)·c_{i−1}          (LagStep: alpha, a = 1 − β, e = β − α)
// Start of every series: T_0 = c_0 (element in equilibrium with the case).
// τ ≤ 0 means no lag (T = T_case). A step with h ≤ 0 (readings taken at the same time, e.g.
// several positions of one sample) keeps the element where it is: T_i = T_{i−1}.
#pragma once

#include <span>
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

/// The same recursion into caller-owned storage (no allocation): temp_c has time_s.size()
/// elements; dtemp_dtau_c_per_s has that size too, or is empty (derivative not computed).
/// Throws std::invalid_argument on a size mismatch (programmer error).
void lag_temperature(std::span<const double> time_s, std::span<const double> case_temp_c, double tau_s,
                     std::span<double> temp_c, std::span<double> dtemp_dtau_c_per_s);

/// Coefficients of one step written linearly in the readings,
///   T_i = alpha·T_{i−1} + a·c_i + e·c_{i−1}
/// (what a reading error δc propagates through). τ ≤ 0: alpha = 0, a = 1, e = 0 (T = c);
/// h ≤ 0: alpha = 1, a = e = 0 (T held).
struct LagStep {
  double alpha = 0.0, a = 1.0, e = 0.0;
};
LagStep lag_step(double step_s, double tau_s);

}  // namespace ats::fit
