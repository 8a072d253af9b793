// plan_covariance.cpp — predicted covariance of the thermal fit for a planned set of
// samples (model, sandwich covariance and residual propagation in plan_covariance.hpp).
// Reuses the fit's own sample preparation (prepare: rate, branch, data checks), term plan
// (initial_term_plan) and rank analysis (find_undetermined), so both name the same
// undetermined terms.
#include "ats/fit/plan_covariance.hpp"
#include "ats/fit/units.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "ats/fit/lag.hpp"
#include "observability.hpp"
#include "prepared.hpp"
#include "term_plan.hpp"

namespace ats::fit {

using namespace detail;

namespace {

std::string power_unit(const std::string& base, int k) {
  if (k == 0) return base;
  return base + (base.empty() ? "1/degC" : "/degC") + (k > 1 ? "^" + std::to_string(k) : "");
}

// Internal (scaled) nominal parameters: β_k = b_k·T_scale^k, σ_k = s_k·T_scale^k, K1 = 1.
ParamVector internal_theta(const NominalCoefficients& nom, int n, int m, double t_scale) {
  ParamVector th{};
  th.fill(0.0);
  for (int k = 0; k <= n && k < static_cast<int>(nom.bias_g.size()); ++k)
    th[b_id(k)] = nom.bias_g[static_cast<std::size_t>(k)] * std::pow(t_scale, k);
  for (int k = 1; k <= m && k <= static_cast<int>(nom.sf_per_c.size()); ++k)
    th[s_id(k)] = nom.sf_per_c[static_cast<std::size_t>(k - 1)] * std::pow(t_scale, k);
  th[kK1] = 1.0;
  th[kK2] = nom.k2_g_per_g2;
  th[kDeltaO] = nom.delta_o_rad;
  th[kDeltaP] = nom.delta_p_rad;
  th[kH] = nom.hysteresis_g;
  th[kC] = nom.rate_coeff_g_per_c_per_min;
  th[kTau] = nom.tau_s;
  return th;
}

}  // namespace

Result<PlanCovariance> predict_plan_covariance(const std::vector<FitSample>& samples,
                                               const NominalCoefficients& nominal, const PlanNoise& noise,
                                               const FitOptions& options,
                                               const PlanCovarianceOptions& copt) {
  if (!(nominal.k1_ref_per_g > 0.0) || !std::isfinite(nominal.k1_ref_per_g))
    return std::unexpected(FitError{"nominal K1_ref must be > 0, got " + std::to_string(nominal.k1_ref_per_g)});
  if (!(noise.output_noise_ug > 0.0) || !std::isfinite(noise.output_noise_ug))
    return std::unexpected(FitError{"output noise must be > 0 µg, got " + std::to_string(noise.output_noise_ug)});
  if (!(noise.temp_noise_c >= 0.0) || !std::isfinite(noise.temp_noise_c))
    return std::unexpected(FitError{"temperature noise must be >= 0 degC, got " + std::to_string(noise.temp_noise_c)});
  const bool bic = options.order_selection == OrderSelection::bic;
  const int nmax = bic ? options.max_bias_order : options.bias_order;
  const int mmax = bic ? options.max_sf_order : options.sf_order;
  if (nmax < 0 || nmax > kMaxOrder || mmax < 0 || mmax > kMaxOrder)
    return std::unexpected(FitError{std::string(bic ? "max_bias_order/max_sf_order" : "bias_order/sf_order") + " must be within 0..5"});

  const NominalCoefficients nom = shift_reference(nominal, options.t_ref_c);
  FitOptions opt = options;
  if (!opt.nominal_k1_per_g) opt.nominal_k1_per_g = nom.k1_ref_per_g;
  FitDataset data;
  data.device_serial = "(plan)";
  data.samples = samples;
  for (auto& s : data.samples) s.output = nom.k1_ref_per_g * s.input_g;  // noise-free slope = K1_ref
  DataChecks chk;
  auto prepared = prepare(data, opt, &chk);
  if (!prepared) return std::unexpected(prepared.error());
  Prepared& p = prepared.value();

  TermPlan st = initial_term_plan(chk, opt, p.device_sensor);
  double tau = 0.0;
  if (!p.device_sensor) tau = opt.lag == LagMode::auto_fit ? nom.tau_s : (opt.lag == LagMode::fixed ? opt.tau_s : 0.0);
  set_lag(p, tau);
  const int n = nmax, m = chk.sf ? mmax : 0;
  for (int k = n + 1; k <= kMaxOrder; ++k)
    if (st.status[b_id(k)] == TermStatus::estimated) st.set(b_id(k), TermStatus::not_modelled);
  for (int k = m + 1; k <= kMaxOrder; ++k)
    if (st.status[s_id(k)] == TermStatus::estimated) st.set(s_id(k), TermStatus::not_modelled);

  ParamVector th = internal_theta(nom, n, m, p.t_scale_c);
  for (int id = 0; id < kNumParams; ++id)
    if (st.status[id] != TermStatus::estimated && id != kK1) th[id] = 0.0;  // the fit holds them at zero

  // Jacobian, per-sample noise variance.
  std::vector<int> ids;
  for (int id = 0; id < kNumParams; ++id)
    if (st.status[id] == TermStatus::estimated) ids.push_back(id);
  const int nall = static_cast<int>(ids.size());
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(p.size()), nall);
  Eigen::VectorXd var(static_cast<Eigen::Index>(p.size()));
  const double sig_g = noise.output_noise_ug / kUgPerG;
  const double sig_t = p.device_sensor ? noise.temp_noise_c : 0.0;
  double max_abs_rate = 0.0, max_abs_dtdtau = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ModelGradient g = model_gradient(p, i, th);
    for (int j = 0; j < nall; ++j) jac(static_cast<Eigen::Index>(i), j) = g.d[ids[j]];
    var[static_cast<Eigen::Index>(i)] = g.s_of_u * g.s_of_u * sig_g * sig_g + g.dy_dtemp * g.dy_dtemp * sig_t * sig_t;
    max_abs_rate = std::max(max_abs_rate, std::abs(p.rate_c_per_min[i]));
    max_abs_dtdtau = std::max(max_abs_dtdtau, std::abs(p.dtemp_dtau[i]));
  }
  const Eigen::MatrixXd info_all = jac.transpose() * jac;
  for (const auto& [id, why] : find_undetermined(info_all, ids, opt.rank_tolerance))
    st.set(id, TermStatus::undetermined, why);
  std::vector<int> keep;  // columns of jac still estimated
  for (int j = 0; j < nall; ++j)
    if (st.status[ids[j]] == TermStatus::estimated) keep.push_back(j);
  const int nf = static_cast<int>(keep.size());
  Eigen::MatrixXd jf(jac.rows(), nf);
  for (int j = 0; j < nf; ++j) jf.col(j) = jac.col(keep[j]);

  PlanCovariance out;
  out.n_samples = static_cast<int>(p.size());
  out.temperature_source = p.device_sensor ? "device_sensor" : (tau > 0.0 ? "case_lagged" : "case");
  out.t_ref_c = p.t_ref_c;
  out.temp_min_c = *std::min_element(p.temp_c.begin(), p.temp_c.end());
  out.temp_max_c = *std::max_element(p.temp_c.begin(), p.temp_c.end());
  out.bias_order = n;
  out.sf_order = m;

  // Sandwich covariance in internal units: C = A⁻¹ (JᵀVJ) A⁻¹.
  Eigen::MatrixXd cint = Eigen::MatrixXd::Zero(nf, nf);
  if (nf > 0) {
    const Eigen::MatrixXd a = jf.transpose() * jf;
    const Eigen::MatrixXd meat = jf.transpose() * var.asDiagonal() * jf;
    const Eigen::VectorXd dsc = a.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd corr = dsc.asDiagonal() * a * dsc.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(corr);
    out.condition_number = es.eigenvalues()[nf - 1] / es.eigenvalues()[0];
    // A⁻¹ through the scaled eigen-decomposition (well conditioned after the rank analysis).
    const Eigen::MatrixXd ainv_s =
        es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    const Eigen::MatrixXd ainv = dsc.asDiagonal() * ainv_s * dsc.asDiagonal();
    cint = ainv * meat * ainv;
  }
  std::array<int, kNumParams> col{};
  col.fill(-1);
  for (int j = 0; j < nf; ++j) col[ids[keep[j]]] = j;
  auto factor = [&](int id) {
    if (id >= b_id(0) && id <= b_id(kMaxOrder)) return std::pow(p.t_scale_c, -(id - b_id(0)));
    if (id >= s_id(1) && id <= s_id(kMaxOrder)) return std::pow(p.t_scale_c, -(id - s_id(1) + 1));
    if (id == kK1) return nom.k1_ref_per_g;
    return 1.0;
  };
  out.covariance.resize(nf, nf);
  for (int a = 0; a < nf; ++a) {
    out.free_names.push_back(param_name(ids[keep[a]]));
    for (int b = 0; b < nf; ++b)
      out.covariance(a, b) = cint(a, b) * factor(ids[keep[a]]) * factor(ids[keep[b]]);
  }

  // Terms in the fit's order, with the effect of 1σ at the range ends.
  const double dmin = out.temp_min_c - p.t_ref_c, dmax = out.temp_max_c - p.t_ref_c;
  auto k0_slope = [&](double dd) {
    double s = 0.0;
    for (std::size_t k = 1; k < nom.bias_g.size(); ++k) s += k * nom.bias_g[k] * std::pow(dd, static_cast<double>(k - 1));
    return std::abs(s);
  };
  auto term = [&](int id, const std::string& unit, double nominal_value, const std::string& err_unit,
                  auto err_at) {
    PredictedTerm t;
    t.name = param_name(id);
    t.unit = unit;
    t.status = st.status[id];
    t.reason = st.why[id];
    t.nominal = nominal_value;
    t.error_unit = err_unit;
    if (t.status == TermStatus::estimated && col[id] >= 0) {
      t.sigma = std::sqrt(std::max(0.0, out.covariance(col[id], col[id])));
      t.error_at_min = err_at(*t.sigma, dmin);
      t.error_at_max = err_at(*t.sigma, dmax);
    }
    out.terms.push_back(t);
  };
  auto nom_at = [](const std::vector<double>& v, int k) {
    return k < static_cast<int>(v.size()) ? v[static_cast<std::size_t>(k)] : 0.0;
  };
  for (int k = 0; k <= n; ++k)
    term(b_id(k), power_unit("g", k), nom_at(nom.bias_g, k), "ug",
         [k](double s, double dd) { return s * std::pow(std::abs(dd), k) * kUgPerG; });
  term(kK1, copt.output_unit + "/g", nom.k1_ref_per_g, "ppm",
       [&](double s, double) { return s / nom.k1_ref_per_g * kPpmPerRatio; });
  if (chk.sf)
    for (int k = 1; k <= m; ++k)
      term(s_id(k), power_unit("", k), nom_at(nom.sf_per_c, k - 1), "ppm",
           [k](double s, double dd) { return s * std::pow(std::abs(dd), k) * kPpmPerRatio; });
  const auto flat = [](double s, double) { return s * kUgPerG; };
  term(kK2, "g/g^2", nom.k2_g_per_g2, "ug", flat);
  term(kDeltaO, "rad", nom.delta_o_rad, "ug", flat);
  term(kDeltaP, "rad", nom.delta_p_rad, "ug", flat);
  term(kH, "g", nom.hysteresis_g, "ug", flat);
  term(kC, "g/(degC/min)", nom.rate_coeff_g_per_c_per_min, "ug",
       [&](double s, double) { return s * max_abs_rate * kUgPerG; });
  term(kTau, "s", tau, "ug", [&](double s, double dd) { return s * max_abs_dtdtau * k0_slope(dd) * kUgPerG; });

  // Strongly correlated pairs.
  for (int a = 0; a < nf; ++a)
    for (int b = a + 1; b < nf; ++b) {
      const double r = cint(a, b) / std::sqrt(cint(a, a) * cint(b, b));
      if (std::abs(r) > copt.correlation_threshold) out.correlated.push_back({out.free_names[a], out.free_names[b], r});
    }
  std::sort(out.correlated.begin(), out.correlated.end(),
            [](const CorrelatedPair& x, const CorrelatedPair& y) { return std::abs(x.correlation) > std::abs(y.correlation); });

  // Compensation residual: δa = −δK0(T) − a·δK1(T)/K1(T), gradient over the estimated terms.
  out.compensation_determined = true;
  auto need = [&](int id) {
    if (st.status[id] == TermStatus::estimated) return;
    out.compensation_determined = false;
    out.compensation_note += (out.compensation_note.empty() ? "" : "; ") + param_name(id) + " " +
                             (st.why[id].empty() ? "not estimated" : st.why[id]);
  };
  for (int k = 0; k <= n; ++k) need(b_id(k));
  need(kK1);
  for (int k = 1; k <= m; ++k) need(s_id(k));
  const std::vector<double> accel_g = chk.sf ? std::vector<double>{1.0, -1.0} : std::vector<double>{0.0};
  const int grid = std::max(2, copt.residual_grid_points);
  double ss = 0.0;
  int count = 0;
  for (int gi = 0; gi < grid; ++gi) {
    const double temp = out.temp_min_c + (out.temp_max_c - out.temp_min_c) * gi / (grid - 1);
    const double u = (temp - p.t_ref_c) / p.t_scale_c;
    double s_u = 1.0;
    for (int k = 1; k <= m; ++k) s_u += th[s_id(k)] * std::pow(u, k);
    double worst = 0.0;
    for (double a : accel_g) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(nf);
      for (int k = 0; k <= n; ++k)
        if (col[b_id(k)] >= 0) g[col[b_id(k)]] = std::pow(u, k);
      if (col[kK1] >= 0) g[col[kK1]] = a;
      for (int k = 1; k <= m; ++k)
        if (col[s_id(k)] >= 0) g[col[s_id(k)]] = a * std::pow(u, k) / s_u;
      const double v = g.dot(cint * g);
      ss += v;
      ++count;
      worst = std::max(worst, std::sqrt(std::max(0.0, v)) * kUgPerG);
    }
    out.residual_temp_c.push_back(temp);
    out.residual_sigma_ug.push_back(worst);
    out.residual_max_ug = std::max(out.residual_max_ug, worst);
  }
  out.residual_rms_ug = std::sqrt(ss / count) * kUgPerG;
  return out;
}

}  // namespace ats::fit
