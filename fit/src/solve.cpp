#include "solve.hpp"

#include <cmath>

#include "cost_functors.hpp"

namespace ats::fit::detail {

namespace {

ceres::Solver::Options solver_options(bool per_sample) {
  ceres::Solver::Options o;
  o.linear_solver_type = per_sample ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  o.max_num_iterations = 200;
  if (per_sample) {
    // Robust fits (one residual per sample): run until the cost stops changing within its
    // round-off; a solve judged by the cost stalls ~1e-5 σ from the minimum, where the cost
    // change of the remaining step falls below that round-off.
    o.function_tolerance = 1e-16;
    o.gradient_tolerance = 1e-16;
    o.parameter_tolerance = 1e-12;
  } else {
    // Tight tolerances: the linear case must match a direct solve to ~1e-9 relative.
    o.function_tolerance = 1e-16;
    o.gradient_tolerance = 1e-20;
    o.parameter_tolerance = 1e-14;
  }
  o.num_threads = 1;  // LagCache is shared by all residual blocks
  o.logging_type = ceres::SILENT;
  return o;
}

std::unique_ptr<ceres::LossFunction> make_loss(RobustLoss kind, double scale) {
  switch (kind) {
    case RobustLoss::huber: return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::cauchy: return std::make_unique<ceres::CauchyLoss>(scale);
    default: return nullptr;
  }
}

// Solve, then information matrix and covariance over the free blocks.
void run(ceres::Problem& problem, ParamVector& theta, const SolveRequest& req, bool per_sample,
         SolveOutcome& out) {
  for (int k = 0; k < kNumParams; ++k) {
    if (!req.free[k]) problem.SetParameterBlockConstant(&theta[k]);
    else out.free_ids.push_back(k);
  }
  if (req.free[kTau] && req.tau_hi_s > req.tau_lo_s) {
    problem.SetParameterLowerBound(&theta[kTau], 0, req.tau_lo_s);
    problem.SetParameterUpperBound(&theta[kTau], 0, req.tau_hi_s);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(per_sample), &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.message = summary.message;
  out.ok = summary.IsSolutionUsable();
  out.theta = theta;
  if (!out.ok || !(req.want_covariance || req.want_information)) return;

  const int nf = static_cast<int>(out.free_ids.size());
  out.information = Eigen::MatrixXd::Zero(nf, nf);
  std::vector<ceres::ResidualBlockId> blocks;
  problem.GetResidualBlocks(&blocks);
  std::vector<double> res, jac_store;
  for (auto id : blocks) {
    const int nr = problem.GetCostFunctionForResidualBlock(id)->num_residuals();
    res.resize(nr);
    jac_store.assign(static_cast<std::size_t>(nr) * nf, 0.0);
    double* jac[kNumParams] = {};
    for (int j = 0; j < nf; ++j) jac[out.free_ids[j]] = jac_store.data() + static_cast<std::size_t>(j) * nr;
    double cost = 0.0;
    problem.EvaluateResidualBlock(id, true, &cost, res.data(), jac);
    Eigen::Map<const Eigen::MatrixXd> jm(jac_store.data(), nr, nf);  // column j = block j
    out.information.noalias() += jm.transpose() * jm;
  }
  if (nf == 0 || !req.want_covariance) return;
  {  // rank-deficient: the caller declares terms undetermined and solves again
    const Eigen::VectorXd d = out.information.diagonal();
    if ((d.array() <= 0.0).any()) return;
    const Eigen::VectorXd is = d.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd c = is.asDiagonal() * out.information * is.asDiagonal();
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c, Eigen::EigenvaluesOnly).eigenvalues();
    if (ev[0] < req.rank_tolerance * ev[nf - 1]) return;
  }
  ceres::Covariance::Options co;
  co.algorithm_type = per_sample ? ceres::SPARSE_QR : ceres::DENSE_SVD;
  co.apply_loss_function = true;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (int a = 0; a < nf; ++a)
    for (int b = a; b < nf; ++b) pairs.push_back({&theta[out.free_ids[a]], &theta[out.free_ids[b]]});
  out.covariance = Eigen::MatrixXd::Zero(nf, nf);
  if (!cov.Compute(pairs, &problem)) return;
  for (int a = 0; a < nf; ++a)
    for (int b = a; b < nf; ++b) {
      double v = 0.0;
      cov.GetCovarianceBlock(&theta[out.free_ids[a]], &theta[out.free_ids[b]], &v);
      out.covariance(a, b) = out.covariance(b, a) = v;
    }
  out.covariance_ok = true;
}

}  // namespace

SolveOutcome solve_compressed(const std::shared_ptr<const Compressed>& c, const ParamVector& start,
                              const SolveRequest& req) {
  SolveOutcome out;
  ParamVector theta = start;
  if (c->lag_column && !req.free[kTau]) theta[kTau] = c->tau0_s;
  ceres::Problem problem;
  std::vector<double*> blocks;
  for (auto& v : theta) blocks.push_back(&v);
  problem.AddResidualBlock(CompressedResidual::Create(c), nullptr, blocks);
  run(problem, theta, req, false, out);
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions{}, &cost, nullptr, nullptr, nullptr);
  out.ssr = 2.0 * cost + c->ssr_const;
  out.weighted_ssr = out.ssr;
  return out;
}

SolveOutcome solve_per_sample(const Prepared& p, const ParamVector& start, const SolveRequest& req) {
  SolveOutcome out;
  ParamVector theta = start;
  LagCache lag(p);
  auto loss = make_loss(req.loss, req.loss_scale);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<double*> blocks;
  for (auto& v : theta) blocks.push_back(&v);
  for (std::size_t i = 0; i < p.size(); ++i)
    problem.AddResidualBlock(SampleResidual::Create(p, i, req.lag_free ? &lag : nullptr), loss.get(),
                             blocks);
  run(problem, theta, req, true, out);
  // Residuals without the loss, and the robust weights ρ'(s).
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  out.weights.assign(p.size(), 1.0);
  out.sensitivity.assign(p.size(), 1.0);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    double cost = 0.0, r = 0.0;
    problem.EvaluateResidualBlock(ids[i], false, &cost, &r, nullptr);
    const double s = r * r;
    double w = 1.0;
    if (loss) {
      double rho[3];
      loss->Evaluate(s, rho);
      w = rho[1];
      out.sensitivity[i] = rho[1] + 2.0 * rho[2] * s;
    }
    out.weights[i] = w;
    out.ssr += s;
    out.weighted_ssr += w * s;
  }
  return out;
}

}  // namespace ats::fit::detail
