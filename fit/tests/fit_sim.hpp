// fit_sim.hpp — test helper: simulated runs of one accelerometer from known coefficients.
//
// Profile (case temperature): soak at start_c, ramp to hot_c, soak, ramp to cold_c, soak, ramp back
// to start_c, at rate_c_per_min. Element temperature: dT/dt = (T_case − T)/τ integrated by RK4 with
// a 0.5 s step (independent of fit/src/lag.cpp). Output (DOMAIN.md model):
//   output = K1(T)·(K0(T) + a_i + K2·a_i² + δo·a_p − δp·a_o) + K1_ref·(h·branch + c·rate) + K1_ref·noise
// The hysteresis follows the element's own motion: branch = sign of its instantaneous dT/dt (just
// before the sample; (T_case − T)/τ, or the case slope without lag) beyond the 0.05 °C/min
// deadband — +1 exactly while the element heats. rate = central difference ±120 s of the element
// temperature (the fit's definition of the c·rate term). Readings may carry white noise
// (case_noise_c, device_noise_c); with positions_share_time every orientation is read at each
// sample time with one case reading, as the station stores multi-position samples.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/fit/temperature_rate.hpp"

namespace ats::fit::test {

struct Truth {
  double t_ref_c = 25.0;
  std::vector<double> b = {1.0e-3, 20e-6};  // g/°C^k (DOMAIN illustrative: K0 ~1 mg, 20 µg/°C)
  double k1_ref = 1.3;                        // mA/g
  std::vector<double> s = {150e-6};           // 1/°C^k (150 ppm/°C)
  double k2 = 0.0, delta_o = 0.0, delta_p = 0.0;
  double h_g = 0.0, c_g_per_c_per_min = 0.0;
  double tau_s = 0.0;
  double noise_ug = 5.0;
};

struct Profile {
  double start_c = 20.0, hot_c = 70.0, cold_c = -40.0;
  double rate_c_per_min = 1.0;
  double soak_s = 1800.0;
  double interval_s = 30.0;
  bool cool_leg = true;   ///< false: heating only (soak, ramp up, soak)
  bool ramps = true;      ///< false: constant start_c (no transient)
  std::vector<double> orientations_g = {1.0, -1.0};  ///< a_i cycled sample by sample
  bool tumble = false;    ///< a_i = cos θ, a_p = sin θ for θ in tumble_deg (cycled)
  std::vector<double> tumble_deg = {0, 45, 90, 135, 180, 225, 270, 315};
  bool device_sensor = true;  ///< write device_temp_c (= element temperature)
  int run_index = 0;
  double time_offset_s = 0.0;
  double case_noise_c = 0.0;    ///< white noise of each case reading, °C rms
  double device_noise_c = 0.0;  ///< white noise of each device-sensor reading, °C rms
  bool positions_share_time = false;  ///< all orientations_g at every sample time (one case reading)
};

inline double case_temp(const Profile& p, double t) {
  if (!p.ramps) return p.start_c;
  const double r = p.rate_c_per_min / 60.0;
  const double legs[] = {p.soak_s, (p.hot_c - p.start_c) / r, p.soak_s, (p.hot_c - p.cold_c) / r,
                         p.soak_s, (p.start_c - p.cold_c) / r};
  double t0 = 0.0;
  if (t < (t0 += legs[0])) return p.start_c;
  if (t < t0 + legs[1]) return p.start_c + r * (t - t0);
  t0 += legs[1];
  if (t < (t0 += legs[2]) || !p.cool_leg) return p.hot_c;
  if (t < t0 + legs[3]) return p.hot_c - r * (t - t0);
  t0 += legs[3];
  if (t < (t0 += legs[4])) return p.cold_c;
  if (t < t0 + legs[5]) return p.cold_c + r * (t - t0);
  return p.start_c;
}

inline double profile_length_s(const Profile& p) {
  if (!p.ramps) return 4 * p.soak_s;
  const double r = p.rate_c_per_min / 60.0;
  if (!p.cool_leg) return 2 * p.soak_s + (p.hot_c - p.start_c) / r;
  return 3 * p.soak_s + (p.hot_c - p.start_c) / r + (p.hot_c - p.cold_c) / r + (p.start_c - p.cold_c) / r;
}

/// +1 / −1 / 0: the element heating / cooling / neither just before time t (deadband 0.05 °C/min).
inline double true_branch(const Profile& p, double tau_s, double t, double elem_c) {
  constexpr double kDeadbandCPerMin = 0.05, kBeforeS = 1e-3;
  const double rate_c_per_min = tau_s > 0 ? (case_temp(p, t) - elem_c) / tau_s * 60.0
                                          : (case_temp(p, t) - case_temp(p, t - kBeforeS)) / kBeforeS * 60.0;
  return rate_c_per_min > kDeadbandCPerMin ? 1.0 : (rate_c_per_min < -kDeadbandCPerMin ? -1.0 : 0.0);
}

/// Element temperature at the sample times (RK4, 0.5 s step; T(0) = T_case(0)).
inline std::vector<double> element_temps(const Profile& p, double tau_s, const std::vector<double>& t) {
  std::vector<double> out(t.size());
  double temp = case_temp(p, 0.0), now = 0.0;
  constexpr double kStepS = 0.5;
  auto f = [&](double tt, double x) { return tau_s > 0 ? (case_temp(p, tt) - x) / tau_s : 0.0; };
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (tau_s <= 0) {
      out[i] = case_temp(p, t[i]);
      continue;
    }
    while (now < t[i] - 1e-9) {
      const double h = std::min(kStepS, t[i] - now);
      const double k1 = f(now, temp), k2 = f(now + h / 2, temp + h / 2 * k1);
      const double k3 = f(now + h / 2, temp + h / 2 * k2), k4 = f(now + h, temp + h * k3);
      temp += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      now += h;
    }
    out[i] = temp;
  }
  return out;
}

