// sim_accelerometer.cpp — the DOMAIN.md instrument model with lag, hysteresis,
// noise and run-to-run training scatter (equations in the header).
#include "ats/station/sim/sim_accelerometer.hpp"

#include <cmath>
#include <stdexcept>

namespace ats::station {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

enum Stream : std::uint64_t { kBiasScatter = 1, kSfScatter = 2, kBiasWalk = 3, kSfWalk = 4, kNoise = 5 };

// Keeps a run seed's mixing apart from the device seed's (any odd 64-bit constant).
constexpr std::uint64_t kRunSeedSalt = 0xd1b54a32d192ed03ULL;

/// Independent generator for (seed, run seed, run, stream): the draws of run n do not
/// depend on other runs; run seed 0 leaves the device's own draws (as before run seeds).
std::mt19937_64 rng_for(std::uint64_t seed, int run, Stream stream, std::uint64_t run_seed = 0) {
  std::uint64_t key = splitmix64(seed) ^ splitmix64((static_cast<std::uint64_t>(run) << 8) | stream);
  if (run_seed != 0) key ^= splitmix64(run_seed ^ kRunSeedSalt);
  return std::mt19937_64(splitmix64(key));
}

double standard_normal(std::uint64_t seed, int run, Stream stream, std::uint64_t run_seed = 0) {
  auto rng = rng_for(seed, run, stream, run_seed);
  return std::normal_distribution<double>(0.0, 1.0)(rng);
}

double poly(const std::vector<double>& c, double x, std::size_t first_power) {
  // Horner on Σ c_j · x^(j + first_power)
  double acc = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * x + *it;
  return acc * std::pow(x, static_cast<double>(first_power));
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SimAccelerometer: " + what);
}

}  // namespace

double AccelTruth::k0_g(double temp_c) const { return poly(bias_g, temp_c - t_ref_c, 0); }

double AccelTruth::k1_ma_per_g(double temp_c) const {
  return k1_ref_ma_per_g * (1.0 + poly(sf_tc, temp_c - t_ref_c, 1));
}

double AccelTruth::hysteresis_at_g(double rate_c_per_min) const {
  return hysteresis_g * std::tanh(rate_c_per_min / hysteresis_rate_c_per_min);
}

// output_ma = K1(T) · ( K0(T) + a_i + K2·a_i² + δo·a_p − δp·a_o + h(Ṫ) )
double model_output_ma(const AccelTruth& t, double temp_c, double rate_c_per_min, double a_i_g, double a_p_g,
                       double a_o_g) {
  const double inner = t.k0_g(temp_c) + a_i_g + t.k2_g_per_g2 * a_i_g * a_i_g + t.delta_o_rad * a_p_g -
                       t.delta_p_rad * a_o_g + t.hysteresis_at_g(rate_c_per_min);
  return t.k1_ma_per_g(temp_c) * inner;
}

// σ_run(n) = σ_final + (σ_initial − σ_final) · exp(−n / n_settle)
double training_sigma(double sigma_initial, double sigma_final, double n_settle_runs, int run_number) {
  return sigma_final + (sigma_initial - sigma_final) * std::exp(-static_cast<double>(run_number) / n_settle_runs);
}

SimAccelerometer::SimAccelerometer(SimAccelerometerParams params) : params_(std::move(params)) {
  const auto& p = params_;
  const auto& r = p.run_to_run;
  require(!p.bias_g.empty(), "bias_g must have at least b_0");
  require(p.k1_ref_ma_per_g > 0, "k1_ref_ma_per_g must be > 0");
  require(p.r_load_ohm > 0, "r_load_ohm must be > 0");
  require(p.tau_s >= 0, "tau_s must be >= 0");
  require(p.hysteresis_rate_c_per_min > 0, "hysteresis_rate_c_per_min must be > 0");
  require(p.noise_ug >= 0 && p.temp_sensor_noise_c >= 0, "noise must be >= 0");
  require(r.bias_sigma_initial_ug >= 0 && r.bias_sigma_final_ug >= 0 && r.sf_sigma_initial_ppm >= 0 &&
              r.sf_sigma_final_ppm >= 0 && r.bias_walk_ug_per_run >= 0 && r.sf_walk_ppm_per_run >= 0,
          "run-to-run sigmas must be >= 0");
  require(r.n_settle_runs > 0, "n_settle_runs must be > 0");
  start_run(0);
}

