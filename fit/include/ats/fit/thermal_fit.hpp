// thermal_fit.hpp — fit the temperature model of one device and apply it.
//
// Model: see fit_types.hpp. Estimation is by Ceres Solver:
//  * least squares with τ known (device sensor, lag off/fixed, or the τ scan):
//    one "compressed" residual block r = R·c(θ) − z, where Φ'Φ = R'R and
//    R'z = Φ'y for the linear expansion of the model; exact same minimiser and
//    J'J as the per-sample problem, O(N·p²) once, then O(p³) per iteration;
//  * τ free or a robust loss: one residual block per sample (SampleResidual).
// Orders are chosen by BIC = N·ln(SSR/N) + k·ln N over n ≤ max_bias_order,
// m ≤ max_sf_order (or fixed). Terms the data cannot determine (data checks, then
// eigenvalues of the correlation-scaled information matrix J'J below
// rank_tolerance) are held at zero / nominal and reported undetermined with a reason.
// σ of every estimated coefficient: ceres::Covariance × SSR/dof.
#pragma once

#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/fit/error.hpp"

namespace ats::fit {

/// Fit the model to all runs of one device (pooled).
/// Fails (FitError) when: fewer than 8 samples; a non-finite value (names sample index
/// and field); one orientation and no options.nominal_k1_per_g; fixed orders outside 0..5;
/// lag = fixed with tau_s < 0; Ceres fails.
[[nodiscard]] Result<FitResult> fit_thermal_model(const FitDataset& data, const FitOptions& options = {});

struct ModelAtTemperature {
  double k0_g = 0.0;         ///< K0(T), g
  double k1_per_g = 0.0;     ///< K1(T), output unit per g
  double temp_used_c = 0.0;  ///< T after clipping to [temp_min_c, temp_max_c]
  bool clipped = false;      ///< T was outside the calibrated range
};

/// K0(T), K1(T) of a fit at model temperature temp_c (clipped to the calibrated range).
/// Undetermined coefficients count as 0; K1_ref is nominal_k1_used when SF was not determined.
ModelAtTemperature evaluate_model(const FitResult& fit, double temp_c);

struct Compensated {
  double accel_g = 0.0;  ///< a_i ≈ output / K1(T) − K0(T), g (ignores K2, δ, hysteresis)
  bool clipped = false;  ///< temp_c outside the calibrated range (clipped value used)
};

/// Firmware form of the compensation (DOMAIN.md): a_i ≈ output / K1(T) − K0(T).
Compensated compensate(const FitResult& fit, double output, double temp_c);

/// Bias and scale factor at T_ref of one run.
struct RunParameters {
  int run_index = 0;
  double start_time_s = 0.0;
  Coefficient bias_g;    ///< b0 of that run
  Coefficient k1_ref;    ///< K1_ref of that run
};

/// Fit each run separately with the given (fixed) orders and report b0, K1_ref with σ.
/// Runs whose fit fails are returned with both coefficients undetermined (reason = error).
std::vector<RunParameters> per_run_parameters(const FitDataset& data, const FitOptions& options,
                                              int bias_order, int sf_order);

}  // namespace ats::fit
