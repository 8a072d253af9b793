// modbus_chamber_model_test.cpp — the real chamber physics (ChamberModel)
// behind the Modbus server, driven by the Modbus driver in stepped time: the
// composition the rig uses.
#include "modbus_test_support.hpp"

#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include <gtest/gtest.h>

namespace ats::thermal {
namespace {

TEST(ChamberModelOverModbus, SetpointWrittenOverTcpHeatsTheAirAndTheProductLagsBehind) {
  // GIVEN the physics model at 20 °C served with the generic map, stepped time
  ChamberParams params;
  ChamberModel model(params, 1);
  const auto map = testing::builtin_map("generic");
  ModbusServerConfig cfg;
  cfg.endpoint = ModbusEndpoint::tcp("127.0.0.1", 0);
  ChamberModbusServer server(model, map, cfg);
  ASSERT_TRUE(server.start());
  auto chamber = make_modbus_chamber(server.endpoint(), map, testing::test_link()).value();
  ModbusLink control(server.endpoint(), testing::test_link());

  // WHEN the station writes 40 °C, starts the loop and advances 30 simulated minutes
  ASSERT_TRUE(chamber->write_setpoint_c(40.0));
  ASSERT_TRUE(chamber->start());
  constexpr std::uint32_t kAdvanceMs = 30u * 60u * 1000u;
  std::uint16_t words[2];
  split_u32(kAdvanceMs, WordOrder::big, words);
  ASSERT_TRUE(control.write_registers(sim_control::kAdvanceMs, 2, words, "advance"));

  // THEN the air has reached the setpoint and the product probe is on its way
  auto r = chamber->read();
  ASSERT_TRUE(r) << r.error().message;
  // The air PID (kp 400 W/K, 3 kW heater, 20 kJ/K air) settles within minutes;
  // 2 °C covers any remaining overshoot plus sensor noise (0.05 °C rms).
  constexpr double kAirSettledTolC = 2.0;
  EXPECT_NEAR(r.value().air_temp_c, 40.0, kAirSettledTolC);
  EXPECT_NEAR(r.value().setpoint_c, 40.0, 1e-4);
  EXPECT_TRUE(r.value().running);
  ASSERT_TRUE(r.value().has_product_temp);
  // Fixture τ = 600 s: after 1800 s it has covered most of the 20 K step but not all of it.
  EXPECT_GT(r.value().product_temp_c, 30.0);
  EXPECT_LT(r.value().product_temp_c, r.value().air_temp_c);
  EXPECT_NEAR(server.sim_time_s(), 1800.0, params.step_s);
}

}  // namespace
}  // namespace ats::thermal
