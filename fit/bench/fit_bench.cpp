// fit_bench — 1 M samples, order-4 bias + order-4 scale factor, case temperature lagged by τ.
//
// Cases, all on the same simulated data (±1 g alternating, τ = 600 s, 5 µg noise):
//   ceres_lag_free    fit_thermal_model with τ fitted (variable projection, fit/src/tau_search.hpp)
//   ceres_tau_fixed   fit_thermal_model with τ fixed (compressed least squares, Ceres + covariance)
//   eigen_dense_ls    baseline: lag + design matrix [u^0..4, a_i·u^0..4] + Eigen HouseholderQR
//   numpy_polyfit     /usr/bin/python3 fit/bench/polyfit_baseline.py on the same data (temp file)
//   scipy_lag_fit     /usr/bin/python3 fit/bench/scipy_lag_fit.py: the same model with τ fitted by
//                     scipy.optimize (the pipeline a numpy user would write)
//   cv_50_runs        one device over 50 runs of 30 k samples, τ fitted, orders by leave-one-run-out
//                     cross-validation (issue #20 "Scale")
// Prints wall times, the ratios to eigen_dense_ls (targets: τ fixed ≤ 2, τ fitted ≤ 3) and the
// speed-up of ceres_lag_free over scipy_lag_fit (target ≥ 10).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <unistd.h>

#include "ats/fit/lag.hpp"
#include "ats/fit/thermal_fit.hpp"

namespace {

using ats::fit::FitDataset;
using ats::fit::FitOptions;

constexpr std::size_t kSamples = 1'000'000;
constexpr double kTauS = 600.0, kTRefC = 25.0;
constexpr double kRunLengthS = 18600.0;  // soak 20, ramp to 70 at 1 °C/min, soak, to −40, soak, to 20

double case_temp(double t) {  // same profile as the tests (fit_sim.hpp defaults)
  const double r = 1.0 / 60.0;
  if (t < 1800) return 20;
  if (t < 4800) return 20 + r * (t - 1800);
  if (t < 6600) return 70;
  if (t < 13200) return 70 - r * (t - 6600);
  if (t < 15000) return -40;
  if (t < 18600) return -40 + r * (t - 15000);
  return 20;
}

// One run of n samples over the profile, appended to out (run_index run).
void append_run(FitDataset& out, std::size_t n, int run, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 5e-6);
  const double b[] = {1e-3, 20e-6, 0.08e-6, 1e-9, 1e-11};
  const double s[] = {150e-6, 0.4e-6, 2e-9, 1e-11};
  std::vector<double> t(n), c(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = kRunLengthS * static_cast<double>(i) / static_cast<double>(n);
    c[i] = case_temp(t[i]);
  }
  const auto lag = ats::fit::lag_temperature(t, c, kTauS);
  for (std::size_t i = 0; i < n; ++i) {
    ats::fit::FitSample x;
    x.run_index = run;
    x.time_s = t[i];
    x.case_temp_c = c[i];
    x.input_g = i % 2 ? -1.0 : 1.0;
    const double d = lag.temp_c[i] - kTRefC;
    double k0 = 0, sf = 0, p = 1;
    for (double bk : b) k0 += bk * p, p *= d;
    p = d;
    for (double sk : s) sf += sk * p, p *= d;
    x.output = 1.3 * (1 + sf) * (k0 + x.input_g) + 1.3 * noise(rng);
    out.samples.push_back(x);
  }
}

const FitDataset& data() {
  static const FitDataset d = [] {
    FitDataset out;
    out.device_serial = "BENCH-1";
    std::mt19937_64 rng(2026);
    out.samples.reserve(kSamples);
    append_run(out, kSamples, 0, rng);
    return out;
  }();
  return d;
}

constexpr int kCvRuns = 50;
constexpr std::size_t kCvRunSamples = 30'000;

FitOptions options(bool tau_free) {
  FitOptions o = ats::fit::with_fixed_orders({}, 4, 4);
  o.t_ref_c = kTRefC;
  o.hysteresis = false;
  o.lag = tau_free ? ats::fit::LagMode::auto_fit : ats::fit::LagMode::fixed;
  o.tau_s = kTauS;
  return o;
}

