// modbus_server_sim_silence_test.cpp — the simulator's outage in simulated
// time (sim_control::kSilentUntilSimMs / silence_until_sim_s): the controller
// map stops answering until simulated time reaches an instant, while the
// control block keeps answering so a stepped-time client can advance through it.
#include "modbus_test_support.hpp"

#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include <gtest/gtest.h>

namespace ats::thermal {
namespace {

using testing::ServedChamber;
using testing::Wire;

// Short response timeout: every request to the silent map costs one of these in wall time.
LinkConfig fast_link() {
  LinkConfig c = testing::test_link(/*retries=*/0);
  c.response_timeout_ms = 30;
  return c;
}

Status write_u32(ModbusLink& link, int address, std::uint32_t value) {
  std::uint16_t w[2];
  split_u32(value, WordOrder::big, w);
  return link.write_registers(address, 2, w, "control");
}

std::uint32_t read_u32(ModbusLink& link, int address) {
  std::uint16_t w[2] = {0, 0};
  const Status st = link.read_registers(RegisterType::holding, address, 2, w, "control");
  if (!st) throw std::runtime_error(st.error().message);
  return join_u32(w, WordOrder::big);
}

TEST(SimTimeSilence, TheMapIsSilentUntilTheSimulatedInstantWhileTheControlBlockAdvancesTime) {
  // GIVEN a stepped-time server with the generic map at simulated time 0
  const auto map = testing::builtin_map("generic");
  ServedChamber served(Wire::tcp, map);
  auto chamber = make_modbus_chamber(served.client_endpoint, map, fast_link()).value();
  ModbusLink control(served.client_endpoint, fast_link());
  ASSERT_TRUE(chamber->read());

  // WHEN a client writes "silent until 30 s" into the control block
  ASSERT_TRUE(write_u32(control, sim_control::kSilentUntilSimMs, 30000));

  // THEN the map times out (retryable), the control block still answers and reads the instant back
  auto r = chamber->read();
  ASSERT_FALSE(r);
  EXPECT_EQ(kind_of(r), OutcomeKind::retryable) << r.error().message;
  EXPECT_EQ(read_u32(control, sim_control::kSilentUntilSimMs), 30000u);
  EXPECT_DOUBLE_EQ(served.server->silent_until_sim_s(), 30.0);

  // ... one millisecond before the instant it is still silent
  ASSERT_TRUE(write_u32(control, sim_control::kAdvanceMs, 29999));
  EXPECT_FALSE(chamber->read());

  // ... and at the instant it answers again; the register reads 0 (no silence in force)
  ASSERT_TRUE(write_u32(control, sim_control::kAdvanceMs, 1));
  auto back = chamber->read();
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(read_u32(control, sim_control::kSilentUntilSimMs), 0u);
  EXPECT_EQ(served.server->silent_until_sim_s(), 0.0);
  EXPECT_GE(served.server->stats().ignored_silent, 2);
}

TEST(SimTimeSilence, TheCxxCallSilencesTheMapAndAPastInstantEndsTheSilence) {
  // GIVEN a server at simulated time 10 s
  const auto map = testing::builtin_map("generic");
  ServedChamber served(Wire::tcp, map);
  served.server->advance_sim_time_s(10.0);
  auto chamber = make_modbus_chamber(served.client_endpoint, map, fast_link()).value();

  // WHEN silenced until 20 s through the C++ API
  served.server->silence_until_sim_s(20.0);
  // THEN the map does not answer; the same call with a past instant ends the silence at once
  EXPECT_FALSE(chamber->read());
  served.server->silence_until_sim_s(5.0);
  EXPECT_EQ(served.server->silent_until_sim_s(), 0.0);
  EXPECT_TRUE(chamber->read());
}

TEST(SimTimeSilence, WritingHalfOfTheSilenceInstantIsRefusedAsAnIllegalAddress) {
  // GIVEN a server; WHEN a client writes only the high word of silent_until_sim_ms (FC06)
  const auto map = testing::builtin_map("generic");
  ServedChamber served(Wire::tcp, map);
  ModbusLink control(served.client_endpoint, fast_link());
  const std::uint16_t high = 1;
  const Status st = control.write_registers(sim_control::kSilentUntilSimMs, 1, &high, "half");
  // THEN the server refuses it (exception reply → fatal) and nothing is silenced
  ASSERT_FALSE(st);
  EXPECT_EQ(kind_of(st), OutcomeKind::fatal);
  EXPECT_NE(st.error().message.find("Illegal data address"), std::string::npos) << st.error().message;
  EXPECT_EQ(served.server->silent_until_sim_s(), 0.0);
}

TEST(SimTimeSilence, TheControlBlockReportsItsLayoutVersion) {
  const auto map = testing::builtin_map("generic");
  ServedChamber served(Wire::tcp, map);
  ModbusLink control(served.client_endpoint, fast_link());
  std::uint16_t v = 0;
  ASSERT_TRUE(control.read_registers(RegisterType::holding, sim_control::kBlockVersion, 1, &v, "version"));
  EXPECT_EQ(v, 3);  // 3: word-order and panel faults (9013, 9014)
}

}  // namespace
}  // namespace ats::thermal
