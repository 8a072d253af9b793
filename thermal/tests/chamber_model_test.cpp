// ChamberModel physics and load_chamber_params.
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace ats::thermal {
namespace {

const std::string kFixture = std::string(ATS_SOURCE_DIR) + "/fixtures/rig/chamber.toml";

ChamberParams quiet_params() {
  ChamberParams p;
  p.air_sensor_noise_c = 0.0;
  p.fixture_sensor_noise_c = 0.0;
  return p;
}

TEST(ChamberModel, WithTheControllerStoppedEveryMassRelaxesToAmbient) {
  ChamberParams p = quiet_params();
  p.initial_temp_c = 40.0;
  p.ambient_temp_c = 22.0;
  ChamberModel m(p);
  m.advance_s(48 * 3600.0);  // ≫ slowest time constant (C_total / G_amb ≈ 5000 s)
  constexpr double kSettledC = 1e-3;
  EXPECT_NEAR(m.true_air_temp_c(), 22.0, kSettledC);
  EXPECT_NEAR(m.true_fixture_temp_c(), 22.0, kSettledC);
  EXPECT_NEAR(m.device_temp_c(3), 22.0, kSettledC);
}

TEST(ChamberModel, FixtureFollowsAHeldAirTemperatureWithTimeConstantCOverG) {
  // With the PID holding the air at 50 °C, the fixture (devices nearly
  // negligible: 4 × 150 J/K vs 30 kJ/K) rises as 1 − e^{−t/τ}, τ = C_f/G_af = 600 s.
  ChamberParams p = quiet_params();
  p.device_count = 1;
  ChamberModel m(p);
  m.set_setpoint_c(50.0);
  m.set_running(true);
  // Air settles in ~1 min (Kp 400 W/K on 20 kJ/K); compare at t = τ + that delay.
  m.advance_s(600.0);
  const double frac = (m.true_fixture_temp_c() - 20.0) / 30.0;
  // 1 − e^{−1} = 0.632; the air's own ~1–2 min rise delays the fixture by about that.
  constexpr double kDelayToleranceFrac = 0.10;
  EXPECT_NEAR(frac, 1.0 - std::exp(-1.0), kDelayToleranceFrac);
  EXPECT_NEAR(m.true_air_temp_c(), 50.0, 0.5);  // PI has nearly removed the offset
}

TEST(ChamberModel, HeaterPowerLimitCapsTheAirRate) {
  ChamberParams p = quiet_params();
  ChamberModel m(p);
  m.set_setpoint_c(150.0);
  m.set_running(true);
  m.advance_s(60.0);
  // Upper bound: all heater power into the air alone, 3000 W / 20 kJ/K = 9 °C/min.
  EXPECT_LE(m.true_air_temp_c() - 20.0, p.heater_max_w / p.air_capacity_j_per_k * 60.0);
  EXPECT_EQ(m.heater_power_w(), p.heater_max_w);
}

TEST(ChamberModel, ControllerRampMovesTheWorkingSetpointAtItsRate) {
  ChamberModel m(quiet_params());
  m.set_ramp_rate_c_per_min(2.0);
  m.set_running(true);
  m.set_setpoint_c(60.0);
  m.advance_s(300.0);
  EXPECT_NEAR(m.working_setpoint_c(), 30.0, 0.01);  // 20 + 2 °C/min × 5 min
  EXPECT_EQ(m.setpoint_c(), 60.0);
}

TEST(ChamberModel, IsDeterministicAndCarriesPartialSteps) {
  ChamberParams p;  // with noise
  ChamberModel a(p), b(p);
  a.set_setpoint_c(40.0);
  b.set_setpoint_c(40.0);
  a.set_running(true);
  b.set_running(true);
  for (int i = 0; i < 100; ++i) a.advance_s(3.0);
  for (int i = 0; i < 1000; ++i) b.advance_s(0.3);  // same 300 s in pieces below one step
  EXPECT_EQ(a.sim_time_s(), b.sim_time_s());
  EXPECT_EQ(a.air_temp_c(), b.air_temp_c());
  EXPECT_EQ(a.device_temp_c(2), b.device_temp_c(2));
  p.seed = 2;
  ChamberModel c(p);
  c.set_setpoint_c(40.0);
  c.set_running(true);
  c.advance_s(300.0);
  EXPECT_NE(a.air_temp_c(), c.air_temp_c());  // another seed, other noise
}

TEST(ChamberModel, DevicesDifferSlightlyInTheirCoupling) {
  ChamberParams p;
  ChamberModel m(p, 8);
  ASSERT_EQ(m.device_count(), 8);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 8; ++i) {
    const double g = m.device_conductance_w_per_k(i);
    EXPECT_LE(std::abs(g / p.device_fixture_conductance_w_per_k - 1.0), p.device_coupling_spread);
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  EXPECT_GT(hi - lo, 0.0);
  EXPECT_THROW(m.device_temp_c(8), std::out_of_range);
}

TEST(ChamberModel, SensorNoiseHasTheConfiguredRms) {
  ChamberParams p;
  p.initial_temp_c = p.ambient_temp_c;  // nothing moves: reading − truth is pure noise
  ChamberModel m(p);
  double sum_sq = 0.0;
  constexpr int kN = 4000;
  for (int i = 0; i < kN; ++i) {
    m.advance_s(p.step_s);
    sum_sq += std::pow(m.air_temp_c() - m.true_air_temp_c(), 2);
  }
  // rms of 4000 draws scatters by 1/√(2·4000) ≈ 1.1 %; allow 5 %.
  EXPECT_NEAR(std::sqrt(sum_sq / kN), p.air_sensor_noise_c, 0.05 * p.air_sensor_noise_c);
}

TEST(LoadChamberParams, ReadsTheRigFixture) {
  const auto p = load_chamber_params(kFixture);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p.value().device_count, 4);
  EXPECT_DOUBLE_EQ(p.value().fixture_tau_s(), 600.0);
  EXPECT_DOUBLE_EQ(p.value().step_s, 0.5);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(LoadChamberParams, NamesFileLineAndKeyOnBadInput) {
  struct Case {
    const char* text;
    const char* fragment;
  } cases[] = {
      {"[air]\ncapacity_j_per_k = \"big\"\n", ":2:20: [air] capacity_j_per_k: expected a number"},
      {"[air]\ncapacty_j_per_k = 1.0\n", ":2:19: [air] unknown key 'capacty_j_per_k'"},
      {"[heater]\nx = 1\n", "unknown table [heater]"},
      {"[devices]\ncount = 0\n", "[devices] count: expected 1..64"},
      {"[devices]\ncount = 2.5\n", "[devices] count: expected an integer"},
      {"[air\n", ":1:"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = write_temp("chamber_bad_" + std::to_string(i++) + ".toml", c.text);
    const auto p = load_chamber_params(path);
    ASSERT_FALSE(p) << c.text;
    EXPECT_EQ(p.error().message.rfind(path, 0), 0u) << p.error().message;  // starts with the path
    EXPECT_NE(p.error().message.find(c.fragment), std::string::npos) << "got: " << p.error().message;
  }
  const auto missing = load_chamber_params("/nonexistent/chamber.toml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace ats::thermal