double g_ceres_lag_s = 0, g_ceres_fixed_s = 0, g_eigen_s = 0, g_numpy_s = 0, g_scipy_s = 0, g_cv_s = 0;
std::string g_scipy_line, g_cv_line;
double g_tau_fit = 0, g_tau_sigma = 0, g_b0_fixed = 0, g_b0_eigen = 0;
std::string g_numpy_line;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void keep_min(double& slot, double v) { slot = slot == 0 ? v : std::min(slot, v); }

/// Times the Ceres fit of the bench data (τ free or fixed), keeping the fastest pass in
/// `fastest_s`, and hands each result to `use`.
template <class Use>
void time_ceres_fit(benchmark::State& st, bool tau_free, double& fastest_s, Use use) {
  const auto& d = data();
  for (auto _ : st) {
    const double t0 = now_s();
    auto r = ats::fit::fit_thermal_model(d, options(tau_free));
    keep_min(fastest_s, now_s() - t0);
    if (!r) st.SkipWithError(r.error().message.c_str());
    else use(r.value());
  }
}

void BM_CeresLagFree(benchmark::State& st) {
  time_ceres_fit(st, true, g_ceres_lag_s, [](const ats::fit::FitResult& f) {
    if (!f.tau_s.value) return;
    g_tau_fit = *f.tau_s.value;
    g_tau_sigma = f.tau_s.sigma.value_or(NAN);
  });
}

void BM_CeresTauFixed(benchmark::State& st) {
  time_ceres_fit(st, false, g_ceres_fixed_s, [](const ats::fit::FitResult& f) { g_b0_fixed = *f.bias[0].value; });
}

// Linear sub-problem: y = Σ p_j u^j + a_i·Σ q_k u^k (u = d / 45 °C), Householder QR.
void BM_EigenDenseLs(benchmark::State& st) {
  const auto& d = data();
  for (auto _ : st) {
    const double t0 = now_s();
    std::vector<double> t(kSamples), c(kSamples);
    for (std::size_t i = 0; i < kSamples; ++i) t[i] = d.samples[i].time_s, c[i] = d.samples[i].case_temp_c;
    const auto lag = ats::fit::lag_temperature(t, c, kTauS);
    Eigen::MatrixXd a(kSamples, 10);
    Eigen::VectorXd y(kSamples);
    for (std::size_t i = 0; i < kSamples; ++i) {
      const double u = (lag.temp_c[i] - kTRefC) / 45.0, ai = d.samples[i].input_g;
      double p = 1;
      for (int k = 0; k < 5; ++k, p *= u) {
        a(static_cast<Eigen::Index>(i), k) = p;
        a(static_cast<Eigen::Index>(i), 5 + k) = ai * p;
      }
      y[static_cast<Eigen::Index>(i)] = d.samples[i].output;
    }
    const Eigen::VectorXd x = a.householderQr().solve(y);
    benchmark::DoNotOptimize(x.data());
    keep_min(g_eigen_s, now_s() - t0);
    g_b0_eigen = x[0] / x[5];
  }
}

// The bench data as float64 records (time_s, output, input_g, case_temp_c) in a temp file.
std::string write_records() {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/ats_fit_bench_" + std::to_string(::getpid()) + ".f64";
  const auto& d = data();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    for (const auto& x : d.samples) {
      const double rec[4] = {x.time_s, x.output, x.input_g, x.case_temp_c};
      std::fwrite(rec, sizeof rec, 1, f);
    }
    std::fclose(f);
  }
  return path;
}

// Runs cmd, returns its stdout; wall seconds into `slot` (minimum); false when it failed.
bool run_python(const std::string& cmd, double& slot, std::string& line) {
  const double t0 = now_s();
  std::FILE* p = ::popen(cmd.c_str(), "r");
  char buf[512] = {};
  line.clear();
  while (p && std::fgets(buf, sizeof buf, p)) line += buf;
  const int rc = p ? ::pclose(p) : -1;
  keep_min(slot, now_s() - t0);
  return rc == 0;
}

void BM_NumpyPolyfit(benchmark::State& st) {
  const std::string path = write_records();
  const std::string cmd = "/usr/bin/python3 " ATS_SOURCE_DIR "/fit/bench/polyfit_baseline.py " + path + " " +
                          std::to_string(kTauS) + " " + std::to_string(kTRefC) + " 4";
  for (auto _ : st)
    if (!run_python(cmd, g_numpy_s, g_numpy_line)) st.SkipWithError("polyfit_baseline.py failed (python3-numpy installed?)");
  std::remove(path.c_str());
}

