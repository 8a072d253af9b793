// fit_types.hpp — options and result of the temperature-compensation fit.
//
// Model (DOMAIN.md notation; d = T − T_ref):
//
//   output = K1(T)·( K0(T) + a_i + K2·a_i² + δo·a_p − δp·a_o ) + K1_ref·H + noise
//   K0(T)  = Σ_{k=0..n} b_k·d^k                     bias, g          (b_k in g/°C^k)
//   K1(T)  = K1_ref·(1 + Σ_{k=1..m} s_k·d^k)         scale factor, output unit per g
//   H      = h·branch + c·rate                       hysteresis, g (input-referred)
//            branch = +1 heating, −1 cooling, 0 soak (|rate| ≤ rate_deadband_c_per_min)
//            rate   = dT/dt of the temperature source, °C/min (central difference)
//
// T is the device's own sensor when every sample has it; otherwise the case
// temperature passed through a first-order lag dT/dt = (T_case − T)/τ,
// discretised exactly for piecewise-linear T_case between samples (see lag.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace ats::fit {

/// How the polynomial orders n (bias) and m (scale factor) are chosen:
///   bic              — minimum BIC = N·ln(SSR/N) + k·ln N over n ≤ max_bias_order, m ≤ max_sf_order;
///   fixed            — n = bias_order, m = sf_order;
///   cross_validation — leave-one-run-out (needs ≥ 3 runs): for each candidate, fit all runs
///                      but one and predict the held-out run; score = RMS of all held-out
///                      input-referred residuals, µg; choose the candidate with the fewest
///                      parameters whose score is within (1 + cv_tolerance) of the best.
enum class OrderSelection { bic, fixed, cross_validation };
enum class LagMode { auto_fit, off, fixed };
enum class RobustLoss { none, huber, cauchy };

struct FitOptions {
  double t_ref_c = 25.0;         ///< reference temperature of b_k, s_k
  int max_bias_order = 5;        ///< n ≤ this when order_selection = bic (0..5)
  int max_sf_order = 5;          ///< m ≤ this when order_selection = bic (0..5)
  OrderSelection order_selection = OrderSelection::bic;
  int bias_order = 3;            ///< n when order_selection = fixed
  int sf_order = 2;              ///< m when order_selection = fixed
  double cv_tolerance = 0.01;    ///< cross_validation: a candidate within this fraction of the best CV score counts as equal
  LagMode lag = LagMode::auto_fit;  ///< only used when the device sensor was not read
  double tau_s = 0.0;            ///< τ when lag = fixed, s
  double tau_min_s = 1.0;        ///< search range of τ when lag = auto_fit, s
  double tau_max_s = 7200.0;
  bool hysteresis = true;        ///< fit h (branch offset) when both heating and cooling are present
  bool hysteresis_rate_term = false;  ///< also fit c (term in dT/dt); off by default (near-collinear with τ)
  double rate_deadband_c_per_min = 0.05;  ///< |dT/dt| below this counts as soak (branch = 0)
  double rate_window_s = 120.0;  ///< half-width of the central difference giving dT/dt, s
  bool k2_and_misalignment = true;  ///< fit K2, δo, δp when the positions allow (tumble)
  RobustLoss robust_loss = RobustLoss::none;
  double robust_scale_ug = 20.0;      ///< loss scale a (residual, input-referred), µg
  double outlier_weight_below = 0.5;  ///< report samples whose robust weight ρ'(s) is below this
  std::optional<double> nominal_k1_per_g;  ///< K1 used when one orientation only (output unit per g)
  double rank_tolerance = 1e-9;  ///< eigenvalue / largest of the correlation-scaled information matrix
  int min_branch_samples = 10;   ///< heating and cooling samples needed to determine h
  double min_transient_rate_c_per_min = 0.05;  ///< case rate needed somewhere to determine τ
  double temp_bin_width_c = 10.0;  ///< width of residual bins
  /// White noise of each temperature reading the model uses (device sensor, or case /
  /// fixture probe), °C rms, propagated into every σ (errors in variables, through the
  /// lag; docs/fit-json.md "Uncertainties"). 0: the temperatures are taken as exact.
  double temp_noise_c = 0.0;
};

