// rig_state_test.cpp — the rig's state file (rig_state.hpp): what a rig killed
// and started again comes back with, and a damaged file refused by name.
#include "ats/station/rig/rig.hpp"
#include "ats/station/rig/rig_state.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace rig_state_test {

using namespace ats::station;
namespace fs = std::filesystem;

// Values go through JSON text (nlohmann prints doubles round-trip exact).
constexpr double kExact = 1e-12;
// A restored chamber starts every mass at the saved devices' mean; one
// stepped-time start moves it by nothing, so only print rounding remains.
constexpr double kRestored_c = 1e-9;

TEST(RigState, SavedStateReadsBackAsItWasAndTheSaveLeavesNoTemporaryFile) {
  ats::test::TempDir dir("ats-rig-state");
  const RigState s{.sim_time_s = 1234.5, .air_temp_c = -12.25, .fixture_temp_c = -10.5,
                   .device_temps_c = {-9.75, -9.5}, .setpoint_c = -15.0, .ramp_rate_c_per_min = 1.5,
                   .running = true, .saved_unix_s = 1.8e9};
  ASSERT_TRUE(save_rig_state(dir / "state.json", s));
  const auto back = load_rig_state(dir / "state.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_NEAR(back->sim_time_s, s.sim_time_s, kExact);
  EXPECT_NEAR(back->air_temp_c, s.air_temp_c, kExact);
  EXPECT_NEAR(back->fixture_temp_c, s.fixture_temp_c, kExact);
  EXPECT_EQ(back->device_temps_c, s.device_temps_c);
  EXPECT_NEAR(back->setpoint_c, s.setpoint_c, kExact);
  EXPECT_NEAR(back->ramp_rate_c_per_min, s.ramp_rate_c_per_min, kExact);
  EXPECT_TRUE(back->running);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u) << "the temporary file was renamed over the state file";
}

TEST(RigState, AFileMissingAFieldOrNotJsonIsRefusedNamingTheFileAndTheField) {
  ats::test::TempDir dir("ats-rig-state");
  ats::test::write_file(dir / "bad.json", R"({"sim_time_s": 1, "air_temp_c": "warm"})");
  const auto bad = load_rig_state(dir / "bad.json");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad.json: air_temp_c: expected a finite number"), std::string::npos)
      << bad.error().message;
  ats::test::write_file(dir / "text.json", "setpoint 20\n");
  const auto text = load_rig_state(dir / "text.json");
  ASSERT_FALSE(text);
  EXPECT_NE(text.error().message.find("not a rig state file"), std::string::npos) << text.error().message;
}

TEST(RigState, ARigStartedAgainWithItsStateFileServesTheChamberAsItWas) {
  ats::test::TempDir dir("ats-rig-state");
  RigOptions o;
  o.params_dir = default_rig_params_dir();
  o.port = 0;
  o.link_dir = dir / "links";
  o.state_file = dir / "rig-state.json";
  {
    auto rig = VirtualRig::start(o);
    ASSERT_TRUE(rig) << rig.error().message;
    EXPECT_FALSE(rig.value()->endpoints().restored);
    rig.value()->chamber_server().with_model([](ats::thermal::SimulatedController& m) {
      m.set_setpoint_c(-20.0);
      m.set_running(true);
      return 0;
    });
    rig.value()->stop();  // saves one last time
  }
  const auto saved = load_rig_state(o.state_file);
  ASSERT_TRUE(saved) << saved.error().message;
  auto again = VirtualRig::start(o);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_TRUE(again.value()->endpoints().restored);
  const auto [setpoint_c, running, fixture_c] = again.value()->chamber_server().with_model(
      [](ats::thermal::SimulatedController& m) { return std::tuple{m.setpoint_c(), m.running(), m.product_temp_c()}; });
  EXPECT_NEAR(setpoint_c, -20.0, kExact);
  EXPECT_TRUE(running);
  double mean_c = 0.0;
  for (double t : saved->device_temps_c) mean_c += t / static_cast<double>(saved->device_temps_c.size());
  EXPECT_NEAR(fixture_c, saved->device_temps_c.empty() ? saved->fixture_temp_c : mean_c, kRestored_c);
}

}  // namespace rig_state_test