void BM_ScipyLagFit(benchmark::State& st) {
  const std::string path = write_records();
  const FitOptions o = options(true);
  const std::string cmd = "/usr/bin/python3 " ATS_SOURCE_DIR "/fit/bench/scipy_lag_fit.py " + path + " " +
                          std::to_string(kTRefC) + " 4 4 " + std::to_string(o.tau_min_s) + " " + std::to_string(o.tau_max_s);
  for (auto _ : st)
    if (!run_python(cmd, g_scipy_s, g_scipy_line)) st.SkipWithError("scipy_lag_fit.py failed (python3-scipy installed?)");
  std::remove(path.c_str());
}

void BM_CvFiftyRuns(benchmark::State& st) {
  static const FitDataset d = [] {
    FitDataset out;
    out.device_serial = "BENCH-CV";
    std::mt19937_64 rng(2027);
    out.samples.reserve(kCvRuns * kCvRunSamples);
    for (int r = 0; r < kCvRuns; ++r) append_run(out, kCvRunSamples, r, rng);
    return out;
  }();
  FitOptions o;
  o.t_ref_c = kTRefC;
  o.order_selection = ats::fit::OrderSelection::cross_validation;
  o.hysteresis = false;
  for (auto _ : st) {
    const double t0 = now_s();
    auto r = ats::fit::fit_thermal_model(d, o);
    keep_min(g_cv_s, now_s() - t0);
    if (!r) {
      st.SkipWithError(r.error().message.c_str());
      continue;
    }
    char buf[256];
    std::snprintf(buf, sizeof buf, "orders n = %d, m = %d (of %zu candidates), tau = %.3f s", r.value().bias_order,
                  r.value().sf_order, r.value().order_candidates.size(), r.value().tau_s.value.value_or(NAN));
    g_cv_line = buf;
  }
}

}  // namespace

BENCHMARK(BM_EigenDenseLs)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CeresTauFixed)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CeresLagFree)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NumpyPolyfit)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScipyLagFit)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvFiftyRuns)->Iterations(1)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  data();  // generate outside the timings
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nfit_bench: %zu samples, bias order 4 + scale-factor order 4, lag tau = %.0f s (min wall time)\n",
              kSamples, kTauS);
  std::printf("  eigen_dense_ls (baseline, linear sub-problem) : %8.3f s   b0 = %.6e g\n", g_eigen_s, g_b0_eigen);
  std::printf("  ceres_tau_fixed (full fit + covariance)       : %8.3f s   b0 = %.6e g\n", g_ceres_fixed_s, g_b0_fixed);
  std::printf("  ratio ceres_tau_fixed / eigen_dense_ls        : %8.2f   (target <= 2)\n",
              g_eigen_s > 0 ? g_ceres_fixed_s / g_eigen_s : NAN);
  std::printf("  ceres_lag_free (tau fitted, variable projection): %6.3f s   tau = %.4f +- %.4f s\n", g_ceres_lag_s,
              g_tau_fit, g_tau_sigma);
  std::printf("  ratio ceres_lag_free / eigen_dense_ls         : %8.2f   (target <= 3)\n",
              g_eigen_s > 0 ? g_ceres_lag_s / g_eigen_s : NAN);
  std::printf("  scipy_lag_fit pipeline (tau fitted, wall)     : %8.3f s   speed-up of ceres_lag_free %.1f x (target >= 10)\n    %s",
              g_scipy_s, g_ceres_lag_s > 0 ? g_scipy_s / g_ceres_lag_s : NAN, g_scipy_line.c_str());
  std::printf("  cv_50_runs (%d runs x %zu samples, tau fitted, CV orders): %.3f s, %.1f x eigen_dense_ls of 1 M; %s\n",
              kCvRuns, kCvRunSamples, g_cv_s, g_eigen_s > 0 ? g_cv_s / g_eigen_s : NAN, g_cv_line.c_str());
  std::printf("  numpy_polyfit pipeline (python3, wall)        : %8.3f s   ratio to baseline %.1f\n    %s",
              g_numpy_s, g_eigen_s > 0 ? g_numpy_s / g_eigen_s : NAN, g_numpy_line.c_str());
  return 0;
}
