// sim_accelerometer.hpp — a simulated pendulous quartz accelerometer (DOMAIN.md model).
//
// Model (DOMAIN.md notation; T is the sensing-element temperature):
//     output_ma = K1(T) · ( K0(T) + a_i + K2·a_i² + δo·a_p − δp·a_o + h(Ṫ) + n )
//     K0(T) = Σ_{k=0..n} b_k · (T − T_ref)^k                  (g)
//     K1(T) = K1_ref · (1 + Σ_{k=1..m} s_k · (T − T_ref)^k)    (mA/g)
//     h(Ṫ)  = h_g · tanh(Ṫ / r_h)     hysteresis: +h_g on the heating branch, −h_g cooling,
//                                      r_h (°C/min) sets how fast the branch offset builds up
//     n ~ N(0, noise_g²)              white noise, a new draw per reading
//     dT/dt = (T_case − T) / τ        sensing element lags the case (τ = 0: no lag)
//     volts = output_ma · R_load_ohm / 1000
// Between two calls the case temperature is taken as linear in time, and the
// lag is integrated exactly for that segment, so results do not depend on the
// call rate.
//
// Run-to-run (turn-on to turn-on) scatter with thermal training, run n = 0, 1, …:
//     σ_run(n) = σ_final + (σ_initial − σ_final) · exp(−n / n_settle)
//     b_0(n)    = b_0 + W_b(n) + σ_run,b(n) · z_b(n)
//     K1_ref(n) = K1_ref · (1 + 1e-6 · (W_s(n) + σ_run,s(n) · z_s(n)))
//     W(n) = Σ_{k=1..n} σ_walk · w_k                  random walk across runs
// with z, w standard normal draws that depend only on (seed, n) — so
// start_run(n) gives the same device whatever ran before. A run seed (set_run_seed:
// the rig derives it from the station's run GUID) enters the scatter z(n) and the
// noise: every station run draws a new run-to-run state, the same GUID the same one;
// run seed 0 is the device alone (the walk W(n) never depends on it).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace ats::station {

struct RunToRunParams {
  double bias_sigma_initial_ug = 20;  ///< σ of the bias draw at run 0 (untrained), µg
  double bias_sigma_final_ug = 3;     ///< σ after training (n ≫ n_settle), µg
  double sf_sigma_initial_ppm = 30;   ///< same for the scale factor, ppm
  double sf_sigma_final_ppm = 5;
  double n_settle_runs = 4;           ///< e-folding number of runs of the training
  double bias_walk_ug_per_run = 0;    ///< σ of one random-walk step of the bias, µg
  double sf_walk_ppm_per_run = 0;     ///< σ of one random-walk step of the scale factor, ppm
};

/// One device's parameters: its known truth at run "zero offset".
struct SimAccelerometerParams {
  std::string serial;
  std::uint64_t seed = 1;
  int output_channel = 0;  ///< scanner channel of the load-resistor voltage (0 = not wired)
  int temp_channel = 0;    ///< scanner channel of the internal PT100 (0 = not wired)
  double t_ref_c = 20;
  std::vector<double> bias_g = {0};   ///< b_0 … b_n, g/°C^k
  double k1_ref_ma_per_g = 1.3;
  std::vector<double> sf_tc;          ///< s_1 … s_m, 1/°C^k
  double k2_g_per_g2 = 0;
  double delta_o_rad = 0;
  double delta_p_rad = 0;
  double tau_s = 0;                   ///< element lag behind the case, s
  double hysteresis_ug = 0;           ///< h_g, µg
  double hysteresis_rate_c_per_min = 0.1;  ///< r_h, °C/min (> 0)
  double noise_ug = 0;                ///< white noise rms per reading, µg
  double r_load_ohm = 1000;
  double temp_sensor_offset_c = 0;    ///< internal sensor reads element T + offset
  double temp_sensor_noise_c = 0;     ///< and white noise of this rms, °C
  RunToRunParams run_to_run;
};

