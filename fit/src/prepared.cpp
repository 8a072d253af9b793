#include "prepared.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "ats/fit/lag.hpp"

namespace ats::fit::detail {

namespace {
// Two orientations must be at least this far apart in a_i to separate K1 from K0.
constexpr double kMinInputSpanG = 0.5;
// a_i values closer than this count as one orientation (positioner repeatability).
constexpr double kOrientationTolG = 0.02;
// δo / δp need the cross-axis acceleration to vary by at least this (std, g).
constexpr double kMinCrossAxisStdG = 0.05;
// Temperature-dependent terms need at least this span of model temperature.
constexpr double kMinTempSpanC = 0.5;
// Eigenvalues of the scaled Gram matrix below this × the largest are dropped (round-off).
constexpr double kGramRankTol = 1e-14;

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Offsets of the feature groups in a FeatureSet.
struct Offsets {
  int g1, k2, dlo, dlp, br, rate, total;
};
Offsets offsets(const FeatureSet& fs) {
  Offsets o{};
  int at = fs.j_max + 1;
  o.g1 = at;
  at += fs.m_max + 1;
  o.k2 = fs.k2 ? at : -1;
  at += fs.k2 ? fs.m_max + 1 : 0;
  o.dlo = fs.delta_o ? at : -1;
  at += fs.delta_o ? fs.m_max + 1 : 0;
  o.dlp = fs.delta_p ? at : -1;
  at += fs.delta_p ? fs.m_max + 1 : 0;
  o.br = fs.branch ? at++ : -1;
  o.rate = fs.rate ? at++ : -1;
  o.total = at;
  return o;
}

// Column j of the result: Legendre coefficients of u^j (j = 0..deg).
Eigen::MatrixXd monomial_to_legendre(int deg) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(deg + 1, deg + 1);
  m(0, 0) = 1.0;
  for (int j = 0; j < deg; ++j) {  // u·P_k = ((k+1)P_{k+1} + k·P_{k−1})/(2k+1)
    for (int k = 0; k <= j; ++k) {
      const double a = m(k, j);
      if (a == 0.0) continue;
      m(k + 1, j + 1) += a * (k + 1) / (2.0 * k + 1.0);
      if (k > 0) m(k - 1, j + 1) += a * k / (2.0 * k + 1.0);
    }
  }
  return m;
}

void legendre(double u, int deg, double* out) {
  out[0] = 1.0;
  if (deg >= 1) out[1] = u;
  for (int k = 1; k < deg; ++k) out[k + 1] = ((2.0 * k + 1.0) * u * out[k] - k * out[k - 1]) / (k + 1.0);
}
}  // namespace

