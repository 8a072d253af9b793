// temp_noise.hpp — internal: the coefficient covariance, with the noise of the temperature
// readings propagated into it (errors in variables, to first order).
//
// The temperature the model uses is read with white noise ε, σ_T °C rms per reading (the
// device sensor, or the case / fixture probe). The model temperature is linear in the
// readings — lag.hpp: T_i = α_i·T_{i−1} + a_i·c_i + e_i·c_{i−1}; W = I without a lag — so
// δT = W·ε, and the residuals move by δr_i = −g_i·δT_i with g_i = ∂f_i/∂T_i. The lag turns
// white reading noise into a slow error the residual scatter does not show. With J the
// Jacobian of the free coefficients at the solution (rows scaled by the robust sensitivity
// w_i = ρ′ + 2ρ″·r_i² when a loss is used, else 1), A⁻¹ = (J'J)⁻¹ from Ceres and G = diag(g):
//
//   Cov(θ̂) = σ̂²·A⁻¹ + σ_T²·A⁻¹·(U'U)·A⁻¹,          U = W'·G·J      (sandwich, known V)
//   σ̂²     = (SSR − σ_T²·(tr(G·W·W'·G) − tr(A⁻¹·U'U))) / (N − p)   (E[SSR] with both noises)
//
// σ̂² is the output noise alone; with σ_T = 0 both reduce to SSR/(N − p)·A⁻¹ (the former σ).
// Readings: rows of one run with the same time and the same temperature value are one
// reading (the engine reads the fixture probe once for all positions of one sample); any
// other row is a reading of its own. Rate and branch are taken as exact.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "param_layout.hpp"
#include "prepared.hpp"
#include "solve.hpp"

namespace ats::fit::detail {

/// U'U (over free_ids, for σ_T = 1 °C) and tr(G·W·W'·G), at theta and p's model temperature.
/// row_weight: empty (all 1) or one w_i per sample.
struct TempNoiseTerms {
  Eigen::MatrixXd utu;
  double trace_gwwg = 0.0;
};
TempNoiseTerms temperature_noise_terms(const Prepared& p, const ParamVector& theta, const std::vector<int>& free_ids,
                                       const std::vector<double>& row_weight);

struct CoefficientCovariance {
  bool ok = false;           ///< false when the solve had no covariance
  Eigen::MatrixXd c;         ///< Cov(θ̂) over SolveOutcome::free_ids, internal units²
  double output_sigma = 0.0; ///< σ̂, internal output units (≈ g, input-referred)
  double temp_noise_c = 0.0; ///< σ_T propagated, °C (0: none)
};

/// Cov(θ̂) at the final solve (see the file comment). temp_noise_c = 0 gives SSR/(N−p)·A⁻¹.
CoefficientCovariance coefficient_covariance(const Prepared& p, const SolveOutcome& so, double temp_noise_c);

}  // namespace ats::fit::detail
