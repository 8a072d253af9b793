// tau_search.hpp — internal: the lag time constant τ by variable projection.
//
// For a given τ the model (fit_types.hpp) is bilinear in the other coefficients θ, so the
// profile
//   φ(τ) = min_θ Σ_i (y_i − f_i(θ, τ))²
// costs one compression of the samples at τ (prepared.hpp: compress, O(N·F²)) and a small
// Ceres solve on it (O(F³)), never a problem with one residual per sample.
//
//  1. scan_tau — the start: φ of the linear relaxation of the model (every product
//     coefficient free) at the maximum orders, on kTauScanPoints log-spaced τ in
//     [tau_min, tau_max], then golden-section steps between the neighbours of the best.
//     Datasets of more than kScanMaxSamples samples are scanned on every k-th sample of
//     each run (the start only needs to be near the minimum).
//  2. refine_tau — Gauss–Newton on τ with θ projected out (Kaufman's variable-projection
//     step). Sweep k: lag the case temperature at τ_k, compress the features together with
//     the lag column j_i = ∂f_i/∂τ (at the current θ); solve θ̂(τ_k) on the compression,
//     then the full model to first order in τ about τ_k on the same compression (the
//     lag column), which gives the step to (θ_{k+1}, τ_{k+1}). A step that increases φ is
//     halved. Converged when |τ_{k+1} − τ_k| ≤ kStepSigmas·σ_τ.
// The compression of the last sweep carries the full model's exact value and Jacobian at
// τ_k, so the final Ceres solve and its covariance (thermal_fit.cpp) run on it.
#pragma once

#include <memory>
#include <string>

#include "param_layout.hpp"
#include "prepared.hpp"
#include "solve.hpp"

namespace ats::fit::detail {

/// A dataset with more samples than this is scanned on every k-th sample.
inline constexpr std::size_t kScanMaxSamples = 20000;

struct TauStart {
  double tau_s = 0.0;
  ParamVector theta{};  ///< linear-relaxation coefficients at tau_s (internal units)
};

/// Step 1 (see the file comment); p is not changed.
TauStart scan_tau(const Prepared& p, const FeatureSet& full, int n, int m, bool sf_free, const FeatureSet& used,
                  double tau_min_s, double tau_max_s);

struct TauRefinement {
  bool ok = false;
  std::string message;                   ///< why not, when !ok
  ParamVector theta{};                   ///< θ and τ at the end (theta[kTau])
  std::shared_ptr<const Compressed> comp;  ///< the last sweep's compression (lag column, at comp->tau0_s)
  int sweeps = 0;                        ///< passes over the samples
};

/// Step 2. free: the coefficients to fit, τ included. theta: the start (theta[kTau] = τ0).
/// at_start: a compression with lag column already made at τ0 (saves one sweep), or null.
/// p's lag is left at comp->tau0_s.
TauRefinement refine_tau(Prepared& p, const FeatureSet& full, const FreeMask& free, ParamVector theta,
                         double tau_min_s, double tau_max_s, std::shared_ptr<const Compressed> at_start = nullptr);

}  // namespace ats::fit::detail
