#include "observability.hpp"

#include <cmath>
#include <cstdio>

#include "param_layout.hpp"

namespace ats::fit::detail {

namespace {
// A component this large (relative to the largest) in a null direction takes part in it.
constexpr double kNullComponentFraction = 0.3;
// Diagonal information below this × the largest diagonal (after unit scaling) counts as zero.
constexpr double kZeroInformation = 1e-300;
}  // namespace

std::vector<std::pair<int, std::string>> find_undetermined(const Eigen::MatrixXd& a,
                                                           const std::vector<int>& ids, double tol) {
  std::vector<std::pair<int, std::string>> out;
  std::vector<int> live;
  for (std::size_t j = 0; j < ids.size(); ++j) {
    if (!(a(static_cast<int>(j), static_cast<int>(j)) > kZeroInformation) ||
        !std::isfinite(a(static_cast<int>(j), static_cast<int>(j))))
      out.push_back({ids[j], "the data carry no information on it (zero Jacobian column)"});
    else
      live.push_back(static_cast<int>(j));
  }
  while (live.size() > 1) {
    const int n = static_cast<int>(live.size());
    Eigen::MatrixXd c(n, n);
    for (int r = 0; r < n; ++r)
      for (int k = 0; k < n; ++k)
        c(r, k) = a(live[r], live[k]) / std::sqrt(a(live[r], live[r]) * a(live[k], live[k]));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(c);
    const double ratio = es.eigenvalues()[0] / es.eigenvalues()[n - 1];
    if (ratio >= tol) break;
    const Eigen::VectorXd v = es.eigenvectors().col(0);
    const double vmax = v.cwiseAbs().maxCoeff();
    int pick = -1;
    std::string partners;
    for (int k = 0; k < n; ++k) {
      if (std::abs(v[k]) < kNullComponentFraction * vmax) continue;
      const int id = ids[static_cast<std::size_t>(live[k])];
      if (pick < 0 || drop_priority(id) > drop_priority(ids[static_cast<std::size_t>(live[pick])]))
        pick = k;
    }
    for (int k = 0; k < n; ++k)
      if (k != pick && std::abs(v[k]) >= kNullComponentFraction * vmax)
        partners += (partners.empty() ? "" : ", ") + param_name(ids[static_cast<std::size_t>(live[k])]);
    char buf[96];
    std::snprintf(buf, sizeof buf, " (information eigenvalue ratio %.2g < %.2g)", ratio, tol);
    out.push_back({ids[static_cast<std::size_t>(live[pick])],
                   "not separable from " + (partners.empty() ? std::string("the other terms") : partners) +
                       " with these data" + buf});
    live.erase(live.begin() + pick);
  }
  return out;
}

}  // namespace ats::fit::detail
