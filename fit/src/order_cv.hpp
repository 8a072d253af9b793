// order_cv.hpp — internal: leave-one-run-out cross-validation of the polynomial orders.
//
// For a candidate (n, m) and every run r: fit the model (compressed least squares,
// τ held at the value found on all data) to all runs except r, predict run r and
// take its input-referred residuals e_i = (y_i − ŷ_i)/(K1·S(u_i)). The score is
//   CV(n, m) = sqrt( Σ_r Σ_{i∈r} e_i² / N ),   µg,
// over every sample of every held-out run. The choice (choose_by_cv) is the candidate
// with the fewest free parameters (then the lower score) whose CV is within
// (1 + tolerance) of the smallest CV: a higher order has to earn its place.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "param_layout.hpp"
#include "prepared.hpp"
#include "solve.hpp"

namespace ats::fit::detail {

class LeaveOneRunOut {
 public:
  /// Compresses the training set of every fold once (p.runs.size() folds, each
  /// O(N·F²)). p must have ≥ 2 runs and its temp_c set at the final τ.
  LeaveOneRunOut(const Prepared& p, const FeatureSet& full);

  /// CV(n, m) in µg, or nullopt when the solve of any fold fails.
  std::optional<double> score_ug(int n, int m, const FreeMask& free, bool sf_free,
                                 const FeatureSet& used) const;

 private:
  const Prepared& p_;
  std::vector<std::shared_ptr<const Compressed>> train_;  ///< fold r: all runs but r
};

/// Index of the chosen candidate (see the file comment), or nullopt when no score is set.
/// n_params and scores have the same size.
std::optional<std::size_t> choose_by_cv(const std::vector<int>& n_params,
                                        const std::vector<std::optional<double>>& scores_ug,
                                        double tolerance);

}  // namespace ats::fit::detail
