// plan_checks.cpp — cross-field checks of a plan, scan-time feasibility, error text.
#include "ats/station/plan/plan_sections.hpp"

#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/input/number_text.hpp"

#include <algorithm>
#include <map>

namespace ats::station {

namespace {

std::string fmt(double v) { return input::number_text("%.4g", v); }

/// " (the default: the plan does not set it)" when `key` is not in the file — the
/// error then sits at the table that makes the default wrong, and says so.
std::string defaulted(const PlanErrorSink& sink, const std::string& key, const std::string& section) {
  if (sink.has_position(key)) return "";
  return " (the default: " + section + " does not set " + key.substr(key.rfind('.') + 1) + ")";
}

std::size_t position_count(const Plan& plan) {
  return plan.positioner ? std::max<std::size_t>(plan.positioner->positions_deg.size(), 1) : 1;
}

/// Channels the plan reads: device outputs and temperatures, fixture sensor.
std::vector<std::pair<int, std::string>> used_channels(const Plan& plan) {
  std::vector<std::pair<int, std::string>> used;
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    const auto& d = plan.devices[i];
    const std::string p = "devices[" + std::to_string(i) + "]";
    used.emplace_back(d.output_channel, p + ".output_channel");
    if (d.temp_channel) used.emplace_back(*d.temp_channel, p + ".temp_channel");
  }
  if (plan.fixture_channel) used.emplace_back(*plan.fixture_channel, "scanner.fixture_channel");
  return used;
}

}  // namespace

double scan_duration_s(const Plan& plan) {
  const auto& s = plan.scanner;
  const double per_channel_s = s.nplc / s.mains_hz + s.settle_ms / 1000.0;
  const double scan_s = static_cast<double>(s.channels.size()) * per_channel_s;
  const std::size_t positions = position_count(plan);
  const double moves_s = positions > 1 ? static_cast<double>(positions) * plan.positioner->settle_s : 0.0;
  return static_cast<double>(positions) * scan_s + moves_s;
}

std::string format_plan_error(const PlanError& e) {
  std::string out = e.file;
  if (e.line > 0) {
    out.append(":").append(std::to_string(e.line));
    if (e.column > 0) out.append(":").append(std::to_string(e.column));
  }
  out.append(": ");
  if (!e.key.empty()) out += e.key + ": ";
  out += e.message;
  return out;
}

