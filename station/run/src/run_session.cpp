#include "ats/station/run/run_session.hpp"

#include "ats/station/run/run_clock.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/register_map.hpp"

namespace ats::station {

thermal::ModbusEndpoint chamber_endpoint(const Plan& plan) {
  thermal::ModbusEndpoint e;
  if (const auto* tcp = std::get_if<TcpEndpoint>(&plan.chamber.transport)) {
    e = thermal::ModbusEndpoint::tcp(tcp->host, tcp->port, plan.chamber.unit_id);
  } else {
    const auto& rtu = std::get<RtuEndpoint>(plan.chamber.transport);
    e = thermal::ModbusEndpoint::rtu(rtu.device, rtu.baud, plan.chamber.unit_id);
    e.parity = rtu.parity;
    e.data_bits = rtu.data_bits;
    e.stop_bits = rtu.stop_bits;
  }
  return e;
}

thermal::LinkConfig chamber_link_config(const Plan& plan) {
  thermal::LinkConfig c;
  c.response_timeout_ms = plan.chamber.response_timeout_ms;
  c.retries = plan.chamber.retries;
  c.backoff_ms = plan.chamber.backoff_ms;
  return c;
}

thermal::Status open_station_links(const Plan& plan, ClockChoice clock,
                                   const std::optional<thermal::ModbusEndpoint>& chamber_override, StationLinks& out) {
  StationLinks links;
  const thermal::ModbusEndpoint endpoint = chamber_override.value_or(chamber_endpoint(plan));
  const thermal::LinkConfig link = chamber_link_config(plan);

  auto map = thermal::load_register_map(plan.chamber.register_map.string());
  if (!map) return std::unexpected(map.error());
  auto chamber = thermal::make_modbus_chamber(endpoint, map.value(), link);
  if (!chamber) return std::unexpected(chamber.error());
  links.chamber = std::move(chamber).value();

  // Clock: probe the simulator control block on its own connection.
  std::optional<RigTime> rig;
  if (clock != ClockChoice::real && endpoint.transport == thermal::ModbusEndpoint::Transport::tcp) {
    thermal::ModbusLink probe(endpoint, link);
    if (probe.connect()) rig = probe_rig_time(probe);
  }
  if (clock == ClockChoice::rig && !rig)
    return thermal::fatal("--clock rig: no virtual rig answers at " + endpoint.to_string() + " (start `ats rig`)");
  if (rig && rig->stepped) {
    auto c = std::make_unique<RigSteppedClock>(endpoint, link);
    if (auto st = c->connect(); !st) return st;
    links.clock = std::move(c);
    links.clock_name = "rig-stepped";
    links.wait_slice_s = 1e9;  // never sliced: one advance per deadline
  } else if (rig) {
    links.clock = std::make_unique<RigScaledClock>(rig->sim_time_s, rig->time_scale);
    links.clock_name = "rig-scaled x" + std::to_string(static_cast<int>(rig->time_scale));
    links.wait_slice_s = 0.2 * rig->time_scale;
  } else {
    links.clock = std::make_unique<thermal::RealClock>();
    links.clock_name = "real";
  }

  ScpiScannerOptions so;
  so.device = plan.scanner.device;
  so.serial.baud = plan.scanner.baud;
  so.mains_hz = plan.scanner.mains_hz;
  so.settle_s = plan.scanner.settle_ms / 1000.0;
  auto scanner = std::make_unique<ScpiScanner>(so);
  if (auto st = scanner->connect(); !st) return st;
  links.scanner = std::move(scanner);

  if (plan.positioner) {
    SerialPositionerOptions po;
    po.device = plan.positioner->device;
    po.serial.baud = plan.positioner->baud;
    auto positioner = std::make_unique<SerialPositioner>(po);
    if (auto st = positioner->connect(); !st) return st;
    links.positioner = std::move(positioner);
  }
  out = std::move(links);
  return {};
}

}  // namespace ats::station
