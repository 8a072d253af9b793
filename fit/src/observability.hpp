// observability.hpp — internal: which free coefficients the information matrix cannot determine.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <utility>
#include <vector>

namespace ats::fit::detail {

/// A = J'J over the free coefficients `ids` (same order). Scales A to a correlation
/// matrix C = D^−½ A D^−½; a coefficient with zero information is undetermined; then,
/// while λ_min(C)/λ_max(C) < tol, the coefficient with the highest drop_priority among
/// those with |v_j| ≥ 0.3·max|v| in the smallest eigenvector is declared undetermined
/// and removed. Returns (id, reason) for each.
std::vector<std::pair<int, std::string>> find_undetermined(const Eigen::MatrixXd& a,
                                                           const std::vector<int>& ids, double tol);

}  // namespace ats::fit::detail
