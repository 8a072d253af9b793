// tau_search.cpp — τ by variable projection (see tau_search.hpp).
#include "tau_search.hpp"

#include <algorithm>
#include <cmath>

namespace ats::fit::detail {

namespace {

// Log-spaced τ candidates of the scan that starts the τ fit.
constexpr int kTauScanPoints = 24;
// Golden-section steps after the scan: the bracket shrinks by 0.618^12 ≈ 3e-3 (in ln τ).
constexpr int kGoldenSteps = 12;
// Converged when the Gauss–Newton step δ_k on τ is below kStepSigmas·σ_τ and the error it
// leaves, estimated from the contraction of the iteration as δ_k²/δ_{k−1}, is below
// kLeftSigmas·σ_τ (the final solve on the last compression takes that step).
constexpr double kStepSigmas = 1e-4;
constexpr double kLeftSigmas = 1e-7;
// … or below this relative to τ (round-off floor when σ_τ is not available).
constexpr double kStepRelative = 1e-13;
// Sweeps over the samples before giving up.
constexpr int kMaxSweeps = 30;
// Halvings of a step that increased the profile SSR, in a row.
constexpr int kMaxHalvings = 20;
// An SSR from a compression is Σy² − |z|² + |R·c − z|²: round-off ~1e-16·Σy² per term. An
// increase larger than this × Σy² is real.
constexpr double kSsrRoundOff = 1e-14;

// Every k-th sample of each run (k = 1 for small datasets).
Prepared scan_copy(const Prepared& p) {
  const std::size_t k = std::max<std::size_t>(1, (p.size() + kScanMaxSamples - 1) / kScanMaxSamples);
  std::vector<bool> keep(p.size(), false);
  for (const auto& [b, e] : p.runs)
    for (std::size_t i = b; i < e; i += k) keep[i] = true;
  return subset(p, keep);
}

// σ_τ² = s²·[(J'J)⁻¹]_ττ from the information over free_ids; +∞ when not available.
double sigma_tau(const SolveOutcome& so, double s2) {
  const auto it = std::find(so.free_ids.begin(), so.free_ids.end(), kTau);
  if (it == so.free_ids.end() || so.information.rows() == 0) return INFINITY;
  const int j = static_cast<int>(it - so.free_ids.begin());
  const Eigen::VectorXd d = so.information.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd c = d.asDiagonal() * so.information * d.asDiagonal();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(c);
  if (ldlt.info() != Eigen::Success) return INFINITY;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(c.rows());
  e[j] = 1.0;
  const double v = ldlt.solve(e)[j] * d[j] * d[j] * s2;
  return v > 0.0 && std::isfinite(v) ? std::sqrt(v) : INFINITY;
}

}  // namespace

TauStart scan_tau(const Prepared& full_p, const FeatureSet& full, int n, int m, bool sf_free, const FeatureSet& used,
                  double tau_min_s, double tau_max_s) {
  Prepared p = scan_copy(full_p);
  TauStart best_start;
  auto profile_ssr = [&](double log_tau) {
    set_lag(p, std::exp(log_tau));
    return linear_start(compress(p, full), n, m, sf_free, used).ssr;
  };
  const double lo = std::log(tau_min_s), hi = std::log(tau_max_s);
  const double step = (hi - lo) / (kTauScanPoints - 1);
  double best = INFINITY, best_log = lo;
  for (int k = 0; k < kTauScanPoints; ++k) {
    const double ssr = profile_ssr(lo + k * step);
    if (ssr < best) {
      best = ssr;
      best_log = lo + k * step;
    }
  }
  // Golden-section refinement between the neighbours of the best grid point.
  double a = std::max(lo, best_log - step), b = std::min(hi, best_log + step);
  constexpr double kInvPhi = 0.6180339887498949;
  double x1 = b - kInvPhi * (b - a), x2 = a + kInvPhi * (b - a);
  double f1 = profile_ssr(x1), f2 = profile_ssr(x2);
  for (int it = 0; it < kGoldenSteps; ++it) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - kInvPhi * (b - a);
      f1 = profile_ssr(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + kInvPhi * (b - a);
      f2 = profile_ssr(x2);
    }
  }
  best_start.tau_s = std::exp(f1 < f2 ? x1 : x2);
  set_lag(p, best_start.tau_s);
  best_start.theta = linear_start(compress(p, full), n, m, sf_free, used).theta;
  best_start.theta[kTau] = best_start.tau_s;
  return best_start;
}

