// sim_accelerometer_bank_test.cpp — devices.toml → SimAccelerometerBank → SimScannerServer → ScpiScanner.
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/instruments/scpi.hpp"
#include "ats/station/rig/sim_accelerometer_bank.hpp"
#include "ats/station/rig/shared_stepped_clock.hpp"
#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/station/rig/sim_scanner_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

namespace ats::station {
namespace sim_accelerometer_bank_test {

constexpr double kCaseTempC = 20.0;  // = T_ref of every fixture device: K0 = b0, K1 = K1_ref
constexpr double kFixtureTempC = 21.5;
constexpr double kNoiseSigmas = 5;   // noise is on in the fixture (5 µg, 0.005 °C): 5σ bounds

RigDevices rig_devices() {
  auto rig = load_devices_toml(std::string(ATS_SOURCE_DIR) + "/fixtures/rig/devices.toml");
  if (!rig) throw std::runtime_error(rig.error().message);
  return rig.value();
}

class BankBehindScanner : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = rig_devices();
    BankPhysics physics;
    physics.case_temp_c = [](std::size_t, double) { return kCaseTempC; };
    physics.fixture_temp_c = [](double) { return kFixtureTempC; };
    physics.table_angle_deg = [this](double) { return angle_deg_.load(); };
    bank_ = std::make_unique<SimAccelerometerBank>(rig_, physics);
    sim_ = std::make_unique<SimScannerServer>(*bank_, clock_);
    ASSERT_TRUE(sim_->start());
    ScpiScannerOptions o;
    o.device = sim_->client_path();
    o.reply_timeout_ms = 2000;  // shared machine; the sim answers in microseconds
    scanner_ = std::make_unique<ScpiScanner>(o);
    ASSERT_TRUE(scanner_->connect());
    auto s = scanner_->configure(bank_->scan_config());
    ASSERT_TRUE(s) << s.error().message;
  }
  void expect_outputs_at(double a_i_g) {
    auto scan = scanner_->scan();
    ASSERT_TRUE(scan) << scan.error().message;
    for (std::size_t i = 0; i < rig_.devices.size(); ++i) {
      const auto& p = rig_.devices[i];
      const auto t = bank_->truth(i);
      const double volts_per_ma = p.r_load_ohm / 1000.0;
      const double expected_v = t.k1_ref_ma_per_g * (t.bias_g[0] + a_i_g + t.k2_g_per_g2 * a_i_g * a_i_g) * volts_per_ma;
      const double tol_v = kNoiseSigmas * p.noise_ug * 1e-6 * t.k1_ref_ma_per_g * volts_per_ma +
                           std::abs(expected_v) * scpi::kReadingRelativeResolution;
      EXPECT_NEAR(*scan.value().value(p.output_channel), expected_v, tol_v) << p.serial;
      const double tol_c = kNoiseSigmas * p.temp_sensor_noise_c + 1e-4;
      EXPECT_NEAR(*scan.value().value(p.temp_channel), kCaseTempC + p.temp_sensor_offset_c, tol_c) << p.serial;
    }
    EXPECT_NEAR(*scan.value().value(117), kFixtureTempC, kFixtureTempC * scpi::kReadingRelativeResolution);
  }

  RigDevices rig_;
  SharedSteppedClock clock_;
  std::atomic<double> angle_deg_{0.0};
  std::unique_ptr<SimAccelerometerBank> bank_;
  std::unique_ptr<SimScannerServer> sim_;
  std::unique_ptr<ScpiScanner> scanner_;
};

TEST_F(BankBehindScanner, ScanConfigCoversEveryWiredChannelOfTheRig) {
  const auto c = bank_->scan_config();
  EXPECT_EQ(c.volts_channels.size(), 8u);
  EXPECT_EQ(c.temp_channels.size(), 9u);  // 8 internal sensors + the fixture
}

TEST_F(BankBehindScanner, PlusOneGAndMinusOneGReadTheModelThroughTheWholeChain) {
  expect_outputs_at(1.0);
  clock_.wait_until_s(60);
  angle_deg_ = 180.0;
  expect_outputs_at(-1.0);
}

TEST_F(BankBehindScanner, ANewRunChangesBiasByTheRunsDraw) {
  const double before = bank_->truth(0).bias_g[0];
  bank_->start_run(1);
  const double after = bank_->truth(0).bias_g[0];
  EXPECT_NE(before, after);
  EXPECT_NEAR(after - rig_.devices[0].bias_g[0], bank_->truth(0).bias_run_offset_g, 1e-15);
  expect_outputs_at(1.0);
}

}  // namespace sim_accelerometer_bank_test
}  // namespace ats::station
