// modbus_endpoint.cpp — ModbusEndpoint text form and LinkConfig checks (link_config.hpp).
#include "ats/thermal/link_config.hpp"

#include <charconv>
#include <sstream>

namespace ats::thermal {

ModbusEndpoint ModbusEndpoint::tcp(std::string host, int port, int unit_id) {
  ModbusEndpoint e;
  e.transport = Transport::tcp;
  e.host = std::move(host);
  e.port = port;
  e.unit_id = unit_id;
  return e;
}

ModbusEndpoint ModbusEndpoint::rtu(std::string device, int baud, int unit_id) {
  ModbusEndpoint e;
  e.transport = Transport::rtu;
  e.device = std::move(device);
  e.baud = baud;
  e.unit_id = unit_id;
  return e;
}

std::string ModbusEndpoint::to_string() const {
  std::ostringstream s;
  if (transport == Transport::tcp) {
    s << "tcp://" << host << ':' << port;
  } else {
    s << "rtu:" << device << '@' << baud << ' ' << data_bits << parity << stop_bits;
  }
  s << " unit " << unit_id;
  return s.str();
}

namespace {

std::unexpected<Error> bad(std::string_view text, const std::string& what) {
  return fatal("endpoint \"" + std::string(text) + "\": " + what);
}

bool to_int(std::string_view s, int& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

}  // namespace

Result<ModbusEndpoint> parse_modbus_endpoint(std::string_view text) {
  std::string_view rest = text;
  ModbusEndpoint e;
  // trailing " unit N"
  if (auto pos = rest.rfind(" unit "); pos != std::string_view::npos) {
    if (!to_int(rest.substr(pos + 6), e.unit_id) || e.unit_id < 1 || e.unit_id > 247)
      return bad(text, "unit: expected an integer 1..247");
    rest = rest.substr(0, pos);
  }
  if (rest.rfind("tcp://", 0) == 0) {
    rest.remove_prefix(6);
    auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0)
      return bad(text, "expected tcp://HOST:PORT");
    e.transport = ModbusEndpoint::Transport::tcp;
    e.host = std::string(rest.substr(0, colon));
    if (!to_int(rest.substr(colon + 1), e.port) || e.port < 0 || e.port > 65535)
      return bad(text, "port: expected an integer 0..65535");
    return e;
  }
  if (rest.rfind("rtu:", 0) == 0) {
    rest.remove_prefix(4);
    e.transport = ModbusEndpoint::Transport::rtu;
    auto at = rest.find('@');
    e.device = std::string(rest.substr(0, at));
    if (e.device.empty()) return bad(text, "expected rtu:DEVICE[@BAUD[ 8N1]]");
    if (at != std::string_view::npos) {
      auto line = rest.substr(at + 1);
      auto sp = line.find(' ');
      if (!to_int(line.substr(0, sp), e.baud) || e.baud <= 0)
        return bad(text, "baud: expected a positive integer after '@'");
      if (sp != std::string_view::npos) {
        auto f = line.substr(sp + 1);
        if (f.size() != 3 || (f[0] != '7' && f[0] != '8') ||
            (f[1] != 'N' && f[1] != 'E' && f[1] != 'O') || (f[2] != '1' && f[2] != '2'))
          return bad(text, "line format: expected e.g. 8N1 (data bits 7|8, parity N|E|O, stop bits 1|2)");
        e.data_bits = f[0] - '0';
        e.parity = f[1];
        e.stop_bits = f[2] - '0';
      }
    }
    return e;
  }
  return bad(text, "expected \"tcp://HOST:PORT[ unit N]\" or \"rtu:DEVICE[@BAUD[ 8N1]][ unit N]\"");
}

Status validate(const LinkConfig& c) {
  auto fail = [](const std::string& what) { return fatal("link config: " + what); };
  if (c.response_timeout_ms <= 0) return fail("response_timeout_ms: expected > 0");
  if (c.byte_timeout_ms <= 0) return fail("byte_timeout_ms: expected > 0");
  if (c.retries < 0) return fail("retries: expected >= 0");
  if (c.backoff_ms < 0) return fail("backoff_ms: expected >= 0");
  return {};
}

}  // namespace ats::thermal
