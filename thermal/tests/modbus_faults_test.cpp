// modbus_faults_test.cpp — exception replies, timeouts, dropped / corrupted
// replies, silence and alarms, injected via the C++ API and the control block.
#include "modbus_test_support.hpp"

#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/sim_control.hpp"

#include <modbus/modbus.h>

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace ats::thermal {
namespace {

using testing::ServedChamber;
using testing::Wire;
using WallClock = std::chrono::steady_clock;

double elapsed_ms(WallClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - t0).count();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(ModbusExceptions, ReadingAnAddressOutsideTheMapIsFatalAndNamesRegisterUnitAndEndpoint) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4"));
  ModbusLink link(served.client_endpoint, testing::test_link(3));
  std::uint16_t w[2];
  const auto t0 = WallClock::now();
  auto st = link.read_registers(RegisterType::holding, 101, 1, w, "probe");
  ASSERT_FALSE(st);
  EXPECT_EQ(kind_of(st), OutcomeKind::fatal);
  const auto& m = st.error().message;
  EXPECT_TRUE(contains(m, "holding 101")) << m;
  EXPECT_TRUE(contains(m, served.client_endpoint.to_string())) << m;
  EXPECT_TRUE(contains(m, "unit 1")) << m;
  EXPECT_TRUE(contains(m, modbus_strerror(EMBXILADD))) << m;
  EXPECT_TRUE(contains(m, "[1 attempt]")) << m << ": fatal errors are not retried";
  constexpr double kNoRetryBudgetMs = 150.0;  // one loopback round trip, far below one 200 ms timeout
  EXPECT_LT(elapsed_ms(t0), kNoRetryBudgetMs);
}

TEST(ModbusExceptions, NeighboursAndOverlongReadsAreRefusedWhileTheMappedRegisterReads) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4"));
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  std::uint16_t w[130];
  EXPECT_TRUE(link.read_registers(RegisterType::holding, 100, 1, w, "pv"));
  EXPECT_FALSE(link.read_registers(RegisterType::holding, 99, 1, w, "below pv"));
  EXPECT_FALSE(link.read_registers(RegisterType::holding, 100, 2, w, "pv and beyond"));
  EXPECT_FALSE(link.read_registers(RegisterType::input, 100, 1, w, "pv as input register"));
  EXPECT_FALSE(link.read_registers(RegisterType::holding, 65535, 1, w, "top address"));
  auto st = link.read_registers(RegisterType::holding, 0, 126, w, "too many");
  ASSERT_FALSE(st);
  EXPECT_EQ(kind_of(st), OutcomeKind::fatal) << st.error().message;
}

TEST(ModbusExceptions, UnsupportedFunctionCodeGetsIllegalFunction) {
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"));
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", served.client_endpoint.port);
  ASSERT_NE(ctx, nullptr);
  ASSERT_EQ(modbus_connect(ctx), 0);
  std::uint8_t bits[1];
  EXPECT_EQ(modbus_read_bits(ctx, 0, 1, bits), -1);  // FC01 coils: not a chamber register
  EXPECT_EQ(errno, EMBXILFUN);
  EXPECT_EQ(classify_modbus_errno(EMBXILFUN), OutcomeKind::fatal);
  modbus_close(ctx);
  modbus_free(ctx);
}

TEST(ModbusExceptions, WritingAReadOnlyRegisterOrHalfAFloatIsRefused) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4t"));
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  const std::uint16_t two[2] = {0, 0};
  auto pv = link.write_registers(2820, 2, two, "pv");
  ASSERT_FALSE(pv);
  EXPECT_TRUE(contains(pv.error().message, modbus_strerror(EMBXILADD))) << pv.error().message;
  EXPECT_FALSE(link.write_registers(2782, 1, two, "half of the setpoint float"));
  EXPECT_DOUBLE_EQ(served.fake([](testing::FakeController& m) { return m.sp_c; }), 20.0);
}

TEST(ModbusExceptions, RunRegisterRefusesValuesOtherThanRunAndStop) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4t"));
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  const std::uint16_t bogus = 11;
  auto st = link.write_registers(2730, 1, &bogus, "run");
  ASSERT_FALSE(st);
  EXPECT_TRUE(contains(st.error().message, modbus_strerror(EMBXILVAL))) << st.error().message;
}

class SilentServer : public ::testing::TestWithParam<Wire> {};

