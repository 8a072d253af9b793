// plan_load.cpp — load_plan(): parse the TOML, read every section, check across fields.
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_sections.hpp"
#include "ats/input/file.hpp"
#include "ats/thermal/espec_protocol.hpp"
#include "ats/thermal/register_map.hpp"

#include <cstdlib>

namespace ats::station {

std::filesystem::path default_register_map_dir() {
  if (const char* env = std::getenv("ATS_REGISTER_MAP_DIR"); env && *env) return env;
  return std::filesystem::path(ATS_SOURCE_DIR) / "thermal" / "register-maps";
}

std::filesystem::path default_protocol_dir() {
  if (const char* env = std::getenv("ATS_PROTOCOL_DIR"); env && *env) return env;
  return std::filesystem::path(ATS_SOURCE_DIR) / "thermal" / "protocols";
}

namespace detail {

namespace {

/// A bare name ("watlow-f4t": no '/', no ".toml") is looked up in `dir`
/// (the register-map or protocol directory); anything else is a path relative to the plan.
std::filesystem::path resolve_data_file(const std::string& name, const std::filesystem::path& plan_path,
                                        const std::filesystem::path& dir) {
  const bool bare = name.find('/') == std::string::npos &&
                    !(name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0);
  std::filesystem::path p;
  if (bare) {
    p = dir / (name + ".toml");
  } else {
    p = name;
    if (p.is_relative()) p = plan_path.parent_path() / p;
  }
  std::error_code ec;
  auto canon = std::filesystem::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : canon;
}

/// [chamber] of an ESPEC chamber: the protocol file (loaded with the driver's
/// own reader, so what passes here loads at connect); Modbus-only keys refused.
void read_chamber_protocol(TableReader& r, ChamberLink& c, const std::filesystem::path& plan_path, PlanErrorSink& sink) {
  for (const char* k : {"unit_id", "register_map", "byte_timeout_ms"})
    r.reject(k, "applies only to Modbus chambers (a register_map); an ESPEC chamber names a protocol file");
  auto name = r.required_string("protocol", "a chamber protocol name (\"espec-p300\") or a path to a .toml file");
  if (!name) return;
  c.protocol_name = *name;
  c.protocol_file = resolve_data_file(*name, plan_path, default_protocol_dir());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(c.protocol_file, ec)) {
    sink.add_at("chamber.protocol", "protocol file not found: " + c.protocol_file.string() +
                                        " (a bare name is looked up as <name>.toml in the protocol directory; "
                                        "a path is relative to the plan's directory)");
  } else if (auto p = thermal::load_espec_protocol(c.protocol_file.string()); !p) {
    sink.add_at("chamber.protocol", "protocol file is not valid: " + p.error().message);
  }
}

}  // namespace

bool read_station(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("station", true);
  if (!t) return false;
  TableReader r(*t, "station", sink);
  plan.station_id = r.required_string("id", "a station id string").value_or("");
  plan.operator_name = r.required_string("operator", "the operator's name as a string").value_or("");
  r.finish();
  return sink.clean_since(before);
}

bool read_chamber(TableReader& root, Plan& plan, const PlanLoadOptions& options, PlanErrorSink& sink,
                  SectionsOk& ok) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("chamber", true);
  if (!t) return false;
  TableReader r(*t, "chamber", sink);
  ChamberLink& c = plan.chamber;

  static const std::vector<std::string> kTcpKeys = {"host", "port"};
  static const std::vector<std::string> kRtuKeys = {"device", "baud", "parity", "data_bits", "stop_bits"};
  // An ESPEC chamber names a protocol file; its serial line is "serial" (not Modbus RTU).
  const bool espec = r.has("protocol");
  const std::string serial_word = espec ? "serial" : "rtu";
  int transport = -1;  // 0 tcp, 1 rtu / serial, -1 missing or invalid (already reported)
  if (!r.has("transport")) {
    r.allow("transport");
    r.missing("transport", "one of \"tcp\", \"" + serial_word + "\"");
  } else if (auto t = r.choice("transport", {"tcp", serial_word})) {
    transport = static_cast<int>(*t);
  }
  if (transport == 0) {
    TcpEndpoint tcp;
    tcp.host = r.required_string("host", "a host name or IPv4 address").value_or("");
    tcp.port = r.integer_or("port", 502, int_in_range("a TCP port number", 1, 65535));
    for (const auto& k : kRtuKeys) r.reject(k, "applies only to transport = \"" + serial_word + "\"");
    c.transport = tcp;
  } else if (transport == 1) {
    RtuEndpoint rtu;
    rtu.device = r.required_string("device", "a serial device path").value_or("");
    rtu.baud = read_baud(r, espec ? 9600 : 19200);
    if (auto p = r.choice("parity", {"N", "E", "O"})) rtu.parity = "NEO"[*p];
    rtu.data_bits = r.integer_or("data_bits", 8, int_in_range("a number of data bits", 7, 8));
    rtu.stop_bits = r.integer_or("stop_bits", 1, int_in_range("a number of stop bits", 1, 2));
    for (const auto& k : kTcpKeys) r.reject(k, "applies only to transport = \"tcp\"");
    c.transport = rtu;
  } else {
    for (const auto& k : kTcpKeys) r.allow(k);
    for (const auto& k : kRtuKeys) r.allow(k);
  }

