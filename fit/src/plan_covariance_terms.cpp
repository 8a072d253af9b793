// plan_covariance_terms.cpp — reference-temperature shift of nominal coefficients, and
// lookup in a PlanCovariance (plan_covariance.hpp).
#include <cmath>

#include "ats/fit/plan_covariance.hpp"

namespace ats::fit {

namespace {
double binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// Coefficients of Σ c_k (d + Δ)^k in powers of d:  c'_j = Σ_{k ≥ j} c_k·C(k, j)·Δ^(k−j).
std::vector<double> taylor_shift(const std::vector<double>& c, double delta) {
  std::vector<double> out(c.size(), 0.0);
  for (std::size_t j = 0; j < c.size(); ++j)
    for (std::size_t k = j; k < c.size(); ++k)
      out[j] += c[k] * binomial(static_cast<int>(k), static_cast<int>(j)) *
                std::pow(delta, static_cast<double>(k - j));
  return out;
}
}  // namespace

// K0(T) = Σ b_k (T − t0)^k,  T − t0 = (T − t1) + Δ,  Δ = t1 − t0.
// K1(T) = K1_ref·P(T), P = 1 + Σ s_k (T − t0)^k  →  P = p'_0·(1 + Σ (p'_k/p'_0)(T − t1)^k).
NominalCoefficients shift_reference(const NominalCoefficients& nominal, double to_t_ref_c) {
  NominalCoefficients out = nominal;
  const double delta = to_t_ref_c - nominal.t_ref_c;
  out.t_ref_c = to_t_ref_c;
  out.bias_g = taylor_shift(nominal.bias_g, delta);
  std::vector<double> p(nominal.sf_per_c.size() + 1, 0.0);
  p[0] = 1.0;
  for (std::size_t k = 0; k < nominal.sf_per_c.size(); ++k) p[k + 1] = nominal.sf_per_c[k];
  const std::vector<double> ps = taylor_shift(p, delta);
  out.k1_ref_per_g = nominal.k1_ref_per_g * ps[0];
  for (std::size_t k = 0; k < nominal.sf_per_c.size(); ++k) out.sf_per_c[k] = ps[k + 1] / ps[0];
  return out;
}

const PredictedTerm* PlanCovariance::find(const std::string& name) const {
  for (const auto& t : terms)
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace ats::fit
