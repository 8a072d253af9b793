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

// The distinct values of v, ascending (the a_i of a run take a few values: collect them first).
std::vector<double> sorted_distinct(const std::vector<double>& v) {
  constexpr std::size_t kFewValues = 64;
  std::vector<double> out;
  for (double x : v) {
    if (std::find(out.begin(), out.end(), x) != out.end()) continue;
    if (out.size() == kFewValues) {  // many values: sort them all
      out = v;
      break;
    }
    out.push_back(x);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Rate window of every sample: first index with t ≥ t_i − w, last with t ≤ t_i + w, in its run.
void set_windows(Prepared& p) {
  p.win_lo.resize(p.size());
  p.win_hi.resize(p.size());
  const double w = p.rate_window_s;
  for (const auto& [b, e] : p.runs) {
    std::size_t lo = b, hi = b;
    for (std::size_t i = b; i < e; ++i) {
      while (p.time_s[lo] < p.time_s[i] - w) ++lo;
      if (hi < i) hi = i;
      while (hi + 1 < e && p.time_s[hi + 1] <= p.time_s[i] + w) ++hi;
      p.win_lo[i] = lo;
      p.win_hi[i] = hi;
    }
  }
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
  p.rate_window_s = opt.rate_window_s;
  p.rate_deadband_c_per_min = opt.rate_deadband_c_per_min;
  p.src_index.resize(s.size());
  std::iota(p.src_index.begin(), p.src_index.end(), std::size_t{0});
  const auto before = [&](std::size_t a, std::size_t b) {
    if (s[a].run_index != s[b].run_index) return s[a].run_index < s[b].run_index;
    return s[a].time_s < s[b].time_s;
  };
  if (!std::is_sorted(p.src_index.begin(), p.src_index.end(), before))
    std::stable_sort(p.src_index.begin(), p.src_index.end(), before);
  const std::size_t n = s.size();
  for (auto* v : {&p.time_s, &p.y, &p.ai, &p.ap, &p.ao, &p.case_c, &p.temp_c, &p.dtemp_dtau, &p.branch,
                  &p.rate_c_per_min})
    v->resize(n);
  p.run.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const FitSample& x = s[p.src_index[i]];
    p.time_s[i] = x.time_s;
    p.y[i] = x.output;
    p.ai[i] = x.input_g;
    p.ap[i] = x.pendulous_g;
    p.ao[i] = x.output_axis_g;
    p.case_c[i] = x.case_temp_c;
    p.temp_c[i] = all_device ? *x.device_temp_c : x.case_temp_c;
    p.run[i] = x.run_index;
    if (i == 0 || p.run[i] != p.run[i - 1]) p.runs.push_back({i, i});
    p.runs.back().second = i + 1;
  }
  set_windows(p);
  set_rate_and_branch(p);  // of the temperature as read (τ = 0): the data checks below
  const std::vector<double>& source_c = p.temp_c;
  double tmax = 0.0, tmin = source_c[0], tmx = source_c[0];
  for (double t : source_c) {
    tmax = std::max(tmax, std::abs(t - opt.t_ref_c));
    tmin = std::min(tmin, t);
    tmx = std::max(tmx, t);
  }
  p.t_scale_c = tmax > 1e-6 ? tmax : 1.0;

  DataChecks c;
  const std::vector<double> levels = sorted_distinct(p.ai);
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
  if (p.device_sensor) return;  // the sensor is the element: never lagged, ∂T/∂τ = 0
  p.tau_s = tau_s > 0.0 ? tau_s : 0.0;
  for (const auto& [b, e] : p.runs) {
    const std::size_t len = e - b;
    lag_temperature(std::span<const double>(p.time_s.data() + b, len), std::span<const double>(p.case_c.data() + b, len),
                    p.tau_s, std::span<double>(p.temp_c.data() + b, len), std::span<double>(p.dtemp_dtau.data() + b, len));
  }
  set_rate_and_branch(p);
}

void set_rate_and_branch(Prepared& p) {
  const double db = p.rate_deadband_c_per_min;
  const auto side = [&](std::size_t from, std::size_t to) {  // rate from `from` to `to`, °C/min; NaN: no span
    const double dt = p.time_s[to] - p.time_s[from];
    return dt > 0.0 ? (p.temp_c[to] - p.temp_c[from]) / dt * 60.0 : NAN;
  };
  const auto sign_beyond = [&](double r) { return r > db ? 1.0 : (r < -db ? -1.0 : 0.0); };
  const bool lagged = !p.device_sensor && p.tau_s > 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t lo = p.win_lo[i], hi = p.win_hi[i];
    const double central = side(lo, hi);
    p.rate_c_per_min[i] = std::isnan(central) ? 0.0 : central;
    if (lagged) {  // the lag's own rate dT/dt = (T_case − T)/τ at the sample
      p.branch[i] = sign_beyond((p.case_c[i] - p.temp_c[i]) / p.tau_s * 60.0);
      continue;
    }
    const double back = side(lo, i), fwd = side(i, hi);
    double b = 0.0;
    if (std::isnan(back)) b = std::isnan(fwd) ? 0.0 : sign_beyond(fwd);
    else if (std::isnan(fwd)) b = sign_beyond(back);
    else if (sign_beyond(back) == sign_beyond(fwd)) b = sign_beyond(back);
    p.branch[i] = b;
  }
}

