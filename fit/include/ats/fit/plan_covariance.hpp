// plan_covariance.hpp — covariance analysis of a test plan before it runs (DOMAIN.md
// "Planning by covariance analysis"): how well the fit will estimate each coefficient
// from the samples a plan will produce, which terms it cannot determine, and how large
// the compensation error left in the firmware will be.
//
// Model and parametrisation: exactly those of fit_thermal_model (fit_types.hpp), in the
// fit's internal scaling (u = (T − T_ref)/T_scale, y = output / K1_nominal):
//
//   y_i = K1·S(u_i)·(B(u_i) + a_i + K2·a_i² + δo·a_p − δp·a_o) + K1·(h·branch_i + c·rate_i) + e_i
//
// with T_i the device sensor when every sample has one, else the case temperature lagged
// by τ (lag.hpp). branch_i and rate_i are derived from the samples exactly as the fit
// derives them (central difference over FitOptions::rate_window_s, deadband), so the
// plan check and the fit see the same design.
//
// Jacobian J (N × p) of the model at the nominal coefficients θ0, columns = the free
// coefficients. The fit is unweighted least squares, so the predicted covariance is the
// sandwich (equal to (JᵀWJ)⁻¹ when every sample has the same noise variance):
//
//   A = JᵀJ,   C = A⁻¹ (Jᵀ V J) A⁻¹,   V = diag(v_i),
//   v_i = (S(u_i)·σ_out)² + (∂y_i/∂T)²·σ_T²     (σ_T only when the device sensor is read)
//
// Undetermined terms: first the fit's data checks (orientations, heating+cooling,
// transient, temperature span — the same reasons, the same text), then the fit's rank
// analysis of A (fit/src/observability.cpp, FitOptions::rank_tolerance). The plan check
// and the fit therefore name the same terms with the same reasons.
//
// Compensation residual the firmware will see (firmware form a ≈ y/K1(T) − K0(T)):
//   δa(T, a) = −δK0(T) − a·δK1(T)/K1(T),   σ²(T, a) = g(T,a)ᵀ C g(T,a)
// on a grid of T over the calibrated range, at a = +1 g and −1 g (a = 0 only when the
// scale factor is not determined); max and RMS over the grid, µg.
#pragma once

#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/fit/error.hpp"

namespace ats::fit {

/// Where the Jacobian is evaluated: the device model's nominal coefficients, about t_ref_c
/// (re-expanded to FitOptions::t_ref_c by predict_plan_covariance).
struct NominalCoefficients {
  double t_ref_c = 25.0;               ///< reference temperature of bias_g / sf_per_c, °C
  std::vector<double> bias_g{0.0};     ///< b_0..b_n, g/°C^k
  double k1_ref_per_g = 1.3;           ///< K1_ref, output unit per g (> 0)
  std::vector<double> sf_per_c;        ///< s_1..s_m, 1/°C^k
  double k2_g_per_g2 = 0.0;
  double delta_o_rad = 0.0, delta_p_rad = 0.0;
  double tau_s = 0.0;                  ///< lag of the model temperature behind case_temp_c, s
  double hysteresis_g = 0.0;           ///< h, g
  double rate_coeff_g_per_c_per_min = 0.0;  ///< c, g per °C/min
};

/// Noise of one reading.
struct PlanNoise {
  double output_noise_ug = 5.0;  ///< white output noise, input-referred (σ_output / K1), µg rms (> 0)
  double temp_noise_c = 0.0;     ///< device-sensor noise, °C rms (≥ 0; ignored without device sensor)
};

struct PlanCovarianceOptions {
  double correlation_threshold = 0.95;  ///< list pairs with |ρ| above this
  int residual_grid_points = 51;        ///< temperatures at which σ of the compensation error is evaluated
  std::string output_unit = "mA";       ///< unit of K1_ref is output_unit/g
};

/// One coefficient of the fit model as the plan will determine it.
struct PredictedTerm {
  std::string name;     ///< the fit's name: "b0", "K1_ref", "s1", "K2", "delta_o", "delta_p", "h", "c", "tau"
  std::string unit;     ///< the fit's unit: "g", "g/degC", "mA/g", "1/degC^2", "s", ...
  TermStatus status = TermStatus::not_modelled;
  double nominal = 0.0;            ///< value at which J was evaluated (physical unit)
  std::optional<double> sigma;     ///< predicted 1σ (physical unit), estimated terms only
  std::string reason;              ///< why undetermined / not modelled (the fit's wording)
  std::string error_unit;          ///< "ug" (bias-like terms) or "ppm" (scale-factor terms)
  std::optional<double> error_at_min, error_at_max;  ///< effect of 1σ at temp_min_c / temp_max_c
};

struct CorrelatedPair {
  std::string a, b;
  double correlation = 0.0;  ///< ρ_ab of the predicted covariance
};

struct PlanCovariance {
  int n_samples = 0;
  std::string temperature_source;   ///< "device_sensor" or "case_lagged" / "case" (as the fit names it)
  double t_ref_c = 25.0;
  double temp_min_c = 0.0, temp_max_c = 0.0;  ///< model-temperature range the plan visits
  int bias_order = 0, sf_order = 0;           ///< orders analysed (fixed, or the BIC maxima)
  std::vector<PredictedTerm> terms;           ///< b_0..b_n, K1_ref, s_1..s_m, K2, δo, δp, h, c, τ
  std::vector<CorrelatedPair> correlated;     ///< |ρ| > threshold, largest first
  double condition_number = 0.0;   ///< λmax/λmin of the correlation-scaled information matrix
  std::vector<std::string> free_names;  ///< order of `covariance`
  Eigen::MatrixXd covariance;      ///< predicted covariance of the estimated terms, physical units

  bool compensation_determined = false;  ///< every b_k (k ≤ n), K1_ref, s_k (k ≤ m) estimated
  std::string compensation_note;         ///< what is missing when not
  std::vector<double> residual_temp_c;   ///< grid over [temp_min_c, temp_max_c]
  std::vector<double> residual_sigma_ug; ///< max over a = ±1 g of σ(T, a) at each grid point, µg
  double residual_max_ug = 0.0;          ///< max over grid and a, µg
  double residual_rms_ug = 0.0;          ///< RMS over grid and a, µg

  const PredictedTerm* find(const std::string& name) const;
};

/// Predict the covariance of the fit of `samples` (their `output` is ignored: the nominal
/// model gives it) with `options` — the same FitOptions the fit will use. With
/// OrderSelection::bic the maxima (max_bias_order, max_sf_order) are analysed: the σ of
/// lower orders BIC may choose are smaller. When the scale factor cannot be determined
/// (one orientation) nominal.k1_ref_per_g stands in for FitOptions::nominal_k1_per_g.
/// Fails (FitError) on: fewer than 8 samples, a non-finite value, orders outside 0..5,
/// nominal K1 ≤ 0, output noise ≤ 0 or temperature noise < 0.
[[nodiscard]] Result<PlanCovariance> predict_plan_covariance(const std::vector<FitSample>& samples,
                                                             const NominalCoefficients& nominal, const PlanNoise& noise,
                                                             const FitOptions& options,
                                                             const PlanCovarianceOptions& covariance_options = {});

/// Re-expand K0, K1 about another reference temperature (Taylor shift, exact for the
/// polynomials): K0(T), K1(T) unchanged for every T, K1_ref becomes K1(to_t_ref_c).
NominalCoefficients shift_reference(const NominalCoefficients& nominal, double to_t_ref_c);

}  // namespace ats::fit