TEST_P(SilentServer, TimesOutRetryablyWithinTimeoutTimesAttemptsPlusBackoff) {
  ServedChamber served(GetParam(), testing::builtin_map("watlow-f4"));
  LinkConfig cfg;
  cfg.response_timeout_ms = 100;
  cfg.byte_timeout_ms = 50;
  cfg.retries = 2;
  cfg.backoff_ms = 20;
  auto made = make_modbus_chamber(served.client_endpoint, testing::builtin_map("watlow-f4"), cfg);
  ASSERT_TRUE(made) << made.error().message;
  auto chamber = std::move(made).value();
  served.server->go_silent_for_s(30.0);
  const auto t0 = WallClock::now();
  auto r = chamber->read();
  const double took_ms = elapsed_ms(t0);
  ASSERT_FALSE(r);
  EXPECT_EQ(kind_of(r), OutcomeKind::retryable);
  const auto& m = r.error().message;
  EXPECT_TRUE(contains(m, "holding 100")) << m;
  EXPECT_TRUE(contains(m, served.client_endpoint.to_string())) << m;
  EXPECT_TRUE(contains(m, modbus_strerror(ETIMEDOUT))) << m;
  EXPECT_TRUE(contains(m, "[3 attempts]")) << m;
  const double budget_ms = cfg.response_timeout_ms * (cfg.retries + 1) + cfg.backoff_ms * cfg.retries;
  constexpr double kSchedulingSlackMs = 150.0;  // 2 shared cores: thread wake-ups, select() granularity
  EXPECT_GE(took_ms, cfg.response_timeout_ms * (cfg.retries + 1) * 0.9);
  EXPECT_LE(took_ms, budget_ms + kSchedulingSlackMs);
  EXPECT_GE(served.server->stats().ignored_silent, 3);
}

INSTANTIATE_TEST_SUITE_P(TcpAndRtu, SilentServer, ::testing::Values(Wire::tcp, Wire::rtu),
                         [](const auto& info) { return std::string(testing::wire_name(info.param)); });

TEST(ModbusExceptions, AnRtuRequestForAnotherUnitIsIgnoredSoTheClientTimesOut) {
  ServedChamber served(Wire::rtu, testing::builtin_map("watlow-f4"));
  ModbusEndpoint other = served.client_endpoint;
  other.unit_id = 2;  // the server is unit 1
  ModbusLink link(other, testing::test_link(0));
  std::uint16_t w[1];
  auto st = link.read_registers(RegisterType::holding, 100, 1, w, "pv");
  ASSERT_FALSE(st);
  EXPECT_EQ(kind_of(st), OutcomeKind::retryable);
  EXPECT_TRUE(contains(st.error().message, "unit 2")) << st.error().message;
  EXPECT_EQ(served.server->stats().requests, 0);
}

TEST(ModbusFaults, EveryReplyDroppedIsRetryableAndCounted) {
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"));
  served.server->set_drop_reply_percent(100.0);
  ModbusLink link(served.client_endpoint, testing::test_link(1));
  std::uint16_t w[2];
  auto st = link.read_registers(RegisterType::input, 0, 2, w, "pv");
  ASSERT_FALSE(st);
  EXPECT_EQ(kind_of(st), OutcomeKind::retryable);
  EXPECT_EQ(served.server->stats().dropped, 2);  // retries + 1 attempts, each dropped
}

TEST(ModbusFaults, SomeRepliesDroppedAreRecoveredByTheConfiguredRetries) {
  ModbusServerConfig cfg;
  cfg.fault_seed = 42;
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"), cfg);
  served.server->set_drop_reply_percent(20.0);
  LinkConfig link_cfg = testing::test_link(6);
  link_cfg.response_timeout_ms = 50;  // a dropped reply costs one timeout: keep the test fast
  auto chamber = make_modbus_chamber(served.client_endpoint, testing::builtin_map("generic"), link_cfg).value();
  const auto before = served.server->stats();  // the connect check made its own transactions
  constexpr int kReads = 30;  // generic: 2 transactions per read → 60 requests, ~12 dropped
  for (int i = 0; i < kReads; ++i) ASSERT_TRUE(chamber->read()) << "read " << i;
  const auto s = served.server->stats();
  EXPECT_GT(s.dropped, before.dropped);
  EXPECT_EQ(s.replies - before.replies, 2 * kReads);
}

class CorruptReplies : public ::testing::TestWithParam<Wire> {};

TEST_P(CorruptReplies, AreDetectedAsRetryableErrorsWithTheLibmodbusReason) {
  ServedChamber served(GetParam(), testing::builtin_map("watlow-f4"));
  served.server->set_corrupt_reply_percent(100.0);
  ModbusLink link(served.client_endpoint, testing::test_link(1));
  std::uint16_t w[1];
  auto st = link.read_registers(RegisterType::holding, 100, 1, w, "pv");
  ASSERT_FALSE(st);
  EXPECT_EQ(kind_of(st), OutcomeKind::retryable) << st.error().message;
  const int expected = GetParam() == Wire::rtu ? EMBBADCRC : EMBBADDATA;
  EXPECT_TRUE(contains(st.error().message, modbus_strerror(expected))) << st.error().message;
  EXPECT_EQ(served.server->stats().corrupted, 2);
  served.server->set_corrupt_reply_percent(0.0);
  EXPECT_TRUE(link.read_registers(RegisterType::holding, 100, 1, w, "pv")) << "link recovers";
}

