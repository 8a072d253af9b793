// rig_state.cpp — the rig's state file (rig_state.hpp), JSON.
#include "ats/station/rig/rig_state.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include <unistd.h>

namespace ats::station {

thermal::Result<RigState> load_rig_state(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return thermal::fatal(path.string() + ": cannot read the rig state file");
  std::stringstream buf;
  buf << in.rdbuf();
  const auto j = nlohmann::json::parse(buf.str(), nullptr, false);
  if (!j.is_object()) return thermal::fatal(path.string() + ": not a rig state file (expected a JSON object)");
  RigState s;
  auto number = [&](const char* key, double& out) -> thermal::Status {
    if (!j.contains(key) || !j[key].is_number() || !std::isfinite(j[key].get<double>()))
      return thermal::fatal(path.string() + ": " + key + ": expected a finite number");
    out = j[key].get<double>();
    return {};
  };
  for (auto [key, out] : {std::pair{"sim_time_s", &s.sim_time_s}, std::pair{"air_temp_c", &s.air_temp_c},
                          std::pair{"fixture_temp_c", &s.fixture_temp_c}, std::pair{"setpoint_c", &s.setpoint_c},
                          std::pair{"ramp_rate_c_per_min", &s.ramp_rate_c_per_min},
                          std::pair{"saved_unix_s", &s.saved_unix_s}})
    if (auto st = number(key, *out); !st) return std::unexpected(st.error());
  if (!j.contains("running") || !j["running"].is_boolean())
    return thermal::fatal(path.string() + ": running: expected true or false");
  s.running = j["running"].get<bool>();
  if (!j.contains("device_temps_c") || !j["device_temps_c"].is_array())
    return thermal::fatal(path.string() + ": device_temps_c: expected an array of temperatures");
  for (const auto& t : j["device_temps_c"]) {
    if (!t.is_number() || !std::isfinite(t.get<double>()))
      return thermal::fatal(path.string() + ": device_temps_c: expected finite numbers");
    s.device_temps_c.push_back(t.get<double>());
  }
  return s;
}

thermal::Status save_rig_state(const std::filesystem::path& path, const RigState& s) {
  const nlohmann::json j{{"sim_time_s", s.sim_time_s},     {"air_temp_c", s.air_temp_c},
                         {"fixture_temp_c", s.fixture_temp_c}, {"device_temps_c", s.device_temps_c},
                         {"setpoint_c", s.setpoint_c},     {"ramp_rate_c_per_min", s.ramp_rate_c_per_min},
                         {"running", s.running},           {"saved_unix_s", s.saved_unix_s}};
  const auto tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump() << "\n";
    if (!out) return thermal::fatal(path.string() + ": cannot write the rig state file");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return thermal::fatal(path.string() + ": cannot replace the rig state file: " + ec.message());
  return {};
}

}  // namespace ats::station