double drate_dtau(const Prepared& p, std::size_t i) {
  const std::size_t lo = p.win_lo[i], hi = p.win_hi[i];
  const double dt = p.time_s[hi] - p.time_s[lo];
  return dt > 0.0 ? (p.dtemp_dtau[hi] - p.dtemp_dtau[lo]) / dt * 60.0 : 0.0;
}

Prepared subset(const Prepared& p, const std::vector<bool>& keep) {
  Prepared t;
  t.device_sensor = p.device_sensor;
  t.tau_s = p.tau_s;
  t.t_ref_c = p.t_ref_c;
  t.t_scale_c = p.t_scale_c;
  t.k1_scale = p.k1_scale;
  t.rate_window_s = p.rate_window_s;
  t.rate_deadband_c_per_min = p.rate_deadband_c_per_min;
  for (const auto& [b, e] : p.runs) {
    const std::size_t at = t.size();
    for (std::size_t i = b; i < e; ++i) {
      if (!keep[i]) continue;
      t.src_index.push_back(p.src_index[i]);
      for (auto [to, from] : {std::pair{&t.time_s, &p.time_s}, {&t.y, &p.y}, {&t.ai, &p.ai}, {&t.ap, &p.ap},
                              {&t.ao, &p.ao}, {&t.case_c, &p.case_c}, {&t.temp_c, &p.temp_c},
                              {&t.dtemp_dtau, &p.dtemp_dtau}, {&t.branch, &p.branch},
                              {&t.rate_c_per_min, &p.rate_c_per_min}})
        to->push_back((*from)[i]);
      t.run.push_back(p.run[i]);
    }
    if (t.size() > at) t.runs.push_back({at, t.size()});
  }
  set_windows(t);
  return t;
}

Compressed compress(const Prepared& p, const FeatureSet& fs, const std::vector<double>* tau_column) {
  const Offsets o = offsets(fs);
  const int f = o.total + (tau_column ? 1 : 0);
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
      if (tau_column) row[o.total] = (*tau_column)[i];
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
  out.lag_column = tau_column != nullptr;
  out.tau0_s = p.tau_s;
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

namespace {
// B(u), B′(u), S(u), S′(u) of the internal parametrisation (param_layout.hpp).
struct PolyParts {
  double b = 0.0, db = 0.0, s = 1.0, ds = 0.0;
};
PolyParts poly_parts(const ParamVector& th, double u) {
  PolyParts q;
  q.b = th[b_id(kMaxOrder)];
  q.s = th[s_id(kMaxOrder)];
  for (int k = kMaxOrder - 1; k >= 0; --k) {
    q.db = q.db * u + q.b;
    q.b = q.b * u + th[b_id(k)];
  }
  for (int k = kMaxOrder - 1; k >= 1; --k) {
    q.ds = q.ds * u + q.s;
    q.s = q.s * u + th[s_id(k)];
  }
  q.ds = q.ds * u + q.s;  // S = 1 + u·(σ1 + u·(σ2 + …)): S′ = d/du of u·s(u)
  q.s = 1.0 + q.s * u;
  return q;
}

double accel_terms(const Prepared& p, std::size_t i, const ParamVector& th, double b) {
  return b + p.ai[i] + th[kK2] * p.ai[i] * p.ai[i] + th[kDeltaO] * p.ap[i] - th[kDeltaP] * p.ao[i];
}
}  // namespace

// y = K1·(S(u)·A + h·branch + c·rate),  A = B(u) + a_i + K2·a_i² + δo·a_p − δp·a_o
ModelGradient model_gradient(const Prepared& p, std::size_t i, const ParamVector& th) {
  const double u = (p.temp_c[i] - p.t_ref_c) / p.t_scale_c;
  const PolyParts q = poly_parts(th, u);
  const double k1 = th[kK1];
  const double a = accel_terms(p, i, th, q.b);
  ModelGradient g;
  ParamVector& d = g.d;
  double pw = 1.0;
  for (int k = 0; k <= kMaxOrder; ++k, pw *= u) {
    d[b_id(k)] = k1 * q.s * pw;
    if (k > 0) d[s_id(k)] = k1 * pw * a;
  }
  const double hyst = th[kH] * p.branch[i] + th[kC] * p.rate_c_per_min[i];
  d[kK1] = q.s * a + hyst;
  d[kK2] = k1 * q.s * p.ai[i] * p.ai[i];
  d[kDeltaO] = k1 * q.s * p.ap[i];
  d[kDeltaP] = -k1 * q.s * p.ao[i];
  d[kH] = k1 * p.branch[i];
  d[kC] = k1 * p.rate_c_per_min[i];
  g.dy_dtemp = k1 * (q.ds * a + q.s * q.db) / p.t_scale_c;
  d[kTau] = g.dy_dtemp * p.dtemp_dtau[i] + k1 * th[kC] * drate_dtau(p, i);
  g.value = k1 * (q.s * a + hyst);
  g.s_of_u = q.s;
  return g;
}

std::vector<double> tau_column(const Prepared& p, const ParamVector& th) {
  std::vector<double> j(p.size());
  const double k1 = th[kK1];
  for (std::size_t i = 0; i < p.size(); ++i) {
    const PolyParts q = poly_parts(th, (p.temp_c[i] - p.t_ref_c) / p.t_scale_c);
    const double dy_dtemp = k1 * (q.ds * accel_terms(p, i, th, q.b) + q.s * q.db) / p.t_scale_c;
    j[i] = dy_dtemp * p.dtemp_dtau[i] + (th[kC] != 0.0 ? k1 * th[kC] * drate_dtau(p, i) : 0.0);
  }
  return j;
}

}  // namespace ats::fit::detail
