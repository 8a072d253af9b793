#include "ats/thermal/chamber_params.hpp"

#include "ats/input/file.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <functional>
#include <map>
#include <span>

namespace ats::thermal {

namespace {

std::unexpected<Error> bad(const std::string& msg) { return fatal(msg); }

struct Field {
  std::function<bool(const toml::node&)> assign;  ///< false on wrong type
  const char* expected;
};

std::string pos(const toml::node& n) {
  const auto& s = n.source();
  return std::to_string(s.begin.line) + ":" + std::to_string(s.begin.column);
}

}  // namespace

namespace {

bool finite(double v) { return std::isfinite(v); }
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
bool valid_step(double v) { return positive(v) && v <= 10.0; }
bool valid_spread(double v) { return nonneg(v) && v < 0.5; }

/// One number of the file, the rule it must meet and the message when it does not.
struct Rule {
  double ChamberParams::*field;
  bool (*ok)(double);
  const char* message;
};

/// In the order they are checked (the first that fails is reported): the file's order.
constexpr Rule kBeforeDeviceCount[] = {
    {&ChamberParams::step_s, valid_step, "[simulation] step_s: expected 0 < step_s <= 10"},
    {&ChamberParams::ambient_temp_c, finite, "[simulation] ambient_temp_c: expected a finite temperature"},
    {&ChamberParams::initial_temp_c, finite, "[simulation] initial_temp_c: expected a finite temperature"},
    {&ChamberParams::air_capacity_j_per_k, positive, "[air] capacity_j_per_k: expected > 0"},
    {&ChamberParams::air_ambient_conductance_w_per_k, positive, "[air] ambient_conductance_w_per_k: expected > 0"},
    {&ChamberParams::heater_max_w, nonneg, "[air] heater_max_w: expected >= 0"},
    {&ChamberParams::cooler_max_w, nonneg, "[air] cooler_max_w: expected >= 0"},
    {&ChamberParams::air_sensor_noise_c, nonneg, "[air] sensor_noise_c: expected >= 0"},
    {&ChamberParams::pid_kp_w_per_k, positive, "[controller] kp_w_per_k: expected > 0"},
    {&ChamberParams::pid_ti_s, nonneg, "[controller] ti_s: expected >= 0 (0 = no integral)"},
    {&ChamberParams::pid_td_s, nonneg, "[controller] td_s: expected >= 0"},
    {&ChamberParams::ramp_rate_c_per_min, nonneg, "[controller] ramp_rate_c_per_min: expected >= 0"},
    {&ChamberParams::fixture_capacity_j_per_k, positive, "[fixture] capacity_j_per_k: expected > 0"},
    {&ChamberParams::fixture_air_conductance_w_per_k, positive, "[fixture] air_conductance_w_per_k: expected > 0"},
    {&ChamberParams::fixture_sensor_noise_c, nonneg, "[fixture] sensor_noise_c: expected >= 0"},
};
constexpr Rule kAfterDeviceCount[] = {
    {&ChamberParams::device_capacity_j_per_k, positive, "[devices] capacity_j_per_k: expected > 0"},
    {&ChamberParams::device_fixture_conductance_w_per_k, positive,
     "[devices] fixture_conductance_w_per_k: expected > 0"},
    {&ChamberParams::device_coupling_spread, valid_spread, "[devices] coupling_spread: expected 0 <= spread < 0.5"},
};

Status check(const ChamberParams& p, std::span<const Rule> rules) {
  for (const Rule& r : rules)
    if (!r.ok(p.*r.field)) return bad(r.message);
  return {};
}

}  // namespace

Status validate_chamber_params(const ChamberParams& p) {
  if (auto st = check(p, kBeforeDeviceCount); !st) return st;
  if (p.device_count < 1 || p.device_count > 64) return bad("[devices] count: expected 1..64");
  return check(p, kAfterDeviceCount);
}

Result<ChamberParams> load_chamber_params(const std::string& path) {
  auto text = input::read_text_file(path, input::kMaxConfigFileBytes);
  if (!text) {
    const auto& e = text.error();
    return bad(e.code == input::InputErrorCode::bad_text ? input::format_input_error(path, e)
                                                         : path + ": cannot open chamber parameter file: " + e.message);
  }

  toml::table root;
  try {
    root = toml::parse(*text, path);
  } catch (const toml::parse_error& e) {
    return bad(path + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
               ": " + input::printable(e.description()));
  }

  ChamberParams p;
  const auto num = [](double& dst) {
    return Field{[&dst](const toml::node& n) {
                   if (auto v = n.value<double>()) { dst = *v; return true; }
                   return false;
                 },
                 "a number"};
  };
  std::map<std::string, std::map<std::string, Field>> schema;
  schema["simulation"] = {{"step_s", num(p.step_s)},
                          {"ambient_temp_c", num(p.ambient_temp_c)},
                          {"initial_temp_c", num(p.initial_temp_c)},
                          {"seed", Field{[&p](const toml::node& n) {
                                           auto v = n.value<int64_t>();
                                           if (!v || *v < 0) return false;
                                           p.seed = static_cast<std::uint64_t>(*v);
                                           return true;
                                         },
                                         "a non-negative integer"}}};
  schema["air"] = {{"capacity_j_per_k", num(p.air_capacity_j_per_k)},
                   {"ambient_conductance_w_per_k", num(p.air_ambient_conductance_w_per_k)},
                   {"heater_max_w", num(p.heater_max_w)},
                   {"cooler_max_w", num(p.cooler_max_w)},
                   {"sensor_noise_c", num(p.air_sensor_noise_c)}};
  schema["controller"] = {{"kp_w_per_k", num(p.pid_kp_w_per_k)},
                          {"ti_s", num(p.pid_ti_s)},
                          {"td_s", num(p.pid_td_s)},
                          {"ramp_rate_c_per_min", num(p.ramp_rate_c_per_min)}};
  schema["fixture"] = {{"capacity_j_per_k", num(p.fixture_capacity_j_per_k)},
                       {"air_conductance_w_per_k", num(p.fixture_air_conductance_w_per_k)},
                       {"sensor_noise_c", num(p.fixture_sensor_noise_c)}};
  schema["devices"] = {{"count", Field{[&p](const toml::node& n) {
                                         auto v = n.value<int64_t>();
                                         if (!v || !n.is_integer()) return false;
                                         p.device_count = static_cast<int>(*v);
                                         return true;
                                       },
                                       "an integer"}},
                       {"capacity_j_per_k", num(p.device_capacity_j_per_k)},
                       {"fixture_conductance_w_per_k", num(p.device_fixture_conductance_w_per_k)},
                       {"coupling_spread", num(p.device_coupling_spread)}};

  for (const auto& [key, node] : root) {
    const std::string table_name(key.str());
    const auto it = schema.find(table_name);
    if (it == schema.end() || !node.is_table())
      return bad(path + ":" + pos(node) + ": unknown table [" + table_name +
                 "] (expected simulation, air, controller, fixture, devices)");
    for (const auto& [k, v] : *node.as_table()) {
      const std::string name(k.str());
      const auto f = it->second.find(name);
      if (f == it->second.end())
        return bad(path + ":" + pos(v) + ": [" + table_name + "] unknown key '" + name + "'");
      if (!f->second.assign(v))
        return bad(path + ":" + pos(v) + ": [" + table_name + "] " + name + ": expected " + f->second.expected);
    }
  }
  if (auto st = validate_chamber_params(p); !st) return fatal(path + ": " + st.error().message);
  return p;
}

}  // namespace ats::thermal