Result<Prepared> prepare(const FitDataset& data, const FitOptions& opt, DataChecks* checks) {
  const auto& s = data.samples;
  if (s.size() < 8)
    return std::unexpected(FitError{"device " + data.device_serial + ": " + std::to_string(s.size()) +
                                    " samples, expected at least 8"});
  bool all_device = true;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto bad = [&](const char* field) {
      return std::unexpected(FitError{"device " + data.device_serial + ": sample " + std::to_string(i) + " (run " +
                                      std::to_string(s[i].run_index) + "): " + field + " is not finite"});
    };
    if (!std::isfinite(s[i].time_s)) return bad("time_s");
    if (!std::isfinite(s[i].output)) return bad("output");
    if (!std::isfinite(s[i].input_g)) return bad("input_g");
    if (!std::isfinite(s[i].pendulous_g)) return bad("pendulous_g");
    if (!std::isfinite(s[i].output_axis_g)) return bad("output_axis_g");
    if (!std::isfinite(s[i].case_temp_c)) return bad("case_temp_c");
    if (s[i].device_temp_c && !std::isfinite(*s[i].device_temp_c)) return bad("device_temp_c");
    all_device = all_device && s[i].device_temp_c.has_value();
  }
  Prepared p;
  p.t_ref_c = opt.t_ref_c;
  p.device_sensor = all_device;
  p.src_index.resize(s.size());
  std::iota(p.src_index.begin(), p.src_index.end(), std::size_t{0});
  std::stable_sort(p.src_index.begin(), p.src_index.end(), [&](std::size_t a, std::size_t b) {
    if (s[a].run_index != s[b].run_index) return s[a].run_index < s[b].run_index;
    return s[a].time_s < s[b].time_s;
  });
  const std::size_t n = s.size();
  for (auto* v : {&p.time_s, &p.y, &p.ai, &p.ap, &p.ao, &p.case_c, &p.temp_c, &p.branch,
                  &p.rate_c_per_min})
    v->resize(n);
  p.run.resize(n);
  std::vector<double> source_c(n);
  for (std::size_t i = 0; i < n; ++i) {
    const FitSample& x = s[p.src_index[i]];
    p.time_s[i] = x.time_s;
    p.y[i] = x.output;
    p.ai[i] = x.input_g;
    p.ap[i] = x.pendulous_g;
    p.ao[i] = x.output_axis_g;
    p.case_c[i] = x.case_temp_c;
    p.run[i] = x.run_index;
    source_c[i] = all_device ? *x.device_temp_c : x.case_temp_c;
    if (i == 0 || p.run[i] != p.run[i - 1]) p.runs.push_back({i, i});
    p.runs.back().second = i + 1;
  }
  p.temp_c = source_c;
  // rate: central difference of the source temperature over ±rate_window_s, °C/min.
  for (const auto& [b, e] : p.runs) {
    std::size_t lo = b, hi = b;
    for (std::size_t i = b; i < e; ++i) {
      while (p.time_s[lo] < p.time_s[i] - opt.rate_window_s) ++lo;
      if (hi < i) hi = i;
      while (hi + 1 < e && p.time_s[hi + 1] <= p.time_s[i] + opt.rate_window_s) ++hi;
      const double dt = p.time_s[hi] - p.time_s[lo];
      p.rate_c_per_min[i] = dt > 0.0 ? (source_c[hi] - source_c[lo]) / dt * 60.0 : 0.0;
      const double r = p.rate_c_per_min[i];
      p.branch[i] = r > opt.rate_deadband_c_per_min ? 1.0 : (r < -opt.rate_deadband_c_per_min ? -1.0 : 0.0);
    }
  }
  double tmax = 0.0, tmin = source_c[0], tmx = source_c[0];
  for (double t : source_c) {
    tmax = std::max(tmax, std::abs(t - opt.t_ref_c));
    tmin = std::min(tmin, t);
    tmx = std::max(tmx, t);
  }
  p.t_scale_c = tmax > 1e-6 ? tmax : 1.0;

  DataChecks c;
  std::vector<double> levels = p.ai;
  std::sort(levels.begin(), levels.end());
  int nlev = 0;
  double last = -1e300;
  for (double a : levels) {
    if (a - last > kOrientationTolG) ++nlev;
    last = a;
  }
  c.orientations = nlev;
  const double span_g = levels.back() - levels.front();
  c.sf = nlev >= 2 && span_g >= kMinInputSpanG;
  if (!c.sf)
    c.sf_why = "one orientation (a_i spans " + fmt(span_g) + " g, need two orientations ≥ " +
               fmt(kMinInputSpanG) + " g apart)";
  c.k2 = nlev >= 3;
  if (!c.k2) c.k2_why = std::to_string(nlev) + " orientation(s), K2 needs a tumble (≥ 3 a_i values)";
  c.delta_o = stddev(p.ap) >= kMinCrossAxisStdG;
  if (!c.delta_o) c.delta_o_why = "a_p does not vary (std " + fmt(stddev(p.ap)) + " g)";
  c.delta_p = stddev(p.ao) >= kMinCrossAxisStdG;
  if (!c.delta_p) c.delta_p_why = "a_o does not vary (std " + fmt(stddev(p.ao)) + " g)";
  const auto heat = std::count(p.branch.begin(), p.branch.end(), 1.0);
  const auto cool = std::count(p.branch.begin(), p.branch.end(), -1.0);
  c.hyst = heat >= opt.min_branch_samples && cool >= opt.min_branch_samples;
  if (!c.hyst)
    c.hyst_why = "needs both heating and cooling (" + std::to_string(heat) + " heating, " +
                 std::to_string(cool) + " cooling samples, need " +
                 std::to_string(opt.min_branch_samples) + " each)";
  double max_rate = 0.0;
  for (double r : p.rate_c_per_min) max_rate = std::max(max_rate, std::abs(r));
  c.tau = max_rate >= opt.min_transient_rate_c_per_min;
  if (!c.tau)
    c.tau_why = "no transient in the case temperature (max rate " + fmt(max_rate) +
                " degC/min < " + fmt(opt.min_transient_rate_c_per_min) + ")";
  c.temp_span = tmx - tmin >= kMinTempSpanC;
  if (!c.temp_span) c.span_why = "temperature span " + fmt(tmx - tmin) + " degC is too small";

  // k1_scale: slope of output on a_i (ordinary LS), or the nominal K1.
  if (c.sf) {
    const double ma = std::accumulate(p.ai.begin(), p.ai.end(), 0.0) / n;
    const double my = std::accumulate(p.y.begin(), p.y.end(), 0.0) / n;
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      sxy += (p.ai[i] - ma) * (p.y[i] - my);
      sxx += (p.ai[i] - ma) * (p.ai[i] - ma);
    }
    p.k1_scale = sxy / sxx;
    if (!std::isfinite(p.k1_scale) || p.k1_scale == 0.0)
      return std::unexpected(FitError{"device " + data.device_serial + ": output does not change with input_g"});
  } else {
    if (!opt.nominal_k1_per_g || !(*opt.nominal_k1_per_g != 0.0))
      return std::unexpected(FitError{"device " + data.device_serial + ": " + c.sf_why +
                                      "; set FitOptions::nominal_k1_per_g to fit the bias alone"});
    p.k1_scale = *opt.nominal_k1_per_g;
  }
  for (double& y : p.y) y /= p.k1_scale;
  if (checks) *checks = c;
  return p;
}

