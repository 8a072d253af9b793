// plan_chamber.cpp — the plan's chamber link in the thermal driver's terms.
#include "ats/station/plan/plan_chamber.hpp"

namespace ats::station {

thermal::ModbusEndpoint modbus_endpoint(const ChamberLink& link) {
  thermal::ModbusEndpoint ep;
  if (const auto* tcp = std::get_if<TcpEndpoint>(&link.transport)) {
    ep.transport = thermal::ModbusEndpoint::Transport::tcp;
    ep.host = tcp->host;
    ep.port = tcp->port;
  } else {
    const auto& rtu = std::get<RtuEndpoint>(link.transport);
    ep.transport = thermal::ModbusEndpoint::Transport::rtu;
    ep.device = rtu.device;
    ep.baud = rtu.baud;
    ep.parity = rtu.parity;
    ep.data_bits = rtu.data_bits;
    ep.stop_bits = rtu.stop_bits;
  }
  ep.unit_id = link.unit_id;
  return ep;
}

thermal::LinkConfig link_config(const ChamberLink& link) {
  thermal::LinkConfig c;
  c.response_timeout_ms = link.response_timeout_ms;
  c.byte_timeout_ms = link.byte_timeout_ms;
  c.retries = link.retries;
  c.backoff_ms = link.backoff_ms;
  return c;
}

}  // namespace ats::station
