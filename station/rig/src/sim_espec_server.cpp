// sim_espec_server.cpp — the ESPEC simulator on a pty (sim_espec_server.hpp).
#include "ats/station/rig/sim_espec_server.hpp"

#include "ats/station/rig/rig.hpp"

#include <cstdio>

namespace ats::station {

SimEspecServer::SimEspecServer(thermal::ChamberModbusServer& server, double time_scale,
                               const thermal::EspecProtocol& protocol, thermal::EspecSimOptions options)
    : server_(server), time_scale_(time_scale), sim_(protocol, std::move(options)) {}

thermal::Status SimEspecServer::start(const std::string& link_path) {
  return lines_.start(link_path, [this](const std::string& line) { handle(line); });
}

void SimEspecServer::set_ignore_setpoints(bool ignore) {
  std::lock_guard lock(mutex_);
  sim_.set_ignore_setpoints(ignore);
}

void SimEspecServer::set_silent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

void SimEspecServer::handle(const std::string& line) {
  std::string reply;
  std::lock_guard lock(mutex_);
  if (silent_) return;
  if (line == "SIM?") {
    const bool stepped = server_.time_mode() == thermal::SimTimeMode::stepped;
    char buf[128];
    std::snprintf(buf, sizeof buf, "SIM,%s,%.17g,%.17g,%d", stepped ? "stepped" : "scaled", stepped ? 1.0 : time_scale_,
                  server_.sim_time_s(), server_.endpoint().port);
    reply = buf;
  } else {
    reply = server_.with_model([&](thermal::SimulatedController& m) { return sim_.answer(m, line); });
  }
  lines_.reply(reply + "\r");  // PtyLineServer adds the '\n': CR LF
}

}  // namespace ats::station

// ---- which chamber the rig serves ------------------------------------------------

namespace ats::station {

thermal::Result<std::optional<RigEspecChamber>> rig_espec_chamber(const RigOptions& o) {
  const bool plan_espec = o.plan && o.plan->chamber.is_espec();
  if (o.plan && !o.chamber_protocol.empty() && !plan_espec)
    return thermal::fatal("--chamber-protocol " + o.chamber_protocol + ": the plan " + o.plan->path.string() +
                          " has a Modbus chamber (register_map); give its [chamber] a protocol instead");
  if (!plan_espec && o.chamber_protocol.empty()) return std::optional<RigEspecChamber>{};
  RigEspecChamber out;
  std::string file;
  if (plan_espec) {
    const auto* serial = std::get_if<RtuEndpoint>(&o.plan->chamber.transport);
    if (!serial)
      return thermal::fatal("plan " + o.plan->path.string() +
                            ": chamber.transport: the rig serves its ESPEC chamber on a pseudo-terminal "
                            "(use transport = \"serial\" with a device path)");
    out.link_path = serial->device;
    file = o.plan->chamber.protocol_file.string();
  } else {
    const std::string& ref = o.chamber_protocol;
    const bool bare = ref.find('/') == std::string::npos && !ref.ends_with(".toml");
    file = bare ? thermal::builtin_protocol_dir() + "/" + ref + ".toml" : ref;
    out.link_path = o.link_dir + "/chamber";
  }
  auto protocol = thermal::load_espec_protocol(file);
  if (!protocol) return std::unexpected(protocol.error());
  if (plan_espec && !o.chamber_protocol.empty() && o.chamber_protocol != protocol->name &&
      o.chamber_protocol != file)
    return thermal::fatal("--chamber-protocol " + o.chamber_protocol + " disagrees with the plan's chamber.protocol " +
                          o.plan->chamber.protocol_name);
  out.protocol = std::move(protocol).value();
  return std::optional<RigEspecChamber>(std::move(out));
}

}  // namespace ats::station