/// Samples of one run; appends to `out`.
inline void simulate_run(const Truth& tr, const Profile& p, std::mt19937_64& rng, FitDataset& out) {
  std::normal_distribution<double> noise(0.0, tr.noise_ug * 1e-6), unit(0.0, 1.0);
  std::vector<double> t;
  for (double x = 0.0; x <= profile_length_s(p); x += p.interval_s) t.push_back(x);
  const std::vector<double> elem = element_temps(p, tr.tau_s, t);
  // the c·rate term is defined on the fit's own central difference (temperature_rate.hpp)
  const std::vector<double> rate = central_rate_c_per_min(t, elem, FitOptions{}.rate_window_s);
  const std::size_t per_time = p.positions_share_time ? p.orientations_g.size() : 1;
  for (std::size_t i = 0; i < t.size(); ++i) {
    // Noise is drawn only when asked, so noise-free profiles keep their random stream.
    const double case_read = case_temp(p, t[i]) + (p.case_noise_c > 0 ? p.case_noise_c * unit(rng) : 0.0);
    const double branch = true_branch(p, tr.tau_s, t[i], elem[i]);
    for (std::size_t k = 0; k < per_time; ++k) {
      FitSample s;
      s.time_s = t[i] + p.time_offset_s;
      s.run_index = p.run_index;
      s.case_temp_c = case_read;
      if (p.device_sensor) s.device_temp_c = elem[i] + (p.device_noise_c > 0 ? p.device_noise_c * unit(rng) : 0.0);
      if (p.tumble) {
        const double th = p.tumble_deg[i % p.tumble_deg.size()] * M_PI / 180.0;
        s.input_g = std::cos(th);
        s.pendulous_g = std::sin(th);
        s.output_axis_g = 0.3 * std::sin(2 * th);  // some a_o variation so δp is observable
      } else {
        s.input_g = p.orientations_g[(p.positions_share_time ? k : i) % p.orientations_g.size()];
      }
      const double d = elem[i] - tr.t_ref_c;
      double k0 = 0.0, sf = 0.0, dk = 1.0;
      for (double bk : tr.b) {
        k0 += bk * dk;
        dk *= d;
      }
      dk = d;
      for (double sk : tr.s) {
        sf += sk * dk;
        dk *= d;
      }
      const double k1 = tr.k1_ref * (1.0 + sf);
      s.output = k1 * (k0 + s.input_g + tr.k2 * s.input_g * s.input_g + tr.delta_o * s.pendulous_g -
                       tr.delta_p * s.output_axis_g) +
                 tr.k1_ref * (tr.h_g * branch + tr.c_g_per_c_per_min * rate[i] + noise(rng));
      out.samples.push_back(s);
    }
  }
}

inline FitDataset simulate(const Truth& tr, const Profile& p, unsigned seed, const char* serial = "SIM-1") {
  FitDataset d;
  d.device_serial = serial;
  d.output_unit = "mA";
  std::mt19937_64 rng(seed);
  simulate_run(tr, p, rng, d);
  return d;
}

}  // namespace ats::fit::test
