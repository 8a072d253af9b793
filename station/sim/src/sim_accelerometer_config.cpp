// sim_accelerometer_config.cpp — TOML → SimAccelerometerParams with one-line errors.
#include "ats/station/sim/sim_accelerometer_config.hpp"

#include "ats/input/file.hpp"
#include "ats/input/text.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <functional>
#include <set>
#include <sstream>

namespace ats::station {

using thermal::Error;
using thermal::Result;
using thermal::fatal;

namespace {

/// Thrown inside the parser only; converted to an Error at the boundary.
struct ConfigError {
  std::string message;
};

const std::set<std::string> kDeviceKeys = {
    "serial", "seed", "output_channel", "temp_channel", "t_ref_c", "bias_g", "k1_ref_ma_per_g", "sf_tc",
    "k2_g_per_g2", "delta_o_rad", "delta_p_rad", "tau_s", "hysteresis_ug", "hysteresis_rate_c_per_min",
    "noise_ug", "r_load_ohm", "temp_sensor_offset_c", "temp_sensor_noise_c", "run_to_run"};
const std::set<std::string> kRunKeys = {"bias_sigma_initial_ug", "bias_sigma_final_ug", "sf_sigma_initial_ppm",
                                        "sf_sigma_final_ppm",    "n_settle_runs",       "bias_walk_ug_per_run",
                                        "sf_walk_ppm_per_run"};

std::string line_of(const toml::node& n) {
  const auto& src = n.source();
  return src.begin.line > 0 ? std::to_string(src.begin.line) : "?";
}

std::string describe_node(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string()) os << '"' << *n.value<std::string>() << '"';
  else if (n.is_array()) os << "an array";
  else if (n.is_table()) os << "a table";
  else if (n.is_integer()) os << *n.value<std::int64_t>();
  else if (n.is_floating_point()) os << *n.value<double>();
  else if (n.is_boolean()) os << (*n.value<bool>() ? "true" : "false");
  else os << "a " << n.type();
  return os.str();
}

class DeviceReader {
 public:
  DeviceReader(const std::string& source, std::string where, const toml::table* device, const toml::table* defaults,
               const std::string& sub)
      : source_(source), where_(std::move(where)), sub_(sub) {
    device_ = sub.empty() ? device : (device ? (*device)[sub].as_table() : nullptr);
    defaults_ = sub.empty() ? defaults : (defaults ? (*defaults)[sub].as_table() : nullptr);
  }

  const toml::node* find(const std::string& key) const {
    if (device_) {
      if (const auto* n = device_->get(key)) return n;
    }
    if (defaults_) {
      if (const auto* n = defaults_->get(key)) return n;
    }
    return nullptr;
  }

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& expected) const {
    std::string msg = source_;
    if (n) msg += ":" + line_of(*n);
    msg += ": " + where_ + ": " + (sub_.empty() ? "" : sub_ + ".") + key + ": expected " + expected;
    msg += n ? ", got " + describe_node(*n) : " (missing)";
    throw ConfigError{msg};
  }

  double number(const std::string& key, double fallback, bool required, const std::function<bool(double)>& ok,
                const std::string& expected) const {
    const auto* n = find(key);
    if (!n) {
      if (required) fail(nullptr, key, expected);
      return fallback;
    }
    if (!n->is_number()) fail(n, key, expected);
    const double v = n->is_integer() ? static_cast<double>(*n->value<std::int64_t>()) : *n->value<double>();
    if (!std::isfinite(v) || !ok(v)) fail(n, key, expected);
    return v;
  }

  std::int64_t integer(const std::string& key, std::int64_t fallback, bool required,
                       const std::function<bool(std::int64_t)>& ok, const std::string& expected) const {
    const auto* n = find(key);
    if (!n) {
      if (required) fail(nullptr, key, expected);
      return fallback;
    }
    if (!n->is_integer() || !ok(*n->value<std::int64_t>())) fail(n, key, expected);
    return *n->value<std::int64_t>();
  }

  std::vector<double> numbers(const std::string& key, std::vector<double> fallback, bool required,
                              bool allow_empty) const {
    const std::string expected = allow_empty ? "an array of numbers" : "a non-empty array of numbers";
    const auto* n = find(key);
    if (!n) {
      if (required) fail(nullptr, key, expected);
      return fallback;
    }
    const auto* arr = n->as_array();
    if (!arr || (!allow_empty && arr->empty())) fail(n, key, expected);
    std::vector<double> out;
    for (const auto& e : *arr) {
      if (!e.is_number()) fail(&e, key, expected);
      out.push_back(e.is_integer() ? static_cast<double>(*e.value<std::int64_t>()) : *e.value<double>());
    }
    return out;
  }