namespace detail {

namespace {

void check_limits_and_profile(const Plan& plan, const SectionsOk& ok, PlanErrorSink& sink) {
  const auto& l = plan.limits;
  if (!ok.limits) return;
  bool air_ok = true;
  bool dut_ok = true;
  if (!(l.min_air_temp_c < l.max_air_temp_c)) {
    sink.add_at("limits.max_air_temp_c", "expected a temperature in °C > min_air_temp_c (" + fmt(l.min_air_temp_c) +
                                             "), got " + fmt(l.max_air_temp_c));
    air_ok = false;
  }
  if (!(l.min_dut_temp_c < l.max_dut_temp_c)) {
    sink.add_at("limits.max_dut_temp_c", "expected a temperature in °C > min_dut_temp_c (" + fmt(l.min_dut_temp_c) +
                                             "), got " + fmt(l.max_dut_temp_c));
    dut_ok = false;
  }
  if (air_ok && dut_ok) {
    if (l.min_dut_temp_c < l.min_air_temp_c)
      sink.add_at("limits.min_dut_temp_c", "expected a temperature in °C >= min_air_temp_c (" + fmt(l.min_air_temp_c) +
                                               "): the device cannot get colder than the air, got " +
                                               fmt(l.min_dut_temp_c));
    if (l.max_dut_temp_c > l.max_air_temp_c)
      sink.add_at("limits.max_dut_temp_c", "expected a temperature in °C <= max_air_temp_c (" + fmt(l.max_air_temp_c) +
                                               "): the device cannot get hotter than the air, got " +
                                               fmt(l.max_dut_temp_c));
  }
  if (!air_ok || !dut_ok) return;

  const std::string dut_range = std::string("[").append(fmt(l.min_dut_temp_c)) + ", " + fmt(l.max_dut_temp_c) + "] °C (limits)";
  auto inside_dut = [&](double t) { return t >= l.min_dut_temp_c && t <= l.max_dut_temp_c; };

  if (ok.profile) {
    const auto& p = plan.profile;
    if (!inside_dut(p.start_temp_c))
      sink.add_at("profile.start_temp_c",
                  "expected a temperature inside the DUT limits " + dut_range + ", got " + fmt(p.start_temp_c) +
                      defaulted(sink, "profile.start_temp_c", "[profile]"));
    double current_c = p.start_temp_c;
    for (std::size_t i = 0; i < p.segments.size(); ++i) {
      const auto& s = p.segments[i];
      const std::string key = "profile.segments[" + std::to_string(i) + "]";
      if (s.kind != thermal::SegmentKind::hold && !inside_dut(s.target_c))
        sink.add_at(key + ".target_c",
                    "expected a temperature inside the DUT limits " + dut_range + ", got " + fmt(s.target_c));
      if (s.kind == thermal::SegmentKind::ramp) {
        if (s.rate_c_per_min > l.max_rate_c_per_min)
          sink.add_at(key + ".rate_c_per_min", "expected a rate in °C/min <= limits.max_rate_c_per_min (" +
                                                   fmt(l.max_rate_c_per_min) + "), got " + fmt(s.rate_c_per_min));
        if (s.target_c == current_c)
          sink.add_at(key + ".target_c", "a ramp must change the temperature: target " + fmt(s.target_c) +
                                             " °C is where the previous segment ends (use kind = \"hold\" or \"soak\")");
      }
      current_c = s.target_c;
    }
  }
  if (ok.safe_state) {
    const double t = plan.safe_state.safe_temp_c;
    const bool inside_air = t >= l.min_air_temp_c && t <= l.max_air_temp_c;
    if (!inside_dut(t) || !inside_air)
      sink.add_at("safe_state.safe_temp_c",
                  "expected a temperature inside the air and DUT limits " + dut_range + ", got " + fmt(t) +
                      defaulted(sink, "safe_state.safe_temp_c", "[safe_state]"),
                  "limits");
  }
  if (ok.fit && !inside_dut(plan.fit.t_ref_c))
    sink.add_at("fit.t_ref_c",
                "expected a reference temperature inside the DUT limits " + dut_range + ", got " +
                    fmt(plan.fit.t_ref_c) + defaulted(sink, "fit.t_ref_c", "[fit]"),
                "limits");
}

/// What the station will write must fit the registers: every setpoint lies in the air
/// limits (the guard clips to them) or is the safe temperature, and the engine writes
/// max_rate_c_per_min (and 0) to a controller ramp-rate register.
void check_register_encoding(const Plan& plan, const SectionsOk& ok, PlanErrorSink& sink) {
  if (!ok.chamber_map || !ok.limits) return;
  const thermal::RegisterMap& map = *ok.chamber_map;
  auto fits = [&](const thermal::RegisterSpec& reg, double value, const std::string& key, const std::string& at) {
    if (const auto words = thermal::encode_value(reg, value); !words)
      sink.add_at(key, "the " + reg.name + " register of register map \"" + plan.chamber.register_map_name +
                           "\" cannot hold it: " + words.error().message,
                  at);
  };
  const auto& l = plan.limits;
  fits(map.setpoint, l.min_air_temp_c, "limits.min_air_temp_c", "limits");
  fits(map.setpoint, l.max_air_temp_c, "limits.max_air_temp_c", "limits");
  if (ok.safe_state) fits(map.setpoint, plan.safe_state.safe_temp_c, "safe_state.safe_temp_c", "limits");
  if (map.ramp_rate) fits(*map.ramp_rate, l.max_rate_c_per_min, "limits.max_rate_c_per_min", "limits");
}

void check_devices_and_channels(Plan& plan, const SectionsOk& ok, PlanErrorSink& sink) {
  if (!ok.devices) return;
  std::map<std::string, std::size_t> serials;
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    auto [it, fresh] = serials.emplace(plan.devices[i].serial, i);
    if (!fresh)
      sink.add_at("devices[" + std::to_string(i) + "].serial",
                  "serial \"" + plan.devices[i].serial + "\" is already used by devices[" +
                      std::to_string(it->second) + "]; serials must be unique");
  }
  if (!ok.scanner) return;
  const auto used = used_channels(plan);
  auto exists = [&](int ch, const std::string& key) {
    if (scanner_channel_exists(ch)) return true;
    sink.add_at(key, "channel " + std::to_string(ch) + " does not exist on the scanner (expected " +
                         scanner_channels_text() + ")");
    return false;
  };
  for (const auto& [ch, key] : used) exists(ch, key);
  for (std::size_t i = 0; i < plan.scanner.channels.size(); ++i)
    exists(plan.scanner.channels[i], "scanner.channels[" + std::to_string(i) + "]");
  std::map<int, std::string> owner;
  for (const auto& [ch, key] : used) {
    auto [it, fresh] = owner.emplace(ch, key);
    if (!fresh)
      sink.add_at(key, "channel " + std::to_string(ch) + " is already used by " + it->second +
                           "; each channel reads one signal");
  }
  auto& list = plan.scanner.channels;
  if (list.empty()) {
    for (const auto& [ch, key] : owner) list.push_back(ch);  // std::map: ascending
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (list[i] == list[j])
        sink.add_at("scanner.channels[" + std::to_string(i) + "]",
                    "channel " + std::to_string(list[i]) + " is listed twice; each channel once");
  for (const auto& [ch, key] : owner)
    if (std::find(list.begin(), list.end(), ch) == list.end())
      sink.add_at(key, "channel " + std::to_string(ch) + " is not in scanner.channels; add it to the scan list");
  std::sort(list.begin(), list.end());
  list.erase(std::unique(list.begin(), list.end()), list.end());
}

void check_control(const Plan& plan, const SectionsOk& ok, PlanErrorSink& sink) {
  if (!ok.control || !ok.devices || !ok.scanner || plan.control_mode != thermal::ControlMode::cascade) return;
  const bool has_temp = plan.fixture_channel.has_value() ||
                        std::any_of(plan.devices.begin(), plan.devices.end(),
                                    [](const DeviceSpec& d) { return d.temp_channel.has_value(); });
  if (!has_temp)
    sink.add_at("control.mode",
                "mode \"cascade\" needs a device temperature: set scanner.fixture_channel or a "
                "devices[].temp_channel (or use mode = \"air_following\")" +
                    defaulted(sink, "control.mode", "[control]"),
                "scanner");
}

void check_feasibility(const Plan& plan, const SectionsOk& ok, PlanErrorSink& sink) {
  if (!ok.scanner || !ok.sampling || !ok.positioner || !ok.devices) return;
  // Slack for the rounding of the sum in scan_duration_s (0.2 + 0.02 is not
  // exactly 0.22 in binary): far below any timing that matters, 1 µs.
  constexpr double kRoundingSlack_s = 1e-6;
  const double need_s = scan_duration_s(plan);
  if (plan.interval_s + kRoundingSlack_s >= need_s) return;
  const auto& s = plan.scanner;
  std::string how = std::to_string(s.channels.size()) + " channels × (" + fmt(s.nplc) + " PLC / " + fmt(s.mains_hz) +
                    " Hz + " + fmt(s.settle_ms) + " ms)";
  const std::size_t positions = position_count(plan);
  if (positions > 1)
    how += " × " + std::to_string(positions) + " positions + " + std::to_string(positions) + " moves × " +
           fmt(plan.positioner->settle_s) + " s";
  sink.add_at("sampling.interval_s", "interval " + fmt(plan.interval_s) + " s is shorter than one sample, which takes " +
                                         fmt(need_s) + " s (" + how + ")");
}

}  // namespace

void check_plan(Plan& plan, const SectionsOk& ok, PlanErrorSink& sink) {
  check_limits_and_profile(plan, ok, sink);
  check_register_encoding(plan, ok, sink);
  check_devices_and_channels(plan, ok, sink);
  check_control(plan, ok, sink);
  check_feasibility(plan, ok, sink);
}

}  // namespace detail

}  // namespace ats::station
