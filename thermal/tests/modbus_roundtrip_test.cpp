// modbus_roundtrip_test.cpp — driver ↔ simulator server for every shipped
// register map, over loopback Modbus TCP and over a pty with Modbus RTU.
#include "modbus_test_support.hpp"

#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include <gtest/gtest.h>

namespace ats::thermal {
namespace {

using testing::FakeController;
using testing::ServedChamber;
using testing::Wire;

// A temperature travels through the map's encoding: int16 tenths quantise
// to 0.05 °C at worst; float32 keeps ~1e-5 °C at these magnitudes.
double quantum_c(const RegisterSpec& s) {
  return s.encoding == Encoding::float32 ? 1e-4 : s.scale / 2.0 + 1e-9;
}

struct Case {
  std::string map_name;
  Wire wire;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.map_name << " over " << testing::wire_name(c.wire); }

class ChamberOverModbus : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    map = testing::builtin_map(GetParam().map_name);
    served = std::make_unique<ServedChamber>(GetParam().wire, map);
    auto made = make_modbus_chamber(served->client_endpoint, map, testing::test_link());
    ASSERT_TRUE(made) << made.error().message;
    chamber = std::move(made).value();
  }
  RegisterMap map;
  std::unique_ptr<ServedChamber> served;
  std::unique_ptr<Chamber> chamber;
};

TEST_P(ChamberOverModbus, ReadReturnsTheSimulatorsProcessValueAndSetpoint) {
  served->fake([](FakeController& m) {
    m.air_c = -12.3;
    m.sp_c = 45.6;
    return 0;
  });
  auto r = chamber->read();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r.value().air_temp_c, -12.3, quantum_c(map.pv));
  EXPECT_NEAR(r.value().setpoint_c, 45.6, quantum_c(map.setpoint));
  EXPECT_FALSE(r.value().running);
  EXPECT_EQ(r.value().has_product_temp, map.product_temp.has_value());
  if (map.product_temp) {
    EXPECT_NEAR(r.value().product_temp_c, -12.3 - FakeController::kProductOffsetC, quantum_c(*map.product_temp));
  }
}

TEST_P(ChamberOverModbus, WrittenSetpointReachesTheSimulator) {
  ASSERT_TRUE(chamber->write_setpoint_c(-38.7));
  const double sp = served->fake([](FakeController& m) { return m.sp_c; });
  EXPECT_NEAR(sp, -38.7, quantum_c(map.setpoint));
  auto r = chamber->read();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r.value().setpoint_c, -38.7, quantum_c(map.setpoint));
}

TEST_P(ChamberOverModbus, StartAndStopSwitchTheControllerLoop) {
  ASSERT_TRUE(chamber->start());
  EXPECT_TRUE(served->fake([](FakeController& m) { return m.run; }));
  EXPECT_TRUE(chamber->read().value().running);
  ASSERT_TRUE(chamber->stop());
  EXPECT_FALSE(served->fake([](FakeController& m) { return m.run; }));
  EXPECT_FALSE(chamber->read().value().running);
}

TEST_P(ChamberOverModbus, RampRateIsWrittenWhenTheMapHasOneAndRefusedOtherwise) {
  auto st = chamber->write_ramp_rate_c_per_min(1.5);
  if (chamber->has_ramp_rate()) {
    ASSERT_TRUE(st) << st.error().message;
    EXPECT_NEAR(served->fake([](FakeController& m) { return m.ramp_c_per_min; }), 1.5,
                quantum_c(*map.ramp_rate));
  } else {
    ASSERT_FALSE(st);
    EXPECT_EQ(kind_of(st), OutcomeKind::fatal);
  }
}

TEST_P(ChamberOverModbus, RaisedAlarmBitsAreReadWhenTheMapHasAnAlarmWord) {
  served->server->raise_alarm_bits(0x0005);
  auto r = chamber->read();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r.value().alarm_bits, map.alarm ? 0x0005u : 0u);
}

TEST_P(ChamberOverModbus, SteppedTimeAdvancesOnlyWhenTheClientWritesTheControlBlock) {
  // GIVEN a running controller in stepped mode, 10 °C below its setpoint
  served->fake([](FakeController& m) {
    m.air_c = 10.0;
    m.sp_c = 20.0;
    m.run = true;
    return 0;
  });
  ModbusLink control(served->client_endpoint, testing::test_link());
  std::uint16_t before[2];
  ASSERT_TRUE(control.read_registers(RegisterType::holding, sim_control::kSimTimeMs, 2, before, "sim time"));
  // WHEN the client advances 30 s (30000 ms, high word first)
  std::uint16_t advance[2];
  split_u32(30000, WordOrder::big, advance);
  ASSERT_TRUE(control.write_registers(sim_control::kAdvanceMs, 2, advance, "advance"));
  // THEN simulated time moved by exactly 30 s and the air by slew · 30 s
  std::uint16_t after[2];
  ASSERT_TRUE(control.read_registers(RegisterType::holding, sim_control::kSimTimeMs, 2, after, "sim time"));
  EXPECT_EQ(join_u32(after, WordOrder::big) - join_u32(before, WordOrder::big), 30000u);
  auto r = chamber->read();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r.value().air_temp_c, 10.0 + FakeController::kSlewCPerS * 30.0, quantum_c(map.pv));
  // and the model was advanced in sub-steps no longer than max_step_s
  EXPECT_LE(served->fake([](FakeController& m) { return m.largest_step_s; }),
            ModbusServerConfig{}.max_step_s);
}

// Float word orders over the wire: F4T is little (CDAB), generic big (ABCD).
// Values exactly representable in float32 must come back bit-identical.
class FloatWordOrder : public ::testing::TestWithParam<std::string> {};

TEST_P(FloatWordOrder, RepresentableSetpointsAndReadingsRoundTripExactly) {
  const auto map = testing::builtin_map(GetParam());
  ASSERT_EQ(map.setpoint.encoding, Encoding::float32);
  ServedChamber served(Wire::tcp, map);
  auto chamber = make_modbus_chamber(served.client_endpoint, map, testing::test_link()).value();
  for (double v : {-40.25, 0.0, 37.375, 71.5, 1.0 / 1024.0}) {
    ASSERT_TRUE(chamber->write_setpoint_c(v));
    EXPECT_EQ(served.fake([](FakeController& m) { return m.sp_c; }), v);
    served.fake([v](FakeController& m) { return m.air_c = -v; });
    auto r = chamber->read();
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r.value().setpoint_c, v);
    EXPECT_EQ(r.value().air_temp_c, -v);
  }
}

INSTANTIATE_TEST_SUITE_P(BigAndLittle, FloatWordOrder, ::testing::Values("generic", "watlow-f4t"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const auto& n : builtin_register_map_names())
    for (Wire w : {Wire::tcp, Wire::rtu}) cases.push_back({n, w});
  return cases;
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.map_name + "_" + testing::wire_name(info.param.wire);
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(EveryMapEveryWire, ChamberOverModbus, ::testing::ValuesIn(all_cases()), case_name);

}  // namespace
}  // namespace ats::thermal
