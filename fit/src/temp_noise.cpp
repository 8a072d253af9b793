// temp_noise.cpp — temperature-reading noise in the covariance (see temp_noise.hpp).
#include "temp_noise.hpp"

#include <algorithm>
#include <cmath>

#include "ats/fit/lag.hpp"

namespace ats::fit::detail {

namespace {
// The reading of row i is the reading of row i − 1 (same instant, same value).
bool same_reading(const Prepared& p, std::size_t i) {
  const std::vector<double>& read = p.device_sensor ? p.temp_c : p.case_c;
  return p.time_s[i] == p.time_s[i - 1] && read[i] == read[i - 1];
}
}  // namespace

TempNoiseTerms temperature_noise_terms(const Prepared& p, const ParamVector& th, const std::vector<int>& ids,
                                       const std::vector<double>& row_weight) {
  const int nf = static_cast<int>(ids.size());
  TempNoiseTerms out;
  out.utu = Eigen::MatrixXd::Zero(nf, nf);
  const double tau = p.device_sensor ? 0.0 : p.tau_s;
  const auto step_at = [&](std::size_t i) { return lag_step(p.time_s[i] - p.time_s[i - 1], tau); };
  const auto weight = [&](std::size_t i) { return row_weight.empty() ? 1.0 : row_weight[i]; };
  Eigen::VectorXd v(nf), lambda(nf), x_cur(nf), x_prev(nf);
  std::vector<double> g(p.size());
  for (const auto& [b, e] : p.runs) {
    // Forward: Var(δT_i)/σ_T² and κ_i = Cov(δT_i, ε of row i's reading)/σ_T².
    double var = 1.0, kappa = 1.0;
    for (std::size_t i = b; i < e; ++i) {
      const ModelGradient mg = model_gradient(p, i, th);
      g[i] = weight(i) * mg.dy_dtemp;
      if (i > b) {
        const LagStep s = step_at(i);
        if (same_reading(p, i)) {
          const double ae = s.a + s.e;
          var = s.alpha * s.alpha * var + ae * ae + 2.0 * s.alpha * ae * kappa;
          kappa = s.alpha * kappa + ae;
        } else {
          var = s.alpha * s.alpha * var + s.a * s.a + s.e * s.e + 2.0 * s.alpha * s.e * kappa;
          kappa = s.a;
        }
      }
      out.trace_gwwg += g[i] * g[i] * var;
    }
    // Backward (adjoint of the lag): λ_i = v_i + α_{i+1}·λ_{i+1}, v_i = g_i·J_i; the reading of
    // row i collects a_i·λ_i, the reading of row i − 1 collects e_i·λ_i; U'U = Σ_readings x·x'.
    lambda.setZero();
    x_cur.setZero();
    x_prev.setZero();
    double alpha_next = 0.0;
    for (std::size_t i = e; i-- > b;) {
      const ModelGradient mg = model_gradient(p, i, th);
      for (int j = 0; j < nf; ++j) v[j] = g[i] * mg.d[ids[static_cast<std::size_t>(j)]];
      lambda = v + alpha_next * lambda;
      if (i == b) {
        x_cur += lambda;  // T_0 = c_0
        break;
      }
      const LagStep s = step_at(i);
      const bool same = same_reading(p, i);
      x_cur += s.a * lambda;
      (same ? x_cur : x_prev) += s.e * lambda;
      if (!same) {  // row i − 1 starts another reading: this one is complete
        out.utu.selfadjointView<Eigen::Lower>().rankUpdate(x_cur);
        x_cur = x_prev;
        x_prev.setZero();
      }
      alpha_next = s.alpha;
    }
    out.utu.selfadjointView<Eigen::Lower>().rankUpdate(x_cur);
  }
  out.utu = out.utu.selfadjointView<Eigen::Lower>();
  return out;
}

CoefficientCovariance coefficient_covariance(const Prepared& p, const SolveOutcome& so, double temp_noise_c) {
  CoefficientCovariance out;
  if (!so.covariance_ok) return out;
  const double n = static_cast<double>(p.size());
  const double dof = std::max(1.0, n - static_cast<double>(so.free_ids.size()));
  double ssr = so.weighted_ssr;
  out.temp_noise_c = temp_noise_c > 0.0 ? temp_noise_c : 0.0;
  if (out.temp_noise_c == 0.0) {
    out.output_sigma = std::sqrt(ssr / dof);
    out.c = so.covariance * (ssr / dof);
    out.ok = true;
    return out;
  }
  const TempNoiseTerms t = temperature_noise_terms(p, so.theta, so.free_ids, so.sensitivity);
  const double st2 = out.temp_noise_c * out.temp_noise_c;
  const Eigen::MatrixXd& ainv = so.covariance;
  const double expected_temp_part = st2 * (t.trace_gwwg - (ainv * t.utu).trace());
  const double s2 = std::max(0.0, ssr - expected_temp_part) / dof;
  out.output_sigma = std::sqrt(s2);
  out.c = s2 * ainv + st2 * ainv * t.utu * ainv;
  out.ok = true;
  return out;
}

}  // namespace ats::fit::detail
