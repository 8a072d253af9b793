// Trust nothing the controller says: plausibility of readings, the connect-time
// check of the map against the controller, and the read-back after every write —
// over real Modbus TCP against the project's server with its word-order fault
// (sim_control::kWordOrderSwapped), and with doubles for what the server cannot do.
#include "modbus_test_support.hpp"
#include "ats/thermal/chamber_check.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

namespace ats::thermal {
namespace chamber_check_test {

using testing::FakeController;
using testing::ServedChamber;
using testing::Wire;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(PlausibleTemperature, RefusesWhatAWordOrderMismatchMakesOfRealValues) {
  EXPECT_TRUE(plausible_temp_c(20.0));
  EXPECT_TRUE(plausible_temp_c(0.0));
  EXPECT_TRUE(plausible_temp_c(-100.0));
  EXPECT_TRUE(plausible_temp_c(200.0));
  EXPECT_FALSE(plausible_temp_c(2.35e-41));  // +20.0 °C with its words swapped (the issue's +0.00 °C)
  EXPECT_FALSE(plausible_temp_c(6e34));      // the setpoints after a swapped write
  EXPECT_FALSE(plausible_temp_c(200.1));
  EXPECT_FALSE(plausible_temp_c(NAN));
  EXPECT_FALSE(plausible_temp_c(-INFINITY));
  EXPECT_TRUE(plausible_temp_c(static_cast<double>(FLT_MIN)));
  EXPECT_NE(implausible_temp_reason(2.35e-41).find("subnormal"), std::string::npos);
}

TEST(ConnectCheck, AWordOrderMismatchIsRefusedBeforeAnythingIsWrittenWithAMessageNamingIt) {
  // GIVEN the F4T map (Low-High, "little") and a controller set to High-Low
  const RegisterMap map = testing::builtin_map("watlow-f4t");
  ServedChamber served(Wire::tcp, map);
  served.fake([](FakeController& m) { m.air_c = 20.0; m.sp_c = 20.0; return 0; });  // exact values: words 41A0 0000
  served.server->set_word_order_swapped(true);
  // WHEN the station connects
  auto chamber = make_modbus_chamber(served.client_endpoint, map, testing::test_link());
  // THEN a configuration error that names the word order and the setting; nothing reached the setpoint
  ASSERT_FALSE(chamber);
  EXPECT_EQ(chamber.error().kind, OutcomeKind::fatal);
  const std::string& m = chamber.error().message;
  EXPECT_TRUE(contains(m, "word order")) << m;
  EXPECT_TRUE(contains(m, "+20.00 °C with word_order \"big\"")) << m;
  EXPECT_TRUE(contains(m, "Modbus Word Order")) << m;
  EXPECT_EQ(served.fake([](FakeController& f) { return f.setpoint_writes; }), 0);
  EXPECT_FALSE(served.fake([](FakeController& f) { return f.run; }));  // the loop was never started
}

TEST(ConnectCheck, AValueWhoseSwappedWordsAreOutOfRangeIsRefusedToo) {
  const RegisterMap map = testing::builtin_map("watlow-f4t");
  ServedChamber served(Wire::tcp, map);
  served.fake([](FakeController& m) { m.air_c = 23.5; m.sp_c = 25.3; return 0; });  // 25.3 swapped: 2.7e23
  served.server->set_word_order_swapped(true);
  auto chamber = make_modbus_chamber(served.client_endpoint, map, testing::test_link());
  ASSERT_FALSE(chamber);
  EXPECT_TRUE(contains(chamber.error().message, "word order")) << chamber.error().message;
  EXPECT_EQ(served.fake([](FakeController& f) { return f.setpoint_writes; }), 0);
}

TEST(ConnectCheck, AMatchingControllerGetsOneTestWriteOfTheSetpointItAlreadyHolds) {
  const RegisterMap map = testing::builtin_map("watlow-f4t");
  ServedChamber served(Wire::tcp, map);
  served.fake([](FakeController& m) { m.sp_c = 31.25; return 0; });
  auto chamber = make_modbus_chamber(served.client_endpoint, map, testing::test_link());
  ASSERT_TRUE(chamber) << chamber.error().message;
  EXPECT_EQ(served.fake([](FakeController& f) { return f.setpoint_writes; }), 1);
  EXPECT_DOUBLE_EQ(served.fake([](FakeController& f) { return f.sp_c; }), 31.25);  // nothing moved
}

TEST(ReadBack, AnInt16ControllerHoldsTheSetpointRoundedToItsResolution) {
  // Watlow F4: int16 tenths. 25.37 °C is held as 25.4 °C: within the 0.1 °C resolution, accepted,
  // and the value returned is what the controller holds (what chamber_log stores).
  const RegisterMap map = testing::builtin_map("watlow-f4");
  ServedChamber served(Wire::tcp, map);
  auto chamber = make_modbus_chamber(served.client_endpoint, map, testing::test_link());
  ASSERT_TRUE(chamber) << chamber.error().message;
  EXPECT_DOUBLE_EQ(chamber.value()->setpoint_resolution_c(25.37), 0.1);
  auto held = chamber.value()->apply_setpoint_c(25.37);
  ASSERT_TRUE(held) << held.error().message;
  EXPECT_NEAR(held.value(), 25.4, 1e-9);
}

/// Writes are acknowledged, but the controller holds its own value (a clamp, a
/// different register behind the address): what read-back must catch.
class HoldsSomethingElse final : public Chamber {
 public:
  Result<ChamberReading> read() override {
    ChamberReading r;
    r.air_temp_c = 20.0;
    r.setpoint_c = held_c;
    r.running = true;
    return r;
  }
  Status write_setpoint_c(double sp) override {
    held_c = std::min(sp, 30.0);  // a controller-side SP high limit of +30 °C
    return {};
  }
  bool has_ramp_rate() const override { return false; }
  Status write_ramp_rate_c_per_min(double) override { return fatal("no ramp"); }
  Status start() override { return {}; }
  Status stop() override { return {}; }
  std::string endpoint() const override { return "double://clamps"; }
  double held_c = 20.0;
};

TEST(ReadBack, AControllerThatDoesNotHoldWhatWasWrittenIsAFatalConfigurationError) {
  HoldsSomethingElse c;
  ASSERT_TRUE(c.apply_setpoint_c(25.0));
  auto r = c.apply_setpoint_c(35.0);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, OutcomeKind::fatal);
  EXPECT_TRUE(contains(r.error().message, "holds +30")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "word order")) << r.error().message;  // the generic list of causes
}

