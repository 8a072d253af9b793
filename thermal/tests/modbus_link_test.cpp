// modbus_link_test.cpp — endpoints in text form, link configuration checks,
// connection failures and reconnection after the peer went away.
#include "modbus_test_support.hpp"

#include "ats/thermal/modbus_link.hpp"

#include <modbus/modbus.h>

#include <gtest/gtest.h>

namespace ats::thermal {
namespace {

using testing::ServedChamber;
using testing::Wire;

TEST(ModbusEndpointText, TcpFormRoundTripsThroughParse) {
  const auto e = ModbusEndpoint::tcp("127.0.0.1", 1502, 7);
  EXPECT_EQ(e.to_string(), "tcp://127.0.0.1:1502 unit 7");
  auto p = parse_modbus_endpoint(e.to_string());
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p.value().transport, ModbusEndpoint::Transport::tcp);
  EXPECT_EQ(p.value().host, "127.0.0.1");
  EXPECT_EQ(p.value().port, 1502);
  EXPECT_EQ(p.value().unit_id, 7);
}

TEST(ModbusEndpointText, RtuFormCarriesDeviceBaudAndLineFormat) {
  auto p = parse_modbus_endpoint("rtu:/dev/ttyUSB0@9600 8E2 unit 3");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p.value().device, "/dev/ttyUSB0");
  EXPECT_EQ(p.value().baud, 9600);
  EXPECT_EQ(p.value().parity, 'E');
  EXPECT_EQ(p.value().stop_bits, 2);
  EXPECT_EQ(p.value().unit_id, 3);
  EXPECT_EQ(p.value().to_string(), "rtu:/dev/ttyUSB0@9600 8E2 unit 3");
}

TEST(ModbusEndpointText, DefaultsAreUnitOneAt19200Baud8N1) {
  auto p = parse_modbus_endpoint("rtu:/dev/ttyS0");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p.value().to_string(), "rtu:/dev/ttyS0@19200 8N1 unit 1");
}

TEST(ModbusEndpointText, BadTextNamesThePartThatIsWrong) {
  auto port = parse_modbus_endpoint("tcp://127.0.0.1:http");
  ASSERT_FALSE(port);
  EXPECT_NE(port.error().message.find("port"), std::string::npos) << port.error().message;
  auto unit = parse_modbus_endpoint("tcp://127.0.0.1:502 unit 300");
  ASSERT_FALSE(unit);
  EXPECT_NE(unit.error().message.find("unit"), std::string::npos) << unit.error().message;
  auto scheme = parse_modbus_endpoint("udp://127.0.0.1:502");
  ASSERT_FALSE(scheme);
  EXPECT_NE(scheme.error().message.find("expected"), std::string::npos) << scheme.error().message;
}

TEST(LinkConfigChecks, NegativeRetriesAndZeroTimeoutsAreRefusedByName) {
  LinkConfig c;
  c.retries = -1;
  auto st = validate(c);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("retries"), std::string::npos);
  c = LinkConfig{};
  c.response_timeout_ms = 0;
  auto st2 = validate(c);
  ASSERT_FALSE(st2);
  EXPECT_NE(st2.error().message.find("response_timeout_ms"), std::string::npos);
  EXPECT_TRUE(validate(LinkConfig{}));
}

TEST(ModbusConnection, NobodyListeningIsARetryableErrorNamingTheEndpoint) {
  int free_port = 0;
  {  // a port that was free a moment ago: nobody listens there now
    testing::FakeController model;
    ModbusServerConfig cfg;
    cfg.endpoint = ModbusEndpoint::tcp("127.0.0.1", 0);
    ChamberModbusServer probe(model, testing::builtin_map("generic"), cfg);
    ASSERT_TRUE(probe.start());
    free_port = probe.endpoint().port;
  }
  auto made = make_modbus_chamber(ModbusEndpoint::tcp("127.0.0.1", free_port), testing::builtin_map("generic"),
                                  testing::test_link());
  ASSERT_FALSE(made);
  EXPECT_EQ(kind_of(made), OutcomeKind::retryable);
  EXPECT_NE(made.error().message.find("127.0.0.1:" + std::to_string(free_port)), std::string::npos)
      << made.error().message;
}

TEST(ModbusConnection, MissingSerialDeviceIsFatal) {
  auto made = make_modbus_chamber(ModbusEndpoint::rtu("/dev/ats-no-such-tty"), testing::builtin_map("generic"),
                                  testing::test_link());
  ASSERT_FALSE(made);
  EXPECT_EQ(kind_of(made), OutcomeKind::fatal) << made.error().message;
  EXPECT_NE(made.error().message.find("/dev/ats-no-such-tty"), std::string::npos) << made.error().message;
}

TEST(ModbusConnection, InvalidLinkConfigIsFatalBeforeAnyIo) {
  LinkConfig bad = testing::test_link();
  bad.backoff_ms = -5;
  auto made = make_modbus_chamber(ModbusEndpoint::tcp("127.0.0.1", 1), testing::builtin_map("generic"), bad);
  ASSERT_FALSE(made);
  EXPECT_EQ(kind_of(made), OutcomeKind::fatal);
  EXPECT_NE(made.error().message.find("backoff_ms"), std::string::npos) << made.error().message;
}

TEST(ModbusConnection, ARetryReconnectsAfterTheServerRestarted) {
  // GIVEN a connected driver
  testing::FakeController model;
  const auto map = testing::builtin_map("watlow-f4");
  ModbusServerConfig cfg;
  cfg.endpoint = ModbusEndpoint::tcp("127.0.0.1", 0);
  auto first = std::make_unique<ChamberModbusServer>(model, map, cfg);
  ASSERT_TRUE(first->start());
  cfg.endpoint.port = first->endpoint().port;
  auto made = make_modbus_chamber(first->endpoint(), map, testing::test_link(2));
  ASSERT_TRUE(made) << made.error().message;
  auto chamber = std::move(made).value();
  auto* driver = static_cast<ModbusChamber*>(chamber.get());
  ASSERT_TRUE(chamber->read());
  // WHEN the server goes away (connection closed) and comes back on the same port
  first.reset();
  ChamberModbusServer second(model, map, cfg);
  ASSERT_TRUE(second.start());
  // THEN the next read succeeds through a retry that reopened the connection
  auto r = chamber->read();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(driver->link_stats().reconnects, 1);
}

}  // namespace
}  // namespace ats::thermal
