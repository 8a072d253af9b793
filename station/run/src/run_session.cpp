#include "ats/station/run/run_session.hpp"

#include "ats/station/instruments/espec_chamber.hpp"
#include "ats/station/plan/plan_chamber.hpp"
#include "ats/station/run/run_clock.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/espec_codec.hpp"
#include "ats/thermal/espec_protocol.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/register_map.hpp"

#include <charconv>

namespace ats::station {

std::string espec_endpoint(const Plan& plan) {
  if (const auto* tcp = std::get_if<TcpEndpoint>(&plan.chamber.transport))
    return "tcp://" + tcp->host + ":" + std::to_string(tcp->port);
  return std::get<RtuEndpoint>(plan.chamber.transport).device;
}

namespace run_session_espec {

SerialSettings espec_serial(const Plan& plan) {
  SerialSettings s;
  if (const auto* rtu = std::get_if<RtuEndpoint>(&plan.chamber.transport)) {
    s.baud = rtu->baud;
    s.parity = rtu->parity == 'E' ? Parity::even : rtu->parity == 'O' ? Parity::odd : Parity::none;
    s.data_bits = rtu->data_bits;
    s.stop_bits = rtu->stop_bits;
  }
  return s;
}

/// The rig's answer to SIM? ("SIM,<stepped|scaled>,<scale>,<sim s>,<control port>",
/// station/rig sim_espec_server.hpp); nullopt from a real controller ("NA:COMMAND ERR").
std::optional<std::pair<RigTime, int>> probe_espec_rig(EspecChamber& chamber) {
  auto reply = chamber.query("SIM?");
  if (!reply || !reply->starts_with("SIM,")) return std::nullopt;
  std::vector<std::string> f;
  std::size_t start = 4;
  for (std::size_t i = start; i <= reply->size(); ++i)
    if (i == reply->size() || (*reply)[i] == ',') f.push_back(reply->substr(start, i - start)), start = i + 1;
  if (f.size() != 4 || (f[0] != "stepped" && f[0] != "scaled")) return std::nullopt;
  auto scale = thermal::parse_espec_number(f[1], "SIM? scale");
  auto sim_s = thermal::parse_espec_number(f[2], "SIM? time");
  int port = 0;
  const auto [end, ec] = std::from_chars(f[3].data(), f[3].data() + f[3].size(), port);
  if (!scale || !sim_s || ec != std::errc() || port < 1 || port > 65535) return std::nullopt;
  return std::pair{RigTime{f[0] == "stepped", *scale, *sim_s}, port};
}

}  // namespace run_session_espec

thermal::Status open_station_links(const Plan& plan, ClockChoice clock,
                                   const std::optional<thermal::ModbusEndpoint>& chamber_override, StationLinks& out) {
  StationLinks links;
  const thermal::LinkConfig link = link_config(plan.chamber);
  // The rig's simulator control block (clock) and its time, when a rig answers.
  thermal::ModbusEndpoint control = chamber_override.value_or(modbus_endpoint(plan.chamber));
  std::optional<RigTime> rig;
  std::string chamber_name = control.to_string();

  if (plan.chamber.is_espec()) {
    if (chamber_override) return thermal::fatal("--chamber overrides a Modbus chamber's endpoint; this plan's chamber is "
                                                "ESPEC (protocol " + plan.chamber.protocol_name + "): edit its [chamber]");
    auto protocol = thermal::load_espec_protocol(plan.chamber.protocol_file.string());
    if (!protocol) return std::unexpected(protocol.error());
    auto chamber = open_espec_chamber(espec_endpoint(plan), run_session_espec::espec_serial(plan), *protocol, link);
    if (!chamber) return std::unexpected(chamber.error());
    chamber_name = chamber.value()->endpoint();
    if (clock != ClockChoice::real) {
      if (auto found = run_session_espec::probe_espec_rig(*chamber.value())) {
        rig = found->first;
        const auto* tcp = std::get_if<TcpEndpoint>(&plan.chamber.transport);
        control = thermal::ModbusEndpoint::tcp(tcp ? tcp->host : "127.0.0.1", found->second);
      }
    }
    links.chamber = std::move(chamber).value();
  } else {
    auto map = thermal::load_register_map(plan.chamber.register_map.string());
    if (!map) return std::unexpected(map.error());
    auto chamber = thermal::make_modbus_chamber(control, map.value(), link);
    if (!chamber) return std::unexpected(chamber.error());
    links.chamber = std::move(chamber).value();
    // Clock: probe the simulator control block on its own connection.
    if (clock != ClockChoice::real && control.transport == thermal::ModbusEndpoint::Transport::tcp) {
      thermal::ModbusLink probe(control, link);
      if (probe.connect()) rig = probe_rig_time(probe);
    }
  }

  if (clock == ClockChoice::rig && !rig)
    return thermal::fatal("--clock rig: no virtual rig answers at " + chamber_name + " (start `ats rig`)");
  if (rig && rig->stepped) {
    auto c = std::make_unique<RigSteppedClock>(control, link);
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
    ScpiPositionerOptions po;
    po.device = plan.positioner->device;
    po.serial.baud = plan.positioner->baud;
    auto positioner = std::make_unique<ScpiPositioner>(po);
    if (auto st = positioner->connect(); !st) return st;
    links.positioner = std::move(positioner);
  }
  out = std::move(links);
  return {};
}

}  // namespace ats::station