INSTANTIATE_TEST_SUITE_P(TcpAndRtu, CorruptReplies, ::testing::Values(Wire::tcp, Wire::rtu),
                         [](const auto& info) { return std::string(testing::wire_name(info.param)); });

TEST(SimControlBlock, FaultsSetOverModbusApplyToTheMapButNotToTheBlock) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4"));
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  const std::uint16_t hundred = 100;
  ASSERT_TRUE(link.write_registers(sim_control::kDropPercent, 1, &hundred, "drop"));
  std::uint16_t w[sim_control::kCount];
  auto pv = link.read_registers(RegisterType::holding, 100, 1, w, "pv");
  ASSERT_FALSE(pv);
  EXPECT_EQ(kind_of(pv), OutcomeKind::retryable);
  ASSERT_TRUE(link.read_registers(RegisterType::holding, sim_control::kBase, sim_control::kCount, w, "block"));
  EXPECT_EQ(w[sim_control::kDropPercent - sim_control::kBase], 100);
  EXPECT_EQ(w[sim_control::kBlockVersion - sim_control::kBase], sim_control::kVersion);
}

TEST(SimControlBlock, AlarmBitsWrittenThereAreReadByTheDriver) {
  ServedChamber served(Wire::tcp, testing::builtin_map("eurotherm-3200"));
  auto chamber = make_modbus_chamber(served.client_endpoint, testing::builtin_map("eurotherm-3200"), testing::test_link()).value();
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  const std::uint16_t bits = 0x0102;
  ASSERT_TRUE(link.write_registers(sim_control::kAlarmBits, 1, &bits, "alarm"));
  EXPECT_EQ(chamber->read().value().alarm_bits, 0x0102u);
}

TEST(SimControlBlock, SilenceRequestedThereStartsAfterTheReply) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4"));
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  const std::uint16_t one_s = 1;
  ASSERT_TRUE(link.write_registers(sim_control::kSilentForS, 1, &one_s, "silent"));
  std::uint16_t w[1];
  auto st = link.read_registers(RegisterType::holding, 100, 1, w, "pv");
  ASSERT_FALSE(st);
  EXPECT_TRUE(contains(st.error().message, modbus_strerror(ETIMEDOUT))) << st.error().message;
}

TEST(SimControlBlock, HalfAnAdvanceAndReadOnlyRegistersAreRefused) {
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"));
  ModbusLink link(served.client_endpoint, testing::test_link(0));
  const std::uint16_t v = 5;
  EXPECT_FALSE(link.write_registers(sim_control::kAdvanceMs + 1, 1, &v, "low half of advance"));
  EXPECT_FALSE(link.write_registers(sim_control::kSimTimeMs, 1, &v, "sim time"));
  const std::uint16_t too_much = 101;
  EXPECT_FALSE(link.write_registers(sim_control::kDropPercent, 1, &too_much, "drop 101 %"));
  EXPECT_DOUBLE_EQ(served.server->sim_time_s(), 0.0);
}

TEST(SimulatedTime, ScaledModeAdvancesByWallTimeTimesScale) {
  ModbusServerConfig cfg;
  cfg.time_mode = SimTimeMode::scaled;
  cfg.time_scale = 600.0;
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"), cfg);
  const auto t0 = WallClock::now();
  const double sim0 = served.server->sim_time_s();
  constexpr auto kWallSpan = std::chrono::milliseconds(300);
  std::this_thread::sleep_for(kWallSpan);
  const double sim1 = served.server->sim_time_s();
  const double wall_s = elapsed_ms(t0) / 1000.0;
  // Both samples see the model as of the server's last tick (every ~10 ms),
  // which may lag the sample by one loop + scheduling on shared cores.
  constexpr double kTickLagS = 0.1;
  EXPECT_LE(sim1 - sim0, cfg.time_scale * (wall_s + kTickLagS));
  EXPECT_GE(sim1 - sim0, cfg.time_scale * (wall_s - kTickLagS));
}

TEST(SimulatedTime, SteppedModeStandsStillWithoutAdvances) {
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(served.server->sim_time_s(), 0.0);
  served.server->advance_sim_time_s(2.5);
  EXPECT_DOUBLE_EQ(served.server->sim_time_s(), 2.5);
}

}  // namespace
}  // namespace ats::thermal