/// The coefficients in force during the current run — what a fit should recover.
struct AccelTruth {
  int run_number = 0;
  double t_ref_c = 20;
  std::vector<double> bias_g;     ///< b_k with this run's offset in b_0
  double k1_ref_ma_per_g = 0;     ///< with this run's scale-factor offset
  std::vector<double> sf_tc;
  double k2_g_per_g2 = 0;
  double delta_o_rad = 0;
  double delta_p_rad = 0;
  double tau_s = 0;
  double hysteresis_g = 0;
  double hysteresis_rate_c_per_min = 0.1;
  double noise_g = 0;
  double r_load_ohm = 1000;
  double bias_run_offset_g = 0;   ///< this run's b_0 offset (walk + scatter)
  double sf_run_offset_ppm = 0;   ///< this run's K1_ref offset

  double k0_g(double temp_c) const;           ///< K0(T), g
  double k1_ma_per_g(double temp_c) const;    ///< K1(T), mA/g
  /// h(Ṫ), g, for an element rate in °C/min.
  double hysteresis_at_g(double rate_c_per_min) const;
};

/// The model equation without noise: output, mA, at element temperature
/// temp_c, element rate rate_c_per_min and accelerations in g.
double model_output_ma(const AccelTruth& truth, double temp_c, double rate_c_per_min, double a_i_g, double a_p_g,
                       double a_o_g);

/// σ_run(n) = σ_final + (σ_initial − σ_final) · exp(−n / n_settle).
double training_sigma(double sigma_initial, double sigma_final, double n_settle_runs, int run_number);

class SimAccelerometer {
 public:
  /// Throws std::invalid_argument on parameters the model cannot use
  /// (k1_ref ≤ 0, r_load ≤ 0, τ < 0, negative σ, r_h ≤ 0, n_settle ≤ 0, empty bias_g):
  /// validate with load_devices_toml() for a clear message first.
  explicit SimAccelerometer(SimAccelerometerParams params);

  /// Begin run `run_number` (≥ 0): draw its bias / SF offsets from (seed, run seed,
  /// run) and reset the thermal state: the next call sets the element temperature to
  /// the case temperature (equilibrium at turn-on) and starts that run's time.
  void start_run(int run_number);

  /// The station run this is part of (0: none): restarts the current run number with
  /// draws from (seed, run_seed, run) — see the file comment. The seed it already has (a
  /// resumed run announced again) changes nothing: the device goes on as it is.
  void set_run_seed(std::uint64_t run_seed);
  std::uint64_t run_seed() const { return run_seed_; }

  /// Output current, mA, at `time_s` (run time, non-decreasing: an earlier time
  /// than the previous call is a programmer error, std::invalid_argument) with
  /// the case at `case_temp_c` and accelerations in g. Advances the lag.
  double output_ma(double time_s, double case_temp_c, double a_i_g, double a_p_g, double a_o_g);
  /// output_ma · R_load / 1000, V.
  double output_volts(double time_s, double case_temp_c, double a_i_g, double a_p_g, double a_o_g);
  /// What the internal sensor reads, °C: element T + offset + noise. Advances the lag.
  double internal_temp_c(double time_s, double case_temp_c);

  /// Element temperature and its rate after the last call, °C and °C/s.
  double element_temp_c() const { return element_temp_c_; }
  double element_rate_c_per_s() const { return element_rate_c_per_s_; }

  const AccelTruth& truth() const { return truth_; }
  const SimAccelerometerParams& params() const { return params_; }

 private:
  void advance(double time_s, double case_temp_c);

  SimAccelerometerParams params_;
  AccelTruth truth_;
  std::mt19937_64 noise_rng_;
  std::uint64_t run_seed_ = 0;
  bool started_ = false;  ///< thermal state initialised in this run
  double last_time_s_ = 0;
  double last_case_temp_c_ = 0;
  double element_temp_c_ = 0;
  double element_rate_c_per_s_ = 0;
};

}  // namespace ats::station