  std::string text(const std::string& key) const {
    const auto* n = find(key);
    if (!n || !n->is_string() || n->value<std::string>()->empty()) fail(n, key, "a non-empty string");
    return *n->value<std::string>();
  }

  void check_keys(const toml::table* t, const std::set<std::string>& known) const {
    if (!t) return;
    for (const auto& [k, v] : *t) {
      if (!known.count(std::string(k.str()))) {
        throw ConfigError{source_ + ":" + line_of(v) + ": " + where_ + ": unknown key \"" + std::string(k.str()) + "\""};
      }
    }
  }

 private:
  const std::string& source_;
  std::string where_;
  std::string sub_;
  const toml::table* device_ = nullptr;
  const toml::table* defaults_ = nullptr;
};

auto ge(double lo) {
  return [lo](double v) { return v >= lo; };
}
auto gt(double lo) {
  return [lo](double v) { return v > lo; };
}
auto any_number() {
  return [](double) { return true; };
}
bool valid_channel(std::int64_t c) { return c == 0 || (c >= 101 && c <= 399 && c % 100 >= 1 && c % 100 <= 40); }

SimAccelerometerParams read_device(const std::string& source, std::size_t index, const toml::table& dev,
                                   const toml::table* defaults) {
  const std::string where0 = "device[" + std::to_string(index) + "]";
  DeviceReader pre(source, where0, &dev, nullptr, "");
  const std::string serial = pre.text("serial");
  const std::string where = where0 + " (" + serial + ")";
  DeviceReader r(source, where, &dev, defaults, "");
  r.check_keys(&dev, kDeviceKeys);
  const SimAccelerometerParams d0;
  SimAccelerometerParams p;
  p.serial = serial;
  p.seed = static_cast<std::uint64_t>(
      r.integer("seed", 0, true, [](std::int64_t v) { return v >= 0; }, "an integer >= 0"));
  const std::string ch_expected = "a channel 101..399 (slot channel 01..40) or 0 for not wired";
  p.output_channel = static_cast<int>(r.integer("output_channel", 0, false, valid_channel, ch_expected));
  p.temp_channel = static_cast<int>(r.integer("temp_channel", 0, false, valid_channel, ch_expected));
  p.t_ref_c = r.number("t_ref_c", d0.t_ref_c, false, any_number(), "a number, degC");
  p.bias_g = r.numbers("bias_g", {}, true, false);
  p.k1_ref_ma_per_g = r.number("k1_ref_ma_per_g", 0, true, gt(0), "a number > 0, mA/g");
  p.sf_tc = r.numbers("sf_tc", {}, false, true);
  p.k2_g_per_g2 = r.number("k2_g_per_g2", 0, false, any_number(), "a number, g/g^2");
  p.delta_o_rad = r.number("delta_o_rad", 0, false, any_number(), "a number, rad");
  p.delta_p_rad = r.number("delta_p_rad", 0, false, any_number(), "a number, rad");
  p.tau_s = r.number("tau_s", 0, false, ge(0), "a number >= 0, s");
  p.hysteresis_ug = r.number("hysteresis_ug", 0, false, any_number(), "a number, ug");
  p.hysteresis_rate_c_per_min =
      r.number("hysteresis_rate_c_per_min", d0.hysteresis_rate_c_per_min, false, gt(0), "a number > 0, degC/min");
  p.noise_ug = r.number("noise_ug", 0, false, ge(0), "a number >= 0, ug");
  p.r_load_ohm = r.number("r_load_ohm", d0.r_load_ohm, false, gt(0), "a number > 0, ohm");
  p.temp_sensor_offset_c = r.number("temp_sensor_offset_c", 0, false, any_number(), "a number, degC");
  p.temp_sensor_noise_c = r.number("temp_sensor_noise_c", 0, false, ge(0), "a number >= 0, degC");

  DeviceReader rr(source, where, &dev, defaults, "run_to_run");
  rr.check_keys(dev["run_to_run"].as_table(), kRunKeys);
  const RunToRunParams r0;
  auto& q = p.run_to_run;
  q.bias_sigma_initial_ug = rr.number("bias_sigma_initial_ug", r0.bias_sigma_initial_ug, false, ge(0), "a number >= 0, ug");
  q.bias_sigma_final_ug = rr.number("bias_sigma_final_ug", r0.bias_sigma_final_ug, false, ge(0), "a number >= 0, ug");
  q.sf_sigma_initial_ppm = rr.number("sf_sigma_initial_ppm", r0.sf_sigma_initial_ppm, false, ge(0), "a number >= 0, ppm");
  q.sf_sigma_final_ppm = rr.number("sf_sigma_final_ppm", r0.sf_sigma_final_ppm, false, ge(0), "a number >= 0, ppm");
  q.n_settle_runs = rr.number("n_settle_runs", r0.n_settle_runs, false, gt(0), "a number > 0, runs");
  q.bias_walk_ug_per_run = rr.number("bias_walk_ug_per_run", r0.bias_walk_ug_per_run, false, ge(0), "a number >= 0, ug");
  q.sf_walk_ppm_per_run = rr.number("sf_walk_ppm_per_run", r0.sf_walk_ppm_per_run, false, ge(0), "a number >= 0, ppm");
  return p;
}

