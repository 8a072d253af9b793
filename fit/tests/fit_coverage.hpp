// fit_coverage.hpp — Monte-Carlo coverage of the fit's 95 % intervals in issue #15's scenario:
// no device sensor, the element lagging the case by τ = 600 s, 0.01 °C white noise on every case
// reading, 5 µg output noise, bias order 2 + scale-factor order 2, σ with the temperature noise
// propagated (FitOptions::temp_noise_c = the true reading noise). Shared by the short tests
// (fit_montecarlo_test.cpp) and the 5000-seed bench (fit/bench/coverage_bench.cpp).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit::test {

struct CoverageScenario {
  double case_noise_c = 0.01;    ///< white noise of each case reading, °C rms
  double temp_noise_c = 0.01;    ///< what the fit is told (FitOptions::temp_noise_c)
  double interval_s = 60.0;      ///< sample interval (311 samples per dataset)
};

struct CoefficientCoverage {
  std::string name;
  int covered = 0, total = 0;
  double sum_z2 = 0.0;    ///< Σ ((value − truth)/σ)²
  std::vector<double> z;  ///< (value − truth)/σ of every seed, in seed order
  double coverage() const { return total > 0 ? static_cast<double>(covered) / total : NAN; }
  double z_std() const { return total > 0 ? std::sqrt(sum_z2 / total) : NAN; }
};

inline constexpr double kZ95 = 1.959964;  ///< two-sided 95 % normal quantile

/// Fits `seeds` datasets (seeds first_seed, first_seed + 1, …) and counts per coefficient how
/// often |value − truth| ≤ 1.959964·σ. Throws std::runtime_error when a fit fails (the scenario
/// is well posed: a failure is a bug the caller reports).
inline std::vector<CoefficientCoverage> lag_noise_coverage(int seeds, unsigned first_seed,
                                                           const CoverageScenario& sc = {}) {
  Truth tr;
  tr.b = {1.0e-3, 20e-6, 0.08e-6};
  tr.s = {150e-6, 0.4e-6};
  tr.tau_s = 600.0;
  Profile p;
  p.device_sensor = false;
  p.case_noise_c = sc.case_noise_c;
  p.interval_s = sc.interval_s;
  FitOptions o;
  o.order_selection = OrderSelection::fixed;
  o.bias_order = 2;
  o.sf_order = 2;
  o.hysteresis = false;
  o.temp_noise_c = sc.temp_noise_c;
  std::vector<CoefficientCoverage> out;
  for (int k = 0; k < seeds; ++k) {
    const auto r = fit_thermal_model(simulate(tr, p, first_seed + static_cast<unsigned>(k)), o);
    if (!r) throw std::runtime_error("coverage fit, seed " + std::to_string(first_seed + k) + ": " + r.error().message);
    const FitResult& f = r.value();
    const std::vector<std::pair<const Coefficient*, double>> checks = {
        {&f.bias[0], tr.b[0]}, {&f.bias[1], tr.b[1]}, {&f.bias[2], tr.b[2]}, {&f.k1_ref, tr.k1_ref},
        {&f.sf[0], tr.s[0]},   {&f.sf[1], tr.s[1]},   {&f.tau_s, tr.tau_s}};
    if (out.empty())
      for (const auto& check : checks) {
        CoefficientCoverage cc;
        cc.name = check.first->name;
        out.push_back(std::move(cc));
      }
    for (std::size_t j = 0; j < checks.size(); ++j) {
      const auto& [c, truth] = checks[j];
      if (!c->value || !c->sigma) throw std::runtime_error("coverage fit: " + c->name + " not estimated: " + c->reason);
      const double z = (*c->value - truth) / *c->sigma;
      out[j].covered += std::abs(z) <= kZ95;
      out[j].sum_z2 += z * z;
      out[j].z.push_back(z);
      ++out[j].total;
    }
  }
  return out;
}

}  // namespace ats::fit::test
