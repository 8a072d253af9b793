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
  std::vector<double> time_s, y, ai, ap, ao, case_c, temp_c, branch, rate_c_per_min;
  std::vector<int> run;
  std::vector<std::pair<std::size_t, std::size_t>> runs;  ///< [begin, end) per run
  bool device_sensor = false;  ///< temp_c comes from the device sensor
  double t_ref_c = 25.0, t_scale_c = 1.0, k1_scale = 1.0;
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

/// Set temp_c: device sensor as read, or the case temperature lagged by tau_s per run.
void set_lag(Prepared& p, double tau_s);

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
struct Compressed {
  FeatureSet fs;
  Eigen::MatrixXd r;  ///< rank × F
  Eigen::VectorXd z;  ///< rank
  double ssr_const = 0.0;
};

Compressed compress(const Prepared& p, const FeatureSet& fs);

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

}  // namespace ats::fit::detail