void set_lag(Prepared& p, double tau_s) {
  if (p.device_sensor) return;
  for (const auto& [b, e] : p.runs) {
    std::vector<double> t(p.time_s.begin() + b, p.time_s.begin() + e);
    std::vector<double> c(p.case_c.begin() + b, p.case_c.begin() + e);
    const auto lagged = lag_temperature(t, c, tau_s);
    std::copy(lagged.temp_c.begin(), lagged.temp_c.end(), p.temp_c.begin() + b);
  }
}

Compressed compress(const Prepared& p, const FeatureSet& fs) {
  const Offsets o = offsets(fs);
  const int f = o.total;
  const int deg = std::max(fs.j_max, fs.m_max);
  constexpr int kChunk = 1024;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(f, f);
  Eigen::VectorXd phy = Eigen::VectorXd::Zero(f);
  double yy = 0.0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> phi(kChunk, f);
  Eigen::VectorXd yc(kChunk);
  double leg[2 * kMaxOrder + 2];
  const std::size_t n = p.size();
  for (std::size_t start = 0; start < n; start += kChunk) {
    const int rows = static_cast<int>(std::min<std::size_t>(kChunk, n - start));
    for (int r = 0; r < rows; ++r) {
      const std::size_t i = start + r;
      legendre((p.temp_c[i] - p.t_ref_c) / p.t_scale_c, deg, leg);
      double* row = phi.row(r).data();
      for (int j = 0; j <= fs.j_max; ++j) row[j] = leg[j];
      for (int k = 0; k <= fs.m_max; ++k) {
        row[o.g1 + k] = p.ai[i] * leg[k];
        if (fs.k2) row[o.k2 + k] = p.ai[i] * p.ai[i] * leg[k];
        if (fs.delta_o) row[o.dlo + k] = p.ap[i] * leg[k];
        if (fs.delta_p) row[o.dlp + k] = p.ao[i] * leg[k];
      }
      if (fs.branch) row[o.br] = p.branch[i];
      if (fs.rate) row[o.rate] = p.rate_c_per_min[i];
      yc[r] = p.y[i];
    }
    const auto blk = phi.topRows(rows);
    g.selfadjointView<Eigen::Lower>().rankUpdate(blk.transpose());
    phy.noalias() += blk.transpose() * yc.head(rows);
    yy += yc.head(rows).squaredNorm();
  }
  g = g.selfadjointView<Eigen::Lower>();
  // Scaled eigen-decomposition: G = D½ V Λ V' D½, R = Λ½ V' D½, z = Λ^−½ V' D^−½ Φ'y.
  Eigen::VectorXd d = g.diagonal().cwiseMax(1e-300).cwiseSqrt();
  const Eigen::MatrixXd gs = d.cwiseInverse().asDiagonal() * g * d.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(gs);
  const Eigen::VectorXd lam = es.eigenvalues();
  const double lmax = lam.maxCoeff();
  std::vector<int> keep;
  for (int k = 0; k < f; ++k)
    if (lam[k] > kGramRankTol * lmax) keep.push_back(k);
  Compressed out;
  out.fs = fs;
  Eigen::MatrixXd rl(keep.size(), f);
  out.z.resize(static_cast<int>(keep.size()));
  const Eigen::VectorXd phys = d.cwiseInverse().asDiagonal() * phy;
  for (std::size_t r = 0; r < keep.size(); ++r) {
    const int k = keep[r];
    const Eigen::VectorXd v = es.eigenvectors().col(k);
    rl.row(static_cast<int>(r)) = std::sqrt(lam[k]) * (v.array() * d.array()).matrix().transpose();
    out.z[static_cast<int>(r)] = v.dot(phys) / std::sqrt(lam[k]);
  }
  // Map Legendre columns to monomial coefficients: Σ c_j u^j = L'·(M c).
  Eigen::MatrixXd t = Eigen::MatrixXd::Identity(f, f);
  const Eigen::MatrixXd m0 = monomial_to_legendre(fs.j_max);
  t.block(0, 0, fs.j_max + 1, fs.j_max + 1) = m0;
  const Eigen::MatrixXd m1 = monomial_to_legendre(fs.m_max);
  for (int off : {o.g1, o.k2, o.dlo, o.dlp})
    if (off >= 0) t.block(off, off, fs.m_max + 1, fs.m_max + 1) = m1;
  out.r = rl * t;
  out.ssr_const = std::max(0.0, yy - out.z.squaredNorm());
  return out;
}

