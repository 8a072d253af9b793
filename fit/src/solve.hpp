// solve.hpp — internal: run Ceres on the compressed or per-sample problem, with the
// information matrix and covariance of the free coefficients at the solution.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "ats/fit/fit_types.hpp"
#include "param_layout.hpp"
#include "prepared.hpp"

namespace ats::fit::detail {

using FreeMask = std::array<bool, kNumParams>;

struct SolveRequest {
  FreeMask free{};
  bool want_covariance = false;  ///< information matrix and covariance at the solution
  bool want_information = false; ///< information matrix only
  double rank_tolerance = 0.0;   ///< skip the covariance when the information matrix is this close to singular
  double tau_lo_s = 0.0, tau_hi_s = 0.0;  ///< bounds of τ when it is free
  // Per-sample problem only:
  bool lag_free = false;  ///< τ is a parameter (LagCache)
  RobustLoss loss = RobustLoss::none;
  double loss_scale = 0.0;  ///< scaled output units (≈ g)
};

struct SolveOutcome {
  bool ok = false;
  std::string message;
  ParamVector theta{};
  double ssr = 0.0;           ///< Σ r² over all samples (no loss), scaled units²
  double weighted_ssr = 0.0;  ///< Σ ρ'(r²)·r² (= ssr without a robust loss)
  int iterations = 0;
  bool converged = false;
  std::vector<int> free_ids;
  Eigen::MatrixXd information;  ///< J'J over free_ids (loss applied)
  bool covariance_ok = false;
  Eigen::MatrixXd covariance;   ///< (J'J)^−1 from ceres::Covariance over free_ids
  std::vector<double> weights;  ///< per sample ρ'(r²) (per-sample problem with a loss)
  std::vector<double> sensitivity;  ///< per sample ρ' + 2ρ''·r²: how much r_i moves θ̂ (1 without a loss)
};

/// Least squares on the compressed residual (T known, no robust loss). With a lag column
/// τ may be free (the full model to first order in τ, prepared.hpp); when it is not, the
/// start's τ is replaced by the compression's tau0_s.
SolveOutcome solve_compressed(const std::shared_ptr<const Compressed>& c, const ParamVector& start,
                              const SolveRequest& req);

/// One residual per sample (τ free and/or a robust loss).
SolveOutcome solve_per_sample(const Prepared& p, const ParamVector& start, const SolveRequest& req);

}  // namespace ats::fit::detail