  if (!espec) c.unit_id = r.integer_or("unit_id", 1, int_in_range("a Modbus unit id", 1, 247));
  if (espec) {
    read_chamber_protocol(r, c, plan.path, sink);
  } else if (auto name = r.required_string("register_map", "a register-map name (\"watlow-f4t\") or a path to a .toml file")) {
    c.register_map_name = *name;
    c.register_map = resolve_data_file(
        *name, plan.path, options.register_map_dir.empty() ? default_register_map_dir() : options.register_map_dir);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(c.register_map, ec)) {
      sink.add_at("chamber.register_map",
                  "register-map file not found: " + c.register_map.string() +
                      " (a bare name is looked up as <name>.toml in the register-map directory; "
                      "a path is relative to the plan's directory)");
    } else {
      // Same reader as the driver and the simulator: what passes here loads at connect.
      auto map = thermal::load_register_map(c.register_map.string());
      if (!map) sink.add_at("chamber.register_map", "register map is not valid: " + map.error().message);
      else ok.chamber_map = std::move(*map);
    }
  }
  c.response_timeout_ms = r.integer_or("response_timeout_ms", 500, int_in_range("a timeout in ms", 10, 60000));
  if (!espec) c.byte_timeout_ms = r.integer_or("byte_timeout_ms", 100, int_in_range("a timeout in ms", 1, 10000));
  c.retries = r.integer_or("retries", 2, int_in_range("a number of retries", 0, 20));
  c.backoff_ms = r.integer_or("backoff_ms", 50, int_in_range("a wait in ms", 0, 60000));
  c.outage_to_safe_s = r.number_or("outage_to_safe_s", 30.0, in_range("a duration in s", 1.0, 3600.0));
  r.finish();
  return sink.clean_since(before);
}

}  // namespace detail

PlanLoadResult load_plan_text(const std::string& text, const std::filesystem::path& path,
                              const PlanLoadOptions& options) {
  PlanErrorSink sink(path.string());
  PlanLoadResult result;
  const auto doc = parse_toml_text(text, path, "a plan", sink, result.errors);
  if (!doc) return result;

  Plan plan;
  plan.path = path;
  plan.source_text = text;

  TableReader root(*doc, "", sink);
  detail::SectionsOk ok;
  ok.station = detail::read_station(root, plan, sink);
  ok.chamber = detail::read_chamber(root, plan, options, sink, ok);
  ok.scanner = detail::read_scanner(root, plan, sink);
  ok.positioner = detail::read_positioner(root, plan, sink);
  ok.devices = detail::read_devices(root, plan, sink);
  ok.profile = detail::read_profile(root, plan, sink);
  ok.sampling = detail::read_sampling(root, plan, sink);
  ok.limits = detail::read_limits(root, plan, sink);
  ok.control = detail::read_control(root, plan, sink);
  ok.safe_state = detail::read_safe_state(root, plan, sink);
  detail::read_recovery(root, plan, sink);
  ok.fit = detail::read_analysis_sections(root, plan, sink);
  root.finish();
  detail::check_plan(plan, ok, sink);

  if (sink.empty()) {
    result.plan = std::move(plan);
  } else {
    result.errors = sink.take();
  }
  return result;
}

PlanLoadResult load_plan(const std::filesystem::path& path, const PlanLoadOptions& options) {
  auto text = input::read_regular_file(path, input::kMaxConfigFileBytes);
  if (!text) {
    PlanLoadResult result;
    result.errors.push_back({path.string(), 0, 0, "", "cannot read the plan: " + text.error().message});
    return result;
  }
  return load_plan_text(*text, path, options);
}

}  // namespace ats::station
