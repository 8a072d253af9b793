// order_cv.cpp — leave-one-run-out cross-validation of the orders (see order_cv.hpp).
#include "order_cv.hpp"
#include "ats/fit/units.hpp"

#include <cmath>

namespace ats::fit::detail {

namespace {

// The samples of every run except `skip`, with the scaling of the full data kept
// (so θ of a fold is in the same units as θ of the full fit).
Prepared without_run(const Prepared& p, std::size_t skip) {
  std::vector<bool> keep(p.size(), true);
  for (std::size_t i = p.runs[skip].first; i < p.runs[skip].second; ++i) keep[i] = false;
  return subset(p, keep);
}
}  // namespace

LeaveOneRunOut::LeaveOneRunOut(const Prepared& p, const FeatureSet& full) : p_(p) {
  for (std::size_t r = 0; r < p.runs.size(); ++r)
    train_.push_back(std::make_shared<const Compressed>(compress(without_run(p, r), full)));
}

std::optional<double> LeaveOneRunOut::score_ug(int n, int m, const FreeMask& free, bool sf_free,
                                               const FeatureSet& used) const {
  double ss = 0.0;
  std::size_t count = 0;
  for (std::size_t r = 0; r < train_.size(); ++r) {
    const LinearStart ls = linear_start(*train_[r], n, m, sf_free, used);
    SolveRequest req;
    req.free = free;
    const SolveOutcome so = solve_compressed(train_[r], ls.theta, req);
    if (!so.ok) return std::nullopt;
    // Held-out residual, input-referred: e = (y − ŷ)/(K1·S(u)), g.
    const auto [b, e] = p_.runs[r];
    for (std::size_t i = b; i < e; ++i) {
      double s = 1.0;
      const double model = model_scaled(p_, i, so.theta, p_.temp_c[i], &s);
      const double denom = so.theta[kK1] * s;
      if (!(std::abs(denom) > 0.0)) return std::nullopt;
      const double res = (p_.y[i] - model) / denom;
      ss += res * res;
      ++count;
    }
  }
  if (count == 0) return std::nullopt;
  return std::sqrt(ss / static_cast<double>(count)) * kUgPerG;
}

std::optional<std::size_t> choose_by_cv(const std::vector<int>& n_params,
                                        const std::vector<std::optional<double>>& scores_ug,
                                        double tolerance) {
  std::optional<double> best;
  for (const auto& s : scores_ug)
    if (s && (!best || *s < *best)) best = *s;
  if (!best) return std::nullopt;
  const double limit = *best * (1.0 + tolerance);
  std::optional<std::size_t> pick;
  for (std::size_t i = 0; i < scores_ug.size(); ++i) {
    if (!scores_ug[i] || *scores_ug[i] > limit) continue;
    if (!pick || n_params[i] < n_params[*pick] ||
        (n_params[i] == n_params[*pick] && *scores_ug[i] < *scores_ug[*pick]))
      pick = i;
  }
  return pick;
}

}  // namespace ats::fit::detail
