#include "ats/fit/lag.hpp"

#include <cmath>
#include <stdexcept>

namespace ats::fit {

LaggedTemperature lag_temperature(const std::vector<double>& time_s,
                                  const std::vector<double>& case_temp_c, double tau_s) {
  if (time_s.size() != case_temp_c.size())
    throw std::invalid_argument("lag_temperature: time_s and case_temp_c sizes differ");
  LaggedTemperature out;
  const std::size_t n = time_s.size();
  out.temp_c.resize(n);
  out.dtemp_dtau_c_per_s.assign(n, 0.0);
  if (n == 0) return out;
  out.temp_c[0] = case_temp_c[0];
  if (tau_s <= 0.0) {
    out.temp_c = case_temp_c;
    return out;
  }
  // T_i = c_i + (T_{i-1} − c_{i-1})·α − Δc·(τ/h)·(1 − α), α = e^{−h/τ}
  // ∂T_i/∂τ = ∂T_{i-1}/∂τ·α + (T_{i-1} − c_{i-1})·∂α/∂τ − Δc·((1 − α)/h − α/τ)
  // with ∂α/∂τ = α·h/τ².
  for (std::size_t i = 1; i < n; ++i) {
    const double h = time_s[i] - time_s[i - 1];
    const double c0 = case_temp_c[i - 1], c1 = case_temp_c[i];
    if (!(h > 0.0)) {
      out.temp_c[i] = c1;
      out.dtemp_dtau_c_per_s[i] = 0.0;
      continue;
    }
    const double alpha = std::exp(-h / tau_s);
    const double e0 = out.temp_c[i - 1] - c0;
    const double dc = c1 - c0;
    // (τ/h)(1 − α) computed stably for small h/τ via expm1.
    const double one_minus_alpha = -std::expm1(-h / tau_s);
    out.temp_c[i] = c1 + e0 * alpha - dc * (tau_s / h) * one_minus_alpha;
    const double dalpha = alpha * h / (tau_s * tau_s);
    out.dtemp_dtau_c_per_s[i] = out.dtemp_dtau_c_per_s[i - 1] * alpha + e0 * dalpha -
                                dc * (one_minus_alpha / h - alpha / tau_s);
  }
  return out;
}

}  // namespace ats::fit