/// `base` with the polynomial orders fixed at n = bias_order, m = sf_order (order_selection =
/// fixed: no BIC or cross-validation choice). The orders are checked by fit_thermal_model.
inline FitOptions with_fixed_orders(FitOptions base, int bias_order, int sf_order) {
  base.order_selection = OrderSelection::fixed;
  base.bias_order = bias_order;
  base.sf_order = sf_order;
  return base;
}

enum class TermStatus {
  estimated,     ///< value and σ are meaningful
  undetermined,  ///< the data cannot determine it: no value, see reason
  not_modelled,  ///< switched off or not applicable (e.g. τ when the device sensor was read)
};

/// One model coefficient. value/sigma are set only when status == estimated.
struct Coefficient {
  std::string name;  ///< "b0", "s2", "K1_ref", "tau", "h", ...
  std::string unit;  ///< "g", "g/degC^2", "mA/g", "1/degC", "s", ...
  TermStatus status = TermStatus::not_modelled;
  std::optional<double> value;
  std::optional<double> sigma;  ///< 1σ from Ceres covariance × residual variance
  std::string reason;           ///< why undetermined / not modelled
};

struct OrderCandidate {
  int bias_order = 0;
  int sf_order = 0;
  int n_params = 0;
  double bic = 0.0;
  std::optional<double> cv_rms_ug;  ///< leave-one-run-out score, µg (cross_validation only; unset when a fold failed)
};

struct ResidualBin {
  double temp_lo_c = 0.0, temp_hi_c = 0.0;
  int n = 0;
  double rms_ug = 0.0, max_abs_ug = 0.0;
};

struct Outlier {
  std::size_t sample_index = 0;  ///< index in FitDataset::samples
  int run_index = 0;
  double time_s = 0.0;
  double residual_ug = 0.0;  ///< input-referred residual
  double weight = 1.0;       ///< robust weight ρ'(s), 1 = full weight
};

struct FitResult {
  std::string device_serial;
  std::string output_unit;
  double t_ref_c = 25.0;
  double temp_min_c = 0.0, temp_max_c = 0.0;  ///< calibrated range (model temperature)
  std::string temperature_source;  ///< "device_sensor", "case_lagged", "case"
  int n_samples = 0, n_runs = 0, n_free_params = 0;

  std::vector<Coefficient> bias;  ///< b_0..b_n, g/°C^k
  Coefficient k1_ref;             ///< output unit per g
  std::vector<Coefficient> sf;    ///< s_1..s_m, 1/°C^k
  Coefficient k2, delta_o, delta_p;  ///< g/g², rad, rad
  Coefficient tau_s;                 ///< lag τ, s
  Coefficient hysteresis_g;          ///< h, g
  Coefficient rate_coeff_g_per_c_per_min;  ///< c, g per °C/min
  bool scale_factor_determined = false;
  std::optional<double> nominal_k1_used;  ///< set when SF was not determined

  std::string order_method;  ///< "bic", "fixed" or "cv"
  int bias_order = 0, sf_order = 0;
  std::optional<double> order_score;  ///< BIC of the chosen orders (bic), or their CV score in µg (cv)
  std::vector<OrderCandidate> order_candidates;

  double residual_sigma_ug = 0.0;  ///< sqrt(SSR/dof), input-referred
  /// How the σ were computed: "residual_variance" (SSR/dof·(J'J)⁻¹) or
  /// "errors_in_variables" (temp_noise_c propagated, docs/fit-json.md "Uncertainties").
  std::string uncertainty_method = "residual_variance";
  double temp_noise_c = 0.0;         ///< temperature-reading noise propagated, °C rms
  std::optional<double> output_noise_ug;  ///< σ̂ of the output noise alone, input-referred, µg
  double residual_rms_ug = 0.0;    ///< compensation residual over all samples
  double residual_max_ug = 0.0;
  std::vector<ResidualBin> residual_bins;

  std::string robust_loss = "none";
  double robust_scale_ug = 0.0;
  std::vector<Outlier> outliers;

  int solver_iterations = 0;
  bool converged = false;
  std::string solver_message;

  /// All coefficients the data could not determine (also flagged in place).
  std::vector<const Coefficient*> undetermined() const;
};

}  // namespace ats::fit
