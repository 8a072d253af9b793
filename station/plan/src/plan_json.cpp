// plan_json.cpp — a Plan and plan errors as JSON.
#include "ats/station/plan/plan_json.hpp"

#include "ats/thermal/timeline.hpp"

namespace ats::station {

namespace {

using nlohmann::json;

json chamber_json(const ChamberLink& c) {
  json j;
  if (const auto* tcp = std::get_if<TcpEndpoint>(&c.transport)) {
    j["transport"] = "tcp";
    j["host"] = tcp->host;
    j["port"] = tcp->port;
  } else {
    const auto& rtu = std::get<RtuEndpoint>(c.transport);
    j["transport"] = c.is_espec() ? "serial" : "rtu";
    j["device"] = rtu.device;
    j["baud"] = rtu.baud;
    j["parity"] = std::string(1, rtu.parity);
    j["data_bits"] = rtu.data_bits;
    j["stop_bits"] = rtu.stop_bits;
  }
  if (c.is_espec()) {
    j["protocol"] = c.protocol_name;
    j["protocol_path"] = c.protocol_file.string();
  } else {
    j["unit_id"] = c.unit_id;
    j["register_map"] = c.register_map_name;
    j["register_map_path"] = c.register_map.string();
    j["byte_timeout_ms"] = c.byte_timeout_ms;
  }
  j["response_timeout_ms"] = c.response_timeout_ms;
  j["retries"] = c.retries;
  j["backoff_ms"] = c.backoff_ms;
  j["outage_to_safe_s"] = c.outage_to_safe_s;
  return j;
}

json segment_json(const thermal::SegmentSpec& s) {
  json j{{"kind", thermal::segment_kind_name(s.kind)}};
  if (!s.label.empty()) j["label"] = s.label;
  switch (s.kind) {
    case thermal::SegmentKind::hold:
      j["duration_s"] = s.duration_s;
      break;
    case thermal::SegmentKind::ramp:
      j["target_c"] = s.target_c;
      j["rate_c_per_min"] = s.rate_c_per_min;
      break;
    case thermal::SegmentKind::soak:
      j["target_c"] = s.target_c;
      j["stable_rate_c_per_min"] = s.stable_rate_c_per_min;
      j["stable_for_s"] = s.stable_for_s;
      j["max_duration_s"] = s.max_duration_s;
      break;
  }
  return j;
}

}  // namespace

json plan_to_json(const Plan& p) {
  json j;
  j["path"] = p.path.string();
  j["station"] = {{"id", p.station_id}, {"operator", p.operator_name}};
  j["chamber"] = chamber_json(p.chamber);
  j["scanner"] = {{"device", p.scanner.device},     {"baud", p.scanner.baud},
                  {"nplc", p.scanner.nplc},         {"mains_hz", p.scanner.mains_hz},
                  {"settle_ms", p.scanner.settle_ms}, {"channels", p.scanner.channels},
                  {"fixture_channel", p.fixture_channel ? json(*p.fixture_channel) : json(nullptr)}};
  if (p.positioner) {
    j["positioner"] = {{"device", p.positioner->device},
                       {"baud", p.positioner->baud},
                       {"settle_s", p.positioner->settle_s},
                       {"positions_deg", p.positioner->positions_deg}};
  } else {
    j["positioner"] = nullptr;
  }
  json devices = json::array();
  for (const auto& d : p.devices) {
    devices.push_back({{"serial", d.serial},
                       {"model", d.model},
                       {"lot", d.lot},
                       {"output_channel", d.output_channel},
                       {"temp_channel", d.temp_channel ? json(*d.temp_channel) : json(nullptr)},
                       {"load_ohm", d.load_ohm},
                       {"positions_deg", d.positions_deg}});
  }
  j["devices"] = devices;
  json segments = json::array();
  for (const auto& s : p.profile.segments) segments.push_back(segment_json(s));
  j["profile"] = {{"start_temp_c", p.profile.start_temp_c},
                  {"repeat_count", p.profile.repeat_count},
                  {"segments", segments}};
  j["sampling"] = {{"interval_s", p.interval_s}, {"scan_duration_s", scan_duration_s(p)}};
  const auto& l = p.limits;
  j["limits"] = {{"min_air_temp_c", l.min_air_temp_c},         {"max_air_temp_c", l.max_air_temp_c},
                 {"min_dut_temp_c", l.min_dut_temp_c},         {"max_dut_temp_c", l.max_dut_temp_c},
                 {"max_rate_c_per_min", l.max_rate_c_per_min}, {"max_air_dut_diff_c", l.max_air_dut_diff_c}};
  j["control"] = {{"mode", p.control_mode == thermal::ControlMode::cascade ? "cascade" : "air_following"}};
  j["safe_state"] = {
      {"action", p.safe_state.action == thermal::SafeAction::go_to_safe_temp ? "go_to_safe_temp" : "hold"},
      {"safe_temp_c", p.safe_state.safe_temp_c},
      {"safe_hold_s", p.safe_state.safe_hold_s},
      {"resume_when_clear", p.safe_state.resume_when_clear},
      {"on_stop", p.safe_state.on_stop == thermal::StopHold::device_temp
                      ? "hold_device_temp"
                      : (p.safe_state.on_stop == thermal::StopHold::safe_temp ? "safe_temp" : "stop_chamber")}};
  j["recovery"] = {{"clear_for_s", p.recovery.clear_for_s},
                   {"max_suspensions_per_hour", p.recovery.max_suspensions_per_hour},
                   {"recover_within_s", p.recovery.recover_within_s},
                   {"reconnect_min_s", p.recovery.reconnect_min_s},
                   {"reconnect_max_s", p.recovery.reconnect_max_s},
                   {"channel_retries", p.recovery.channel_retries}};
  j["fit"] = {{"t_ref_c", p.fit.t_ref_c},
              {"max_bias_order", p.fit.max_bias_order},
              {"max_sf_order", p.fit.max_sf_order},
              {"use_lag", p.fit.use_lag},
              {"use_hysteresis", p.fit.use_hysteresis},
              {"temp_noise_c", p.fit.temp_noise_c}};
  if (p.training) {
    j["training"] = {{"max_cycles", p.training->max_cycles},
                     {"last_n", p.training->last_n},
                     {"bias_spread_limit_ug", p.training->bias_spread_limit_ug},
                     {"sf_spread_limit_ppm", p.training->sf_spread_limit_ppm},
                     {"stop_early", p.training->stop_early},
                     {"bias_order", p.training->bias_order},
                     {"sf_order", p.training->sf_order}};
  } else {
    j["training"] = nullptr;
  }
  if (p.acceptance) {
    j["acceptance"] = {{"max_abs_bias_mg", p.acceptance->max_abs_bias_mg},
                       {"max_bias_tc_ug_per_c", p.acceptance->max_bias_tc_ug_per_c},
                       {"max_sf_tc_ppm_per_c", p.acceptance->max_sf_tc_ppm_per_c},
                       {"max_residual_ug", p.acceptance->max_residual_ug},
                       {"max_noise_ug", p.acceptance->max_noise_ug}};
  } else {
    j["acceptance"] = nullptr;
  }
  if (p.check) {
    j["check"] = {{"noise_ug", p.check->noise_ug},
                  {"temp_noise_c", p.check->temp_noise_c},
                  {"residual_limit_ug", p.check->residual_limit_ug}};
  } else {
    j["check"] = nullptr;
  }
  return j;
}

json plan_errors_to_json(const std::vector<PlanError>& errors) {
  json arr = json::array();
  for (const auto& e : errors)
    arr.push_back({{"file", e.file}, {"line", e.line}, {"column", e.column}, {"key", e.key}, {"message", e.message}});
  return arr;
}

}  // namespace ats::station
