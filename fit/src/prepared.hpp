// prepared.hpp — internal: samples sorted and checked, features derived, the linear
// compression of the least-squares problem. Eigen only (no Ceres here).
#pragma once

#include <Eigen/Dense>

#include <string>
#include <utility>
#include <vector>

#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/fit/error.hpp"
#include "param_layout.hpp"

namespace ats::fit::detail {

struct Prepared {
  std::vector<std::size_t> src_index;  ///< index into FitDataset::samples
  std::vector<double> time_s, y, ai, ap, ao;
  std::vector<double> case_c;      ///< case / fixture temperature as read
  std::vector<double> temp_c;      ///< model temperature T: device sensor as read, or case_c lagged by tau_s
  std::vector<double> dtemp_dtau;  ///< ∂T/∂τ at tau_s, °C/s (0 for the device sensor)
  std::vector<double> branch, rate_c_per_min;  ///< from T (set_rate_and_branch)
  std::vector<std::size_t> win_lo, win_hi;     ///< rate window of sample i: [win_lo, win_hi] in its run
  std::vector<int> run;
  std::vector<std::pair<std::size_t, std::size_t>> runs;  ///< [begin, end) per run
  bool device_sensor = false;  ///< temp_c is the device sensor (never lagged)
  double tau_s = 0.0;          ///< lag of temp_c behind case_c, s (0: none)
  double t_ref_c = 25.0, t_scale_c = 1.0, k1_scale = 1.0;
  double rate_window_s = 120.0, rate_deadband_c_per_min = 0.05;
  std::size_t size() const { return y.size(); }
};

/// What the data can determine before any fitting (data checks).
struct DataChecks {
  bool sf = false, k2 = false, delta_o = false, delta_p = false, hyst = false, tau = false;
  bool temp_span = false;
  std::string sf_why, k2_why, delta_o_why, delta_p_why, hyst_why, tau_why, span_why;
  int orientations = 0;
};

/// Sort by (run, time), validate, choose the temperature source, derive rate and branch,
/// estimate k1_scale (slope of output on a_i, or the nominal K1). Fails on bad input.
[[nodiscard]] Result<Prepared> prepare(const FitDataset& data, const FitOptions& opt, DataChecks* checks);

/// Set temp_c and dtemp_dtau: device sensor as read, or the case temperature lagged by
/// tau_s per run (lag.hpp); then rate and branch from that model temperature.
void set_lag(Prepared& p, double tau_s);

/// rate_c_per_min and branch from temp_c (FitOptions::rate_window_s, rate_deadband_c_per_min):
///   rate_i     = (T_hi − T_lo)/(t_hi − t_lo)·60   over the window [t_i − w, t_i + w] of its run
///   back_i     = (T_i − T_lo)/(t_i − t_lo)·60,   fwd_i = (T_hi − T_i)/(t_hi − t_i)·60
///   branch_i   = +1 when back_i and fwd_i both exceed the deadband, −1 when both are below
///                −deadband, else 0 (a side with no time span is left out).
/// A sample is on a branch only when the temperature moves the same way before and after it,
/// so the branch neither starts before a ramp nor outlasts it. With a lag (case temperature,
/// tau_s > 0) the model gives the element's rate itself: branch_i = sign of
/// (case_c_i − T_i)/τ·60 beyond the deadband (a window would switch ~rate_window_s late, as
/// the element accelerates gently).
void set_rate_and_branch(Prepared& p);

/// ∂rate_i/∂τ (°C/min per s) from dtemp_dtau over the same window.
double drate_dtau(const Prepared& p, std::size_t i);

/// The samples with keep[i] (runs kept in order, rate windows recomputed, every per-sample
/// field copied, rate/branch as they were). keep.size() == p.size().
Prepared subset(const Prepared& p, const std::vector<bool>& keep);

/// Which columns the linear expansion of the model has.
struct FeatureSet {
  int j_max = 0;  ///< u^0..u^j_max (bias × scale-factor product), j_max = n + m
  int m_max = 0;  ///< a_i·u^0..u^m_max (and K2/δ groups)
  bool k2 = false, delta_o = false, delta_p = false, branch = false, rate = false;
  int size() const {
    return (j_max + 1) + (m_max + 1) * (1 + k2 + delta_o + delta_p) + branch + rate;
  }
};

/// Least-squares compression: ||Φc − y||² = ||R·c − z||² + ssr_const for every c,
/// with c the monomial coefficients of the expansion (R in monomial form, built from
/// Legendre features for conditioning).
///
/// With a lag column (`tau_column` given to compress): one more feature j_i (the model's
/// ∂y_i/∂τ at the τ of the compression, tau0_s), whose coefficient is (τ − tau0_s):
///   y ≈ Φ(τ0)·c(θ) + (τ − τ0)·j        (the full model to first order in τ about τ0)
/// exact in value at τ = τ0 and exact in its Jacobian there (variable projection, solve.hpp).
struct Compressed {
  FeatureSet fs;
  Eigen::MatrixXd r;  ///< rank × F (F + 1 with the lag column)
  Eigen::VectorXd z;  ///< rank
  double ssr_const = 0.0;
  bool lag_column = false;
  double tau0_s = 0.0;  ///< τ at which the features were evaluated (lag column only)
};

/// One pass over the samples (O(N·F²)). tau_column: nullptr, or N values j_i (lag column).
Compressed compress(const Prepared& p, const FeatureSet& fs, const std::vector<double>* tau_column = nullptr);

/// Expanded monomial coefficient vector c(θ) of the model for a feature set
/// (templated so Ceres can differentiate it). params[id] is coefficient id.
template <class T, class Get>
void expand_coefficients(const FeatureSet& fs, const Get& param, T* c) {
  const T k1 = param(kK1);
  T s[kMaxOrder + 1];
  s[0] = T(1.0);
  for (int k = 1; k <= kMaxOrder; ++k) s[k] = param(s_id(k));
  int at = 0;
  for (int j = 0; j <= fs.j_max; ++j) {  // K1·(S*B)_j
    T acc = T(0.0);
    for (int k = 0; k <= std::min(j, kMaxOrder); ++k)
      if (j - k <= kMaxOrder) acc += s[k] * param(b_id(j - k));
    c[at++] = k1 * acc;
  }
  auto group = [&](const T& factor) {
    for (int k = 0; k <= fs.m_max; ++k) c[at++] = k1 * factor * (k <= kMaxOrder ? s[k] : T(0.0));
  };
  group(T(1.0));
  if (fs.k2) group(param(kK2));
  if (fs.delta_o) group(param(kDeltaO));
  if (fs.delta_p) group(-param(kDeltaP));
  if (fs.branch) c[at++] = k1 * param(kH);
  if (fs.rate) c[at++] = k1 * param(kC);
}


/// Linear least squares over the expansion restricted to the columns a model with
/// orders (n, m) uses; gives the initial θ (products split to first order) and the SSR.
struct LinearStart {
  ParamVector theta{};
  double ssr = 0.0;
};
LinearStart linear_start(const Compressed& c, int n, int m, bool sf_free, const FeatureSet& used);

/// Model value (scaled) and S(u) at sample i with parameters theta and temperature temp_c.
double model_scaled(const Prepared& p, std::size_t i, const ParamVector& theta, double temp_c,
                    double* s_of_u);

/// The model at sample i (temperature p.temp_c[i]) and its derivatives:
///   d[id]    = ∂y/∂θ_id for every coefficient (scaled units); d[kTau] = ∂y/∂T·∂T/∂τ + K1·c·∂rate/∂τ
///   dy_dtemp = ∂y/∂T = K1·(S′(u)·A + S(u)·B′(u))/T_scale, per °C
///   s_of_u   = S(u)
struct ModelGradient {
  double value = 0.0, dy_dtemp = 0.0, s_of_u = 1.0;
  ParamVector d{};
};
ModelGradient model_gradient(const Prepared& p, std::size_t i, const ParamVector& theta);

/// model_gradient(p, i, theta).d[kTau] for every sample: the lag column of compress().
std::vector<double> tau_column(const Prepared& p, const ParamVector& theta);

}  // namespace ats::fit::detail
