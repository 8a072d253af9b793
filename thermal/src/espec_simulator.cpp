// espec_simulator.cpp — ESPEC command handling over the chamber model (espec_simulator.hpp).
#include "ats/thermal/espec_simulator.hpp"

#include "ats/thermal/espec_codec.hpp"

#include <bit>

namespace ats::thermal {

namespace espec_simulator_text {

std::string one_decimal(double v) { return espec_decimal_text(v, 1); }

/// "TEMP, S23.0" / "TEMP,S23.0" → the argument after the comma; nullopt when no comma.
std::optional<std::string_view> argument_of(std::string_view line, std::string_view head) {
  if (!line.starts_with(head)) return std::nullopt;
  std::string_view rest = trim_espec(line.substr(head.size()));
  if (rest.empty() || rest.front() != ',') return std::nullopt;
  return trim_espec(rest.substr(1));
}

}  // namespace espec_simulator_text

namespace est = espec_simulator_text;

EspecSimulator::EspecSimulator(const EspecProtocol& protocol, EspecSimOptions options)
    : protocol_(protocol), options_(std::move(options)), stop_word_(protocol.stop_mode) {}

std::string EspecSimulator::answer(SimulatedController& c, std::string_view raw) {
  const std::string_view line = trim_espec(raw);
  const std::string mode = c.running() ? protocol_.run_mode : stop_word_;
  if (line == "ROM?") return options_.rom;
  if (line == "TEMP?")
    return est::one_decimal(c.air_temp_c()) + "," + est::one_decimal(c.setpoint_c()) + "," + est::one_decimal(protocol_.range_max_c) +
           "," + est::one_decimal(protocol_.range_min_c);
  if (line == "MODE?") return mode;
  if (line == "MON?") {
    const int alarms = c.alarm_bits() != 0 ? 1 : 0;
    return est::one_decimal(c.air_temp_c()) + ",," + mode + "," + std::to_string(alarms);
  }
  if (line == "ALARM?") {
    const std::uint32_t bits = c.alarm_bits();
    return bits == 0 ? "0" : "1," + std::to_string(std::countr_zero(bits) + 1);
  }
  if (auto arg = est::argument_of(line, "TEMP")) {
    auto v = parse_espec_number(*arg, "setpoint", true);
    if (!v) return "NA:PARAMETER ERR";
    if (*v < protocol_.range_min_c || *v > protocol_.range_max_c) return "NA:DATA OUT OF RANGE";
    if (!ignore_setpoints_) c.set_setpoint_c(*v);
    return "OK: " + temp_set_command(*v, protocol_.setpoint_decimals);
  }
  if (auto arg = est::argument_of(line, "MODE")) {
    if (*arg == protocol_.run_mode) {
      c.set_running(true);
    } else if (*arg == "STANDBY" || *arg == "OFF") {
      c.set_running(false);
      stop_word_ = std::string(*arg);
    } else {
      return "NA:PARAMETER ERR";
    }
    return "OK: " + mode_set_command(*arg);
  }
  return "NA:COMMAND ERR";
}

}  // namespace ats::thermal
