// plan_chamber_test.cpp — the [chamber] section reaches the Modbus driver's
// endpoint and link configuration unchanged.
#include "ats/station/plan/plan_chamber.hpp"

#include <gtest/gtest.h>

using namespace ats::station;
using Transport = ats::thermal::ModbusEndpoint::Transport;

TEST(PlanChamber, ATcpLinkBecomesATcpEndpointWithItsUnitId) {
  ChamberLink link;
  link.transport = TcpEndpoint{"127.0.0.1", 15020};
  link.unit_id = 7;
  const auto ep = modbus_endpoint(link);
  EXPECT_EQ(ep.transport, Transport::tcp);
  EXPECT_EQ(ep.host, "127.0.0.1");
  EXPECT_EQ(ep.port, 15020);
  EXPECT_EQ(ep.unit_id, 7);
  EXPECT_EQ(ep.to_string(), "tcp://127.0.0.1:15020 unit 7");
}

TEST(PlanChamber, AnRtuLinkKeepsItsSerialFraming) {
  ChamberLink link;
  link.transport = RtuEndpoint{"/dev/ttyUSB1", 9600, 'E', 7, 2};
  const auto ep = modbus_endpoint(link);
  EXPECT_EQ(ep.transport, Transport::rtu);
  // The driver's own text of the endpoint: device @ baud, data bits, parity, stop bits, unit id.
  EXPECT_EQ(ep.to_string(), "rtu:/dev/ttyUSB1@9600 7E2 unit 1");
}

TEST(PlanChamber, TimeoutsRetriesAndBackoffCarryOverAndPassTheDriversCheck) {
  ChamberLink link;
  link.response_timeout_ms = 750;
  link.byte_timeout_ms = 40;
  link.retries = 4;
  link.backoff_ms = 120;
  const auto c = link_config(link);
  EXPECT_EQ(c.response_timeout_ms, 750);
  EXPECT_EQ(c.byte_timeout_ms, 40);
  EXPECT_EQ(c.retries, 4);
  EXPECT_EQ(c.backoff_ms, 120);
  EXPECT_TRUE(ats::thermal::validate(c).has_value());
}
