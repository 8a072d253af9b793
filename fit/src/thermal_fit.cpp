// thermal_fit.cpp — orchestration of the fit: data checks, τ scan, order selection (BIC),
// final solve, rank analysis, covariance, result assembly. Ceres runs in solve.cpp.
#include "ats/fit/thermal_fit.hpp"

#include <algorithm>
#include <cmath>

#include "observability.hpp"
#include "order_cv.hpp"
#include "prepared.hpp"
#include "result_assembly.hpp"
#include "solve.hpp"
#include "tau_search.hpp"
#include "term_plan.hpp"

namespace ats::fit {

using namespace detail;

namespace {

// Re-solves after declaring terms undetermined (each pass removes at least one term).
constexpr int kMaxRankPasses = 4;
// Re-solves of the robust fit while the branch at the fitted τ still changes.
constexpr int kMaxBranchPasses = 3;

FreeMask mask_for(const TermPlan& plan, int n, int m) {
  FreeMask f{};
  for (int id = 0; id < kNumParams; ++id) f[id] = plan.free(id);
  for (int k = 0; k <= kMaxOrder; ++k) f[b_id(k)] = f[b_id(k)] && k <= n;
  for (int k = 1; k <= kMaxOrder; ++k) f[s_id(k)] = f[s_id(k)] && k <= m;
  f[kTau] = false;  // τ only enters the per-sample problem
  return f;
}

FeatureSet used_extras(const TermPlan& plan) {
  FeatureSet u;
  u.k2 = plan.free(kK2);
  u.delta_o = plan.free(kDeltaO);
  u.delta_p = plan.free(kDeltaP);
  u.branch = plan.free(kH);
  u.rate = plan.free(kC);
  return u;
}

int count_free(const FreeMask& f) { return static_cast<int>(std::count(f.begin(), f.end(), true)); }

// One residual per sample. The branch follows the model temperature, which moves with τ,
// and is held during one solve: with τ free, solve again while the branch at the τ found
// differs from the one the solve used.
SolveOutcome solve_robust(Prepared& p, const ParamVector& start, const SolveRequest& req) {
  SolveOutcome so = solve_per_sample(p, start, req);
  for (int k = 0; k < kMaxBranchPasses && so.ok && req.free[kTau]; ++k) {
    const std::vector<double> used = p.branch;
    set_lag(p, so.theta[kTau]);
    if (p.branch == used) break;
    so = solve_per_sample(p, so.theta, req);
  }
  return so;
}

}  // namespace

Result<FitResult> fit_thermal_model(const FitDataset& data, const FitOptions& opt) {
  const std::string dev = "device " + data.device_serial + ": ";
  const bool cv = opt.order_selection == OrderSelection::cross_validation;
  const bool bic = opt.order_selection == OrderSelection::bic || cv;  // cv searches the same candidates
  const int nmax = bic ? opt.max_bias_order : opt.bias_order;
  const int mmax = bic ? opt.max_sf_order : opt.sf_order;
  if (nmax < 0 || nmax > kMaxOrder || mmax < 0 || mmax > kMaxOrder)
    return std::unexpected(FitError{dev + (bic ? "max_bias_order/max_sf_order" : "bias_order/sf_order") +
                                    " must be within 0..5"});
  if (cv && !(opt.cv_tolerance >= 0.0)) return std::unexpected(FitError{dev + "cv_tolerance must be >= 0"});
  if (opt.lag == LagMode::fixed && !(opt.tau_s >= 0.0))
    return std::unexpected(FitError{dev + "tau_s must be >= 0 when lag = fixed"});
  if (!(opt.temp_noise_c >= 0.0) || !std::isfinite(opt.temp_noise_c))
    return std::unexpected(FitError{dev + "temp_noise_c must be a number >= 0 degC"});
  if (opt.lag == LagMode::auto_fit && !(opt.tau_min_s > 0.0 && opt.tau_max_s > opt.tau_min_s))
    return std::unexpected(FitError{dev + "need 0 < tau_min_s < tau_max_s when lag = auto"});

  DataChecks chk;
  auto prepared = prepare(data, opt, &chk);
  if (!prepared) return std::unexpected(prepared.error());
  Prepared& p = prepared.value();
  const double n_samples = static_cast<double>(p.size());
  if (cv && p.runs.size() < 3)
    return std::unexpected(FitError{dev + "cross-validation of the orders needs at least 3 runs, got " +
                                    std::to_string(p.runs.size()) + " (use BIC or fixed orders)"});

  TermPlan plan = initial_term_plan(chk, opt, p.device_sensor);
  double tau = !p.device_sensor && opt.lag == LagMode::fixed ? opt.tau_s : 0.0;  // the τ the options fix

  FeatureSet full = used_extras(plan);
  full.j_max = chk.sf ? nmax + mmax : nmax;
  full.m_max = chk.sf ? mmax : 0;
  const FeatureSet used = full;

  // τ scan (linear relaxation of the model at each τ) gives the start of the τ fit; the
  // compression at that τ carries the lag column for the variable projection (tau_search.hpp).
  std::shared_ptr<const Compressed> comp;
  ParamVector scan_theta{};
  if (plan.free(kTau)) {
    const TauStart start = scan_tau(p, full, nmax, chk.sf ? mmax : 0, chk.sf, used, opt.tau_min_s, opt.tau_max_s);
    tau = start.tau_s;
    scan_theta = start.theta;
    set_lag(p, tau);
    const std::vector<double> j = tau_column(p, scan_theta);
    comp = std::make_shared<const Compressed>(compress(p, full, &j));
  } else {
    set_lag(p, tau);
    comp = std::make_shared<const Compressed>(compress(p, full));
  }

  // Order selection: BIC = N·ln(SSR/N) + k·ln N over compressed least-squares fits (τ held).
  FitResult out;
  int n_best = nmax, m_best = chk.sf ? mmax : 0;
  ParamVector theta{};
  std::vector<ParamVector> cand_theta;
  std::vector<FreeMask> cand_free;
  {
    double best = INFINITY;
    const int n_lo = bic ? 0 : nmax, m_lo = bic ? 0 : m_best;
    const int m_hi = chk.sf ? mmax : 0;
    for (int n = n_lo; n <= nmax; ++n)
      for (int m = m_lo; m <= m_hi; ++m) {
        if (!chk.temp_span && (n > 0 || m > 0)) continue;
        SolveRequest req;
        req.free = mask_for(plan, n, m);
        const LinearStart ls = linear_start(*comp, n, m, chk.sf, used);
        const SolveOutcome so = solve_compressed(comp, ls.theta, req);
        if (!so.ok) continue;
        const int k = count_free(req.free) + (plan.free(kTau) ? 1 : 0);
        const double score = n_samples * std::log(std::max(so.ssr, 1e-300) / n_samples) + k * std::log(n_samples);
        out.order_candidates.push_back({n, m, k, score, std::nullopt});
        cand_theta.push_back(so.theta);
        cand_free.push_back(req.free);
        if (score < best) {
          best = score;
          n_best = n;
          m_best = m;
          theta = so.theta;
        }
      }
    if (out.order_candidates.empty()) return std::unexpected(FitError{dev + "the solver failed for every order"});
    if (bic) out.order_score = best;
  }
  if (cv) {  // leave-one-run-out scores of every candidate, then the parsimonious choice
    const LeaveOneRunOut folds(p, full);
    std::vector<int> k;
    std::vector<std::optional<double>> scores;
    for (std::size_t c = 0; c < out.order_candidates.size(); ++c) {
      auto& oc = out.order_candidates[c];
      oc.cv_rms_ug = folds.score_ug(oc.bias_order, oc.sf_order, cand_free[c], chk.sf, used);
      k.push_back(oc.n_params);
      scores.push_back(oc.cv_rms_ug);
    }
    const auto pick = choose_by_cv(k, scores, opt.cv_tolerance);
    if (!pick) return std::unexpected(FitError{dev + "cross-validation failed for every order (a fold could not be solved)"});
    n_best = out.order_candidates[*pick].bias_order;
    m_best = out.order_candidates[*pick].sf_order;
    theta = cand_theta[*pick];
    out.order_score = *out.order_candidates[*pick].cv_rms_ug;
  }
  out.order_method = cv ? "cv" : (bic ? "bic" : "fixed");
  out.bias_order = n_best;
  out.sf_order = m_best;
  theta[kTau] = tau;
  if (!chk.sf) theta[kK1] = 1.0;

  // Final fit, then rank analysis; undetermined terms are held at zero and the fit repeated.
  // τ free without a robust loss: variable projection, then Ceres on the last compression
  // (the full model's value and Jacobian at τ). A robust loss: one residual per sample.
  const bool robust = opt.robust_loss != RobustLoss::none;
  SolveOutcome so;
  for (int pass = 0; pass < kMaxRankPasses; ++pass) {
    SolveRequest req;
    req.free = mask_for(plan, n_best, m_best);
    req.want_covariance = true;
    req.rank_tolerance = opt.rank_tolerance;
    req.free[kTau] = plan.free(kTau);
    req.tau_lo_s = opt.tau_min_s;
    req.tau_hi_s = opt.tau_max_s;
    if (robust) {
      req.lag_free = plan.free(kTau);
      req.loss = opt.robust_loss;
      req.loss_scale = opt.robust_scale_ug * 1e-6;
      so = solve_robust(p, theta, req);
    } else {
      if (plan.free(kTau)) {
        const TauRefinement tr = refine_tau(p, full, req.free, theta, opt.tau_min_s, opt.tau_max_s, comp);
        if (!tr.ok) return std::unexpected(FitError{dev + "lag fit: " + tr.message});
        theta = tr.theta;
        comp = tr.comp;
      }
      so = solve_compressed(comp, theta, req);
    }
    if (!so.ok) return std::unexpected(FitError{dev + "Ceres failed: " + so.message});
    theta = so.theta;
    const auto bad = find_undetermined(so.information, so.free_ids, opt.rank_tolerance);
    if (bad.empty()) break;
    for (const auto& [id, why] : bad) {
      plan.set(id, TermStatus::undetermined, why);
      theta[id] = id == kK1 ? 1.0 : 0.0;
      if (id == kTau) {
        tau = 0.0;
        set_lag(p, 0.0);
        comp = std::make_shared<const Compressed>(compress(p, full));
      }
    }
  }
  if (plan.free(kTau)) {
    tau = theta[kTau];
    set_lag(p, tau);
  }
  if (!robust) {  // SSR summed over the samples (a compression's Σy² − |z|² loses digits)
    so.ssr = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.y[i] - model_scaled(p, i, theta, p.temp_c[i], nullptr);
      so.ssr += r * r;
    }
    so.weighted_ssr = so.ssr;
  }
  std::array<TermStatus, kNumParams> status = plan.status;
  for (int k = 0; k <= kMaxOrder; ++k)
    if (k > n_best && status[b_id(k)] == TermStatus::estimated) status[b_id(k)] = TermStatus::not_modelled;
  for (int k = 1; k <= kMaxOrder; ++k)
    if (k > m_best && status[s_id(k)] == TermStatus::estimated) status[s_id(k)] = TermStatus::not_modelled;
  const CoefficientCovariance cov = coefficient_covariance(p, so, opt.temp_noise_c);
  AssemblyInput in{data, opt, p, chk, so, cov, status, plan.why, tau};
  assemble_result(in, out);
  return out;
}

}  // namespace ats::fit