TEST(FaultModes, TheControlBlockSwitchesWordOrderAndPanelAsMbpollWould) {
  // The same faults through the control block (what `mbpoll -r 9013 / 9014` writes).
  const RegisterMap map = testing::builtin_map("watlow-f4t");
  ServedChamber served(Wire::tcp, map);
  served.fake([](FakeController& m) { m.run = true; m.air_c = 20.0; return 0; });
  ModbusLink link(served.client_endpoint, testing::test_link());
  const std::uint16_t one = 1, locked = sim_control::kPanelOffLocked;
  ASSERT_TRUE(link.write_registers(sim_control::kWordOrderSwapped, 1, &one, "swap"));
  std::uint16_t w[2];
  ASSERT_TRUE(link.read_registers(RegisterType::holding, 2820, 2, w, "pv"));
  EXPECT_EQ(w[0], 0x41A0);  // high word first now: the map's little order is broken
  EXPECT_EQ(w[1], 0x0000);
  ASSERT_TRUE(link.write_registers(sim_control::kPanel, 1, &locked, "panel"));
  EXPECT_FALSE(served.fake([](FakeController& f) { return f.run; }));
  const std::uint16_t auto_mode = 10;
  ASSERT_TRUE(link.write_registers(2730, 1, &auto_mode, "run"));  // acknowledged ...
  EXPECT_FALSE(served.fake([](FakeController& f) { return f.run; }));  // ... and ignored: panel lock
}

}  // namespace chamber_check_test
}  // namespace ats::thermal