void SimAccelerometer::start_run(int run_number) {
  require(run_number >= 0, "run_number must be >= 0");
  const auto& p = params_;
  const auto& r = p.run_to_run;
  double walk_bias_ug = 0;
  double walk_sf_ppm = 0;
  for (int k = 1; k <= run_number; ++k) {
    walk_bias_ug += r.bias_walk_ug_per_run * standard_normal(p.seed, k, kBiasWalk);
    walk_sf_ppm += r.sf_walk_ppm_per_run * standard_normal(p.seed, k, kSfWalk);
  }
  const double bias_ug =
      walk_bias_ug + training_sigma(r.bias_sigma_initial_ug, r.bias_sigma_final_ug, r.n_settle_runs, run_number) *
                         standard_normal(p.seed, run_number, kBiasScatter, run_seed_);
  const double sf_ppm =
      walk_sf_ppm + training_sigma(r.sf_sigma_initial_ppm, r.sf_sigma_final_ppm, r.n_settle_runs, run_number) *
                        standard_normal(p.seed, run_number, kSfScatter, run_seed_);
  AccelTruth t;
  t.run_number = run_number;
  t.t_ref_c = p.t_ref_c;
  t.bias_g = p.bias_g;
  t.bias_g[0] += bias_ug * 1e-6;
  t.k1_ref_ma_per_g = p.k1_ref_ma_per_g * (1.0 + sf_ppm * 1e-6);
  t.sf_tc = p.sf_tc;
  t.k2_g_per_g2 = p.k2_g_per_g2;
  t.delta_o_rad = p.delta_o_rad;
  t.delta_p_rad = p.delta_p_rad;
  t.tau_s = p.tau_s;
  t.hysteresis_g = p.hysteresis_ug * 1e-6;
  t.hysteresis_rate_c_per_min = p.hysteresis_rate_c_per_min;
  t.noise_g = p.noise_ug * 1e-6;
  t.r_load_ohm = p.r_load_ohm;
  t.bias_run_offset_g = bias_ug * 1e-6;
  t.sf_run_offset_ppm = sf_ppm;
  truth_ = t;
  noise_rng_ = rng_for(p.seed, run_number, kNoise, run_seed_);
  started_ = false;
  element_rate_c_per_s_ = 0;
}

void SimAccelerometer::set_run_seed(std::uint64_t run_seed) {
  if (run_seed == run_seed_) return;  // the same station run (resumed): the device goes on as it is
  run_seed_ = run_seed;
  start_run(truth_.run_number);
}

// Exact first-order lag for a case temperature linear in time over [t0, t1]:
//   T_case(t) = c0 + r·(t − t0)
//   T(t1) = T_case(t1) − r·τ + (T(t0) − c0 + r·τ) · exp(−(t1 − t0)/τ)
//   dT/dt(t1) = (T_case(t1) − T(t1)) / τ
void SimAccelerometer::advance(double time_s, double case_temp_c) {
  if (!started_) {
    started_ = true;
    last_time_s_ = time_s;
    last_case_temp_c_ = case_temp_c;
    element_temp_c_ = case_temp_c;
    element_rate_c_per_s_ = 0;
    return;
  }
  if (time_s < last_time_s_) {
    throw std::invalid_argument("SimAccelerometer " + params_.serial + ": time_s " + std::to_string(time_s) +
                                " earlier than the previous call " + std::to_string(last_time_s_));
  }
  const double dt_s = time_s - last_time_s_;
  if (dt_s == 0) {
    if (params_.tau_s == 0) element_temp_c_ = case_temp_c;
    last_case_temp_c_ = case_temp_c;
    return;
  }
  const double r_c_per_s = (case_temp_c - last_case_temp_c_) / dt_s;
  const double tau = params_.tau_s;
  if (tau == 0) {
    element_temp_c_ = case_temp_c;
    element_rate_c_per_s_ = r_c_per_s;
  } else {
    const double decay = std::exp(-dt_s / tau);
    element_temp_c_ = case_temp_c - r_c_per_s * tau + (element_temp_c_ - last_case_temp_c_ + r_c_per_s * tau) * decay;
    element_rate_c_per_s_ = (case_temp_c - element_temp_c_) / tau;
  }
  last_time_s_ = time_s;
  last_case_temp_c_ = case_temp_c;
}

double SimAccelerometer::output_ma(double time_s, double case_temp_c, double a_i_g, double a_p_g, double a_o_g) {
  advance(time_s, case_temp_c);
  const double clean_ma =
      model_output_ma(truth_, element_temp_c_, element_rate_c_per_s_ * 60.0, a_i_g, a_p_g, a_o_g);
  const double noise_g = truth_.noise_g > 0 ? std::normal_distribution<double>(0.0, truth_.noise_g)(noise_rng_) : 0.0;
  return clean_ma + truth_.k1_ma_per_g(element_temp_c_) * noise_g;
}

double SimAccelerometer::output_volts(double time_s, double case_temp_c, double a_i_g, double a_p_g, double a_o_g) {
  return output_ma(time_s, case_temp_c, a_i_g, a_p_g, a_o_g) * params_.r_load_ohm / 1000.0;
}

double SimAccelerometer::internal_temp_c(double time_s, double case_temp_c) {
  advance(time_s, case_temp_c);
  const double noise_c = params_.temp_sensor_noise_c > 0
                             ? std::normal_distribution<double>(0.0, params_.temp_sensor_noise_c)(noise_rng_)
                             : 0.0;
  return element_temp_c_ + params_.temp_sensor_offset_c + noise_c;
}

}  // namespace ats::station
