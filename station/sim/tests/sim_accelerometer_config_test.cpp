// sim_accelerometer_config_test.cpp — loading fixtures/rig/devices.toml and its error messages.
#include "ats/station/sim/sim_accelerometer_config.hpp"

#include <gtest/gtest.h>

#include <set>

namespace ats::station {
namespace {

const char* kMinimal = R"(
[[device]]
serial = "A"
seed = 1
bias_g = [1e-3]
k1_ref_ma_per_g = 1.3
)";

TEST(DevicesToml, TheRigFixtureLoadsWithEightDistinctWiredDevices) {
  auto rig = load_devices_toml(std::string(ATS_SOURCE_DIR) + "/fixtures/rig/devices.toml");
  ASSERT_TRUE(rig) << rig.error().message;
  ASSERT_EQ(rig.value().devices.size(), 8u);
  EXPECT_EQ(rig.value().fixture_temp_channels, std::vector<int>{117});
  std::set<int> channels;
  for (const auto& d : rig.value().devices) {
    EXPECT_TRUE(channels.insert(d.output_channel).second);
    EXPECT_TRUE(channels.insert(d.temp_channel).second);
    EXPECT_NO_THROW(SimAccelerometer{d}) << d.serial;
    EXPECT_EQ(d.noise_ug, 5.0) << "taken from [defaults]";
    EXPECT_EQ(d.run_to_run.bias_sigma_initial_ug, 20.0) << "taken from [defaults.run_to_run]";
  }
}

TEST(DevicesToml, DeviceValuesOverrideDefaults) {
  auto rig = parse_devices_toml(std::string("[defaults]\nnoise_ug = 7\ntau_s = 30\n") + kMinimal +
                                    "tau_s = 90\n[device.run_to_run]\nn_settle_runs = 2\n",
                                "t.toml");
  ASSERT_TRUE(rig) << rig.error().message;
  const auto& d = rig.value().devices.at(0);
  EXPECT_EQ(d.noise_ug, 7);
  EXPECT_EQ(d.tau_s, 90);
  EXPECT_EQ(d.run_to_run.n_settle_runs, 2);
  EXPECT_EQ(d.bias_g, std::vector<double>{1e-3});
}

void expect_error(const std::string& text, const std::vector<std::string>& fragments) {
  auto rig = parse_devices_toml(text, "t.toml");
  ASSERT_FALSE(rig) << text;
  EXPECT_EQ(kind_of(rig), thermal::OutcomeKind::fatal);
  for (const auto& f : fragments) {
    EXPECT_NE(rig.error().message.find(f), std::string::npos) << "missing \"" << f << "\" in: " << rig.error().message;
  }
}

TEST(DevicesToml, MissingRequiredFieldNamesDeviceAndField) {
  expect_error("[[device]]\nserial = \"A\"\nseed = 1\nbias_g = [0.0]\n",
               {"t.toml", "device[0] (A)", "k1_ref_ma_per_g", "missing"});
}

TEST(DevicesToml, OutOfRangeValueNamesLineFieldAndExpectation) {
  expect_error(std::string(kMinimal) + "tau_s = -5\n", {"t.toml:7:", "tau_s", ">= 0", "-5"});
}

TEST(DevicesToml, WrongTypeUnknownKeyAndSyntaxErrorsAreReported) {
  expect_error(std::string(kMinimal) + "noise_ug = \"five\"\n", {"noise_ug", "\"five\""});
  expect_error(std::string(kMinimal) + "noise_g = 5\n", {"t.toml:7:", "unknown key \"noise_g\""});
  expect_error("[[device]\nserial = 1\n", {"t.toml:1:"});
  expect_error("", {"at least one [[device]]"});
}

TEST(DevicesToml, DuplicateSerialsAndChannelsAreRefused) {
  expect_error(std::string(kMinimal) + kMinimal, {"duplicate \"A\""});
  expect_error(std::string(kMinimal) + "output_channel = 101\n" +
                   "[[device]]\nserial = \"B\"\nseed = 2\nbias_g = [0.0]\nk1_ref_ma_per_g = 1.2\ntemp_channel = 101\n",
               {"device[1] (B)", "channel 101"});
  expect_error(std::string(kMinimal) + "output_channel = 150\n", {"output_channel", "101..399"});
}

}  // namespace
}  // namespace ats::station