LinearStart linear_start(const Compressed& c, int n, int m, bool sf_free, const FeatureSet& used) {
  const Offsets o = offsets(c.fs);
  std::vector<int> cols;
  const int jn = sf_free ? n + m : n;
  for (int j = 0; j <= jn; ++j) cols.push_back(j);
  if (sf_free)
    for (int k = 0; k <= m; ++k) cols.push_back(o.g1 + k);
  if (used.k2 && o.k2 >= 0) cols.push_back(o.k2);
  if (used.delta_o && o.dlo >= 0) cols.push_back(o.dlo);
  if (used.delta_p && o.dlp >= 0) cols.push_back(o.dlp);
  if (used.branch && o.br >= 0) cols.push_back(o.br);
  if (used.rate && o.rate >= 0) cols.push_back(o.rate);
  Eigen::MatrixXd a(c.r.rows(), static_cast<int>(cols.size()));
  for (std::size_t j = 0; j < cols.size(); ++j) a.col(static_cast<int>(j)) = c.r.col(cols[j]);
  Eigen::VectorXd rhs = c.z;
  if (!sf_free) rhs -= c.r.col(o.g1);  // K1 = 1 (nominal): a_i term is known
  const Eigen::VectorXd x = a.completeOrthogonalDecomposition().solve(rhs);
  LinearStart out;
  out.ssr = (a * x - rhs).squaredNorm() + c.ssr_const;
  std::vector<double> coef(static_cast<std::size_t>(o.total), 0.0);
  for (std::size_t j = 0; j < cols.size(); ++j) coef[static_cast<std::size_t>(cols[j])] = x[static_cast<int>(j)];
  ParamVector& th = out.theta;
  th.fill(0.0);
  const double k1 = sf_free && std::abs(coef[o.g1]) > 0.0 ? coef[o.g1] : 1.0;
  th[kK1] = k1;
  if (sf_free)
    for (int k = 1; k <= m; ++k) th[s_id(k)] = coef[o.g1 + k] / k1;
  for (int j = 0; j <= n; ++j) {  // B = P/S truncated: β_j = P_j/K1 − Σ σ_k β_{j−k}
    double b = coef[j] / k1;
    for (int k = 1; k <= std::min(j, m); ++k) b -= th[s_id(k)] * th[b_id(j - k)];
    th[b_id(j)] = b;
  }
  if (used.k2 && o.k2 >= 0) th[kK2] = coef[o.k2] / k1;
  if (used.delta_o && o.dlo >= 0) th[kDeltaO] = coef[o.dlo] / k1;
  if (used.delta_p && o.dlp >= 0) th[kDeltaP] = -coef[o.dlp] / k1;
  if (used.branch && o.br >= 0) th[kH] = coef[o.br] / k1;
  if (used.rate && o.rate >= 0) th[kC] = coef[o.rate] / k1;
  return out;
}

double model_scaled(const Prepared& p, std::size_t i, const ParamVector& th, double temp_c,
                    double* s_of_u) {
  const double u = (temp_c - p.t_ref_c) / p.t_scale_c;
  double b = 0.0, s = 0.0;
  for (int k = kMaxOrder; k >= 0; --k) b = b * u + th[b_id(k)];
  for (int k = kMaxOrder; k >= 1; --k) s = (s + th[s_id(k)]) * u;
  s += 1.0;
  if (s_of_u) *s_of_u = s;
  const double a = b + p.ai[i] + th[kK2] * p.ai[i] * p.ai[i] + th[kDeltaO] * p.ap[i] -
                   th[kDeltaP] * p.ao[i];
  return th[kK1] * (s * a + th[kH] * p.branch[i] + th[kC] * p.rate_c_per_min[i]);
}

}  // namespace ats::fit::detail
