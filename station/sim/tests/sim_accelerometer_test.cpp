// sim_accelerometer_test.cpp — the simulated instrument against the DOMAIN.md equation.
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/test/sample_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace ats::station {
namespace {

/// A device with every deterministic term switched on and every random one off.
SimAccelerometerParams quiet_device() {
  SimAccelerometerParams p;
  p.serial = "TEST-1";
  p.seed = 42;
  p.t_ref_c = 20;
  p.bias_g = {1.5e-3, 20e-6, 0.05e-6};
  p.k1_ref_ma_per_g = 1.3;
  p.sf_tc = {150e-6, 0.2e-6};
  p.k2_g_per_g2 = 10e-6;
  p.delta_o_rad = 100e-6;
  p.delta_p_rad = -50e-6;
  p.tau_s = 0;
  p.hysteresis_ug = 0;
  p.noise_ug = 0;
  p.r_load_ohm = 1000;
  p.run_to_run = {0, 0, 0, 0, 4, 0, 0};
  return p;
}

// Double-precision arithmetic on O(1) numbers: 1e-12 relative leaves room for rounding only.
constexpr double kArithmeticRelTol = 1e-12;

TEST(SimAccelerometer, OutputIsTheDomainEquationForKnownCoefficients) {
  SimAccelerometer dev(quiet_device());
  const double temp_c = 45, a_i = 0.5, a_p = 0.3, a_o = 0.2;
  const double dt = temp_c - 20;
  const double k0 = 1.5e-3 + 20e-6 * dt + 0.05e-6 * dt * dt;
  const double k1 = 1.3 * (1 + 150e-6 * dt + 0.2e-6 * dt * dt);
  const double expected_ma = k1 * (k0 + a_i + 10e-6 * a_i * a_i + 100e-6 * a_p - (-50e-6) * a_o);
  const double got_ma = dev.output_ma(0, temp_c, a_i, a_p, a_o);
  EXPECT_NEAR(got_ma, expected_ma, std::abs(expected_ma) * kArithmeticRelTol);
  const double got_v = dev.output_volts(0, temp_c, a_i, a_p, a_o);
  EXPECT_NEAR(got_v, expected_ma * 1000 / 1000.0, std::abs(expected_ma) * kArithmeticRelTol);
  EXPECT_NEAR(dev.truth().k0_g(temp_c), k0, kArithmeticRelTol);
  EXPECT_NEAR(dev.truth().k1_ma_per_g(temp_c), k1, k1 * kArithmeticRelTol);
}

TEST(SimAccelerometer, VoltsScaleWithTheLoadResistor) {
  auto p = quiet_device();
  p.r_load_ohm = 2500;
  SimAccelerometer dev(p);
  const double ma = dev.output_ma(0, 20, 1, 0, 0);
  EXPECT_NEAR(dev.output_volts(0, 20, 1, 0, 0), ma * 2.5, std::abs(ma) * kArithmeticRelTol);
}

TEST(SimAccelerometer, ElementLagsARampByRateTimesTau) {
  auto p = quiet_device();
  p.tau_s = 60;
  p.temp_sensor_offset_c = 0.25;
  SimAccelerometer coarse(p), fine(p);
  const double rate_c_per_s = 1.0 / 60;  // 1 °C/min
  const double end_s = 600;
  // T_elem(t) = T_case(t) − r·τ·(1 − exp(−t/τ)) for a ramp starting in equilibrium
  const double expected_c = 20 + rate_c_per_s * end_s - rate_c_per_s * 60 * (1 - std::exp(-end_s / 60));
  coarse.internal_temp_c(0, 20);
  const double coarse_c = coarse.internal_temp_c(end_s, 20 + rate_c_per_s * end_s);
  for (int k = 0; k <= 600; ++k) fine.output_ma(k, 20 + rate_c_per_s * k, 0, 0, 0);
  // The lag is integrated exactly per linear segment, so call rate must not matter.
  constexpr double kLagTolerance_c = 1e-9;
  EXPECT_NEAR(coarse_c, expected_c + 0.25, kLagTolerance_c) << "internal sensor adds its offset";
  EXPECT_NEAR(fine.element_temp_c(), expected_c, kLagTolerance_c);
  EXPECT_NEAR(fine.element_rate_c_per_s(), rate_c_per_s * (1 - std::exp(-end_s / 60)), 1e-9);
}

TEST(SimAccelerometer, HysteresisRaisesTheHeatingBranchAndLowersTheCoolingBranch) {
  auto p = quiet_device();
  p.hysteresis_ug = 12;
  p.hysteresis_rate_c_per_min = 0.1;
  SimAccelerometer heating(p), cooling(p);
  const double r = 1.0 / 60;  // 1 °C/min, tanh(1 / 0.1) ≈ 1: full branch offset
  // Both pass 40 °C at t = 1200 s, one going up from 20, the other down from 60.
  double up_ma = 0, down_ma = 0;
  for (int k = 0; k <= 1200; k += 10) {
    up_ma = heating.output_ma(k, 20 + r * k, 0, 0, 0);
    down_ma = cooling.output_ma(k, 60 - r * k, 0, 0, 0);
  }
  const double k1 = heating.truth().k1_ma_per_g(40);
  const double expected_gap_ma = 2 * k1 * 12e-6 * std::tanh(1.0 / 0.1);
  EXPECT_GT(up_ma, down_ma);
  EXPECT_NEAR(up_ma - down_ma, expected_gap_ma, expected_gap_ma * 1e-6);
}

TEST(SimAccelerometer, WhiteNoiseHasTheConfiguredRms) {
  auto p = quiet_device();
  p.noise_ug = 5;
  SimAccelerometer dev(p);
  const double clean_ma = model_output_ma(dev.truth(), 20, 0, 0, 0, 0);
  constexpr int kN = 20000;
  double sum2 = 0;
  for (int k = 0; k < kN; ++k) {
    const double e = dev.output_ma(k, 20, 0, 0, 0) - clean_ma;
    sum2 += e * e;
  }
  const double rms_ug = std::sqrt(sum2 / kN) / 1.3 * 1e6;
  // Sample rms of N normal draws: relative σ ≈ 1/sqrt(2N) = 0.5 %; allow 4σ.
  const double kRelTol = 4.0 / std::sqrt(2.0 * kN);
  EXPECT_NEAR(rms_ug, 5.0, 5.0 * kRelTol);
}

TEST(SimAccelerometer, TimeGoingBackwardsIsAProgrammerError) {
  SimAccelerometer dev(quiet_device());
  dev.output_ma(10, 20, 0, 0, 0);
  EXPECT_THROW(dev.output_ma(9, 20, 0, 0, 0), std::invalid_argument);
  dev.start_run(1);  // a new run starts its own time
  EXPECT_NO_THROW(dev.output_ma(0, 20, 0, 0, 0));
}

TEST(SimAccelerometer, ImpossibleParametersAreRefused) {
  auto p = quiet_device();
  p.k1_ref_ma_per_g = 0;
  EXPECT_THROW(SimAccelerometer{p}, std::invalid_argument);
  p = quiet_device();
  p.bias_g.clear();
  EXPECT_THROW(SimAccelerometer{p}, std::invalid_argument);
}

TEST(TrainingSigma, DecaysFromInitialToFinalWithTheSettlingConstant) {
  EXPECT_DOUBLE_EQ(training_sigma(20, 3, 4, 0), 20);
  EXPECT_NEAR(training_sigma(20, 3, 4, 4), 3 + 17 * std::exp(-1.0), 1e-12);
  EXPECT_NEAR(training_sigma(20, 3, 4, 1000), 3, 1e-12);
}

SimAccelerometerParams scattering_device(std::uint64_t seed) {
  auto p = quiet_device();
  p.seed = seed;
  p.run_to_run = {20, 3, 30, 5, 4, 0, 0};
  return p;
}

using test::sample_std;

TEST(SimAccelerometer, RunToRunScatterShrinksWithTraining) {
  constexpr int kDevices = 800;
  // Sample σ of N normal draws has relative spread 1/sqrt(2N) = 2.5 %; 4 of those.
  const double kRelTol = 4.0 / std::sqrt(2.0 * kDevices);
  for (int run : {0, 2, 12}) {
    std::vector<double> bias_ug, sf_ppm;
    for (int d = 0; d < kDevices; ++d) {
      SimAccelerometer dev(scattering_device(1000 + d));
      dev.start_run(run);
      bias_ug.push_back(dev.truth().bias_run_offset_g * 1e6);
      sf_ppm.push_back(dev.truth().sf_run_offset_ppm);
      EXPECT_NEAR(dev.truth().bias_g[0], 1.5e-3 + dev.truth().bias_run_offset_g, 1e-15);
    }
    const double want_bias = training_sigma(20, 3, 4, run);
    const double want_sf = training_sigma(30, 5, 4, run);
    EXPECT_NEAR(sample_std(bias_ug), want_bias, want_bias * kRelTol) << "run " << run;
    EXPECT_NEAR(sample_std(sf_ppm), want_sf, want_sf * kRelTol) << "run " << run;
  }
}

TEST(SimAccelerometer, RandomWalkVarianceGrowsLinearlyWithRuns) {
  constexpr int kDevices = 800;
  const double kRelTol = 4.0 / std::sqrt(2.0 * kDevices);
  constexpr int kRun = 16;
  std::vector<double> bias_ug;
  for (int d = 0; d < kDevices; ++d) {
    auto p = quiet_device();
    p.seed = 5000 + d;
    p.run_to_run = {0, 0, 0, 0, 4, 1.5, 0};
    SimAccelerometer dev(p);
    dev.start_run(kRun);
    bias_ug.push_back(dev.truth().bias_run_offset_g * 1e6);
  }
  const double want = 1.5 * std::sqrt(static_cast<double>(kRun));
  EXPECT_NEAR(sample_std(bias_ug), want, want * kRelTol);
}

TEST(SimAccelerometer, ARunsDrawDependsOnlyOnSeedAndRunNumber) {
  SimAccelerometer a(scattering_device(7)), b(scattering_device(7)), other(scattering_device(8));
  for (int run : {3, 9, 1}) a.start_run(run);
  a.start_run(5);
  b.start_run(5);
  other.start_run(5);
  EXPECT_EQ(a.truth().bias_g[0], b.truth().bias_g[0]);
  EXPECT_EQ(a.truth().k1_ref_ma_per_g, b.truth().k1_ref_ma_per_g);
  EXPECT_NE(a.truth().bias_g[0], other.truth().bias_g[0]);
  EXPECT_EQ(a.truth().run_number, 5);
}

TEST(SimAccelerometer, EachStationRunSeedDrawsItsOwnRunToRunStateAndNoise) {
  // GIVEN one device in two station runs (two GUIDs' seeds) and again in the first
  SimAccelerometer first(scattering_device(7)), second(scattering_device(7)), again(scattering_device(7));
  first.set_run_seed(0x1111);
  second.set_run_seed(0x2222);
  again.set_run_seed(0x1111);
  // THEN the runs scatter, the same run seed reproduces its run, and seed 0 is the device alone
  EXPECT_NE(first.truth().bias_run_offset_g, second.truth().bias_run_offset_g);
  EXPECT_NE(first.truth().sf_run_offset_ppm, second.truth().sf_run_offset_ppm);
  EXPECT_EQ(first.truth().bias_g[0], again.truth().bias_g[0]);
  auto p = scattering_device(7);
  p.noise_ug = 5;
  SimAccelerometer n1(p), n2(p), n0(p), plain(p);
  n1.set_run_seed(0x1111);
  n2.set_run_seed(0x2222);
  n0.set_run_seed(0);
  EXPECT_NE(n1.output_ma(0, 20, 1, 0, 0), n2.output_ma(0, 20, 1, 0, 0));
  EXPECT_EQ(n0.output_ma(0, 20, 1, 0, 0), plain.output_ma(0, 20, 1, 0, 0));
  EXPECT_EQ(n0.truth().bias_g[0], plain.truth().bias_g[0]);
  // over many run seeds the scatter is the device model's σ at that training state
  constexpr int kRuns = 800;
  const double kRelTol = 4.0 / std::sqrt(2.0 * kRuns);  // as RunToRunScatterShrinksWithTraining
  std::vector<double> bias_ug;
  for (int r = 1; r <= kRuns; ++r) {
    SimAccelerometer dev(scattering_device(7));
    dev.set_run_seed(static_cast<std::uint64_t>(r) * 0x9e3779b97f4a7c15ULL);
    bias_ug.push_back(dev.truth().bias_run_offset_g * 1e6);
  }
  EXPECT_NEAR(sample_std(bias_ug), training_sigma(20, 3, 4, 0), training_sigma(20, 3, 4, 0) * kRelTol);
}

TEST(SimAccelerometer, AnnouncingTheSameRunSeedAgainLeavesTheDeviceAsItIs) {
  // GIVEN two copies of a lagging, noisy device in the same station run, heated for a while
  auto p = scattering_device(7);
  p.noise_ug = 5;
  p.tau_s = 600;
  SimAccelerometer resumed(p), untouched(p);
  resumed.set_run_seed(0x1111);
  untouched.set_run_seed(0x1111);
  for (double t = 0; t <= 600; t += 10) {
    (void)resumed.output_ma(t, 20 + t / 60, 1, 0, 0);
    (void)untouched.output_ma(t, 20 + t / 60, 1, 0, 0);
  }
  // WHEN the run is announced again (ats run --resume) to one of them
  resumed.set_run_seed(0x1111);
  // THEN it goes on exactly as the other: same lag state, same noise sequence, same draws
  EXPECT_EQ(resumed.output_ma(610, 30.2, 1, 0, 0), untouched.output_ma(610, 30.2, 1, 0, 0));
  EXPECT_EQ(resumed.truth().bias_g[0], untouched.truth().bias_g[0]);
}

}  // namespace
}  // namespace ats::station
