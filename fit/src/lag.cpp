#include "ats/fit/lag.hpp"

#include <cmath>
#include <stdexcept>

namespace ats::fit {

LagStep lag_step(double step_s, double tau_s) {
  if (!(tau_s > 0.0)) return {0.0, 1.0, 0.0};
  if (!(step_s > 0.0)) return {1.0, 0.0, 0.0};
  const double one_minus_alpha = -std::expm1(-step_s / tau_s);
  const double alpha = 1.0 - one_minus_alpha;
  const double beta = tau_s / step_s * one_minus_alpha;
  return {alpha, 1.0 - beta, beta - alpha};
}

void lag_temperature(std::span<const double> time_s, std::span<const double> case_temp_c, double tau_s,
                     std::span<double> temp_c, std::span<double> dtemp) {
  const std::size_t n = time_s.size();
  if (case_temp_c.size() != n || temp_c.size() != n || (!dtemp.empty() && dtemp.size() != n))
    throw std::invalid_argument("lag_temperature: time_s, case_temp_c and output sizes differ");
  if (n == 0) return;
  const bool deriv = !dtemp.empty();
  if (!(tau_s > 0.0)) {
    for (std::size_t i = 0; i < n; ++i) temp_c[i] = case_temp_c[i];
    if (deriv)
      for (std::size_t i = 0; i < n; ++i) dtemp[i] = 0.0;
    return;
  }
  temp_c[0] = case_temp_c[0];
  if (deriv) dtemp[0] = 0.0;
  // T_i = c_i + (T_{i-1} − c_{i-1})·α − Δc·β,  α = e^{−h/τ},  β = (τ/h)(1 − α)
  // ∂T_i/∂τ = ∂T_{i-1}/∂τ·α + (T_{i-1} − c_{i-1})·∂α/∂τ − Δc·∂β/∂τ,
  // ∂α/∂τ = α·h/τ²,  ∂β/∂τ = (1 − α)/h − α/τ.  One expm1 per step gives both α and 1 − α.
  for (std::size_t i = 1; i < n; ++i) {
    const double h = time_s[i] - time_s[i - 1];
    if (!(h > 0.0)) {  // same instant: the element has not moved
      temp_c[i] = temp_c[i - 1];
      if (deriv) dtemp[i] = dtemp[i - 1];
      continue;
    }
    const double c0 = case_temp_c[i - 1], c1 = case_temp_c[i];
    const double one_minus_alpha = -std::expm1(-h / tau_s);
    const double alpha = 1.0 - one_minus_alpha;
    const double e0 = temp_c[i - 1] - c0;
    const double dc = c1 - c0;
    temp_c[i] = c1 + e0 * alpha - dc * (tau_s / h) * one_minus_alpha;
    if (deriv) {
      const double dalpha = alpha * h / (tau_s * tau_s);
      dtemp[i] = dtemp[i - 1] * alpha + e0 * dalpha - dc * (one_minus_alpha / h - alpha / tau_s);
    }
  }
}

LaggedTemperature lag_temperature(const std::vector<double>& time_s,
                                  const std::vector<double>& case_temp_c, double tau_s) {
  if (time_s.size() != case_temp_c.size())
    throw std::invalid_argument("lag_temperature: time_s and case_temp_c sizes differ");
  LaggedTemperature out;
  out.temp_c.resize(time_s.size());
  out.dtemp_dtau_c_per_s.resize(time_s.size());
  lag_temperature(std::span<const double>(time_s), std::span<const double>(case_temp_c), tau_s,
                  std::span<double>(out.temp_c), std::span<double>(out.dtemp_dtau_c_per_s));
  return out;
}

}  // namespace ats::fit