TauRefinement refine_tau(Prepared& p, const FeatureSet& full, const FreeMask& free, ParamVector theta,
                         double tau_min_s, double tau_max_s, std::shared_ptr<const Compressed> comp) {
  TauRefinement out;
  FreeMask inner_free = free;
  inner_free[kTau] = false;
  const int n_free = static_cast<int>(std::count(free.begin(), free.end(), true));
  const double dof = std::max(1.0, static_cast<double>(p.size()) - n_free);
  double tau = std::clamp(theta[kTau], tau_min_s, tau_max_s);
  double last_ssr = INFINITY, last_tau = tau, last_step = INFINITY;
  ParamVector last_theta = theta;
  int halvings = 0;
  for (int sweep = 0; sweep < kMaxSweeps + kMaxHalvings; ++sweep) {
    if (!comp || comp->tau0_s != tau) {
      set_lag(p, tau);
      theta[kTau] = tau;
      const std::vector<double> j = tau_column(p, theta);
      comp = std::make_shared<const Compressed>(compress(p, full, &j));
      ++out.sweeps;
    }
    // θ̂(τ_k): the projection.
    SolveRequest inner;
    inner.free = inner_free;
    const SolveOutcome at = solve_compressed(comp, theta, inner);
    if (!at.ok) {
      out.message = "solve at tau = " + std::to_string(tau) + " s failed: " + at.message;
      return out;
    }
    const double sum_y2 = comp->ssr_const + comp->z.squaredNorm();
    if (at.ssr > last_ssr + kSsrRoundOff * sum_y2 && halvings < kMaxHalvings) {
      // The step went too far: back towards the last τ, from its θ.
      tau = 0.5 * (tau + last_tau);
      theta = last_theta;
      comp.reset();
      last_step = INFINITY;
      ++halvings;
      continue;
    }
    halvings = 0;
    // The Gauss–Newton step on τ: the full model to first order in τ on this compression.
    SolveRequest step;
    step.free = free;
    step.want_information = true;
    step.tau_lo_s = tau_min_s;
    step.tau_hi_s = tau_max_s;
    const SolveOutcome next = solve_compressed(comp, at.theta, step);
    if (!next.ok) {
      out.message = "tau step at tau = " + std::to_string(tau) + " s failed: " + next.message;
      return out;
    }
    const double dtau = next.theta[kTau] - tau;
    const double sig = sigma_tau(next, at.ssr / dof);
    out.theta = next.theta;
    out.comp = comp;
    const double left = std::isfinite(last_step) ? dtau * dtau / std::max(std::abs(last_step), 1e-300) : std::abs(dtau);
    if ((std::abs(dtau) <= kStepSigmas * sig && left <= kLeftSigmas * sig) ||
        std::abs(dtau) <= kStepRelative * std::max(1.0, tau)) {
      out.ok = true;
      return out;
    }
    last_step = dtau;
    if (out.sweeps >= kMaxSweeps) break;
    last_ssr = at.ssr;
    last_tau = tau;
    last_theta = at.theta;
    theta = next.theta;
    tau = std::clamp(next.theta[kTau], tau_min_s, tau_max_s);
  }
  out.message = "tau did not converge in " + std::to_string(out.sweeps) + " sweeps (last tau " + std::to_string(tau) + " s)";
  return out;
}

}  // namespace ats::fit::detail