RigDevices read_rig(const toml::table& root, const std::string& source) {
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "device" && key != "defaults" && key != "fixture_temp_channels" && key != "format") {
      throw ConfigError{source + ":" + line_of(v) + ": unknown top-level key \"" + key + "\""};
    }
  }
  RigDevices rig;
  if (const auto* f = root.get("fixture_temp_channels")) {
    const auto* arr = f->as_array();
    if (!arr) throw ConfigError{source + ":" + line_of(*f) + ": fixture_temp_channels: expected an array of channels"};
    for (const auto& e : *arr) {
      if (!e.is_integer() || !valid_channel(*e.value<std::int64_t>()) || *e.value<std::int64_t>() == 0) {
        throw ConfigError{source + ":" + line_of(e) + ": fixture_temp_channels: expected channels 101..399, got " +
                          describe_node(e)};
      }
      rig.fixture_temp_channels.push_back(static_cast<int>(*e.value<std::int64_t>()));
    }
  }
  const toml::table* defaults = root["defaults"].as_table();
  if (root.get("defaults") && !defaults) throw ConfigError{source + ": defaults: expected a table [defaults]"};
  if (defaults) {
    DeviceReader(source, "defaults", defaults, nullptr, "").check_keys(defaults, kDeviceKeys);
    DeviceReader(source, "defaults", defaults, nullptr, "").check_keys((*defaults)["run_to_run"].as_table(), kRunKeys);
  }
  const auto* devices = root["device"].as_array();
  if (!devices || devices->empty()) throw ConfigError{source + ": expected at least one [[device]] table"};
  std::set<std::string> serials;
  std::set<int> channels(rig.fixture_temp_channels.begin(), rig.fixture_temp_channels.end());
  for (std::size_t i = 0; i < devices->size(); ++i) {
    const auto* t = (*devices)[i].as_table();
    if (!t) throw ConfigError{source + ": device[" + std::to_string(i) + "]: expected a table"};
    auto p = read_device(source, i, *t, defaults);
    const std::string where = source + ":" + line_of(*t) + ": device[" + std::to_string(i) + "] (" + p.serial + ")";
    if (!serials.insert(p.serial).second) throw ConfigError{where + ": serial: duplicate \"" + p.serial + "\""};
    for (int ch : {p.output_channel, p.temp_channel}) {
      if (ch != 0 && !channels.insert(ch).second) {
        throw ConfigError{where + ": channel " + std::to_string(ch) + " already used by another device or the fixture"};
      }
    }
    rig.devices.push_back(std::move(p));
  }
  return rig;
}

}  // namespace

Result<RigDevices> parse_devices_toml(std::string_view text, const std::string& source_name) {
  try {
    const toml::table root = toml::parse(text, source_name);
    return read_rig(root, source_name);
  } catch (const toml::parse_error& e) {
    return fatal(source_name + ":" + std::to_string(e.source().begin.line) + ": " +
                     input::printable(e.description()));
  } catch (const ConfigError& e) {
    return fatal(e.message);
  }
}

Result<RigDevices> load_devices_toml(const std::string& path) {
  auto text = input::read_text_file(path, input::kMaxConfigFileBytes);
  if (!text) {
    const auto& e = text.error();
    return fatal(e.code == input::InputErrorCode::bad_text ? input::format_input_error(path, e)
                                                           : path + ": cannot open devices file: " + e.message);
  }
  return parse_devices_toml(*text, path);
}

}  // namespace ats::station
