// espec_chamber.cpp — the ESPEC ASCII chamber driver (espec_chamber.hpp).
#include "ats/station/instruments/espec_chamber.hpp"

#include "ats/thermal/chamber_check.hpp"
#include "ats/thermal/espec_codec.hpp"

#include <chrono>
#include <cmath>
#include <thread>

namespace ats::station {

namespace espec_chamber_text {

std::string temp_text(double v) { return thermal::espec_decimal_text(v, 2); }

/// °F → °C, for the message that names a controller set to °F.
double f_to_c(double f) { return (f - 32.0) * 5.0 / 9.0; }

}  // namespace espec_chamber_text

namespace echt = espec_chamber_text;
using thermal::fatal;

EspecChamber::EspecChamber(std::unique_ptr<LineLink> link, thermal::EspecProtocol protocol,
                           thermal::LinkConfig link_config)
    : link_(std::move(link)), protocol_(std::move(protocol)), config_(link_config) {}

std::string EspecChamber::endpoint() const { return "espec:" + link_->endpoint(); }

thermal::Result<std::string> EspecChamber::exchange_once(std::string_view command) {
  if (!link_->is_open()) return fatal(endpoint() + ": " + std::string(command) + ": link not open");
  link_->discard_input();  // a late reply to an earlier command is not this one's
  auto prefix = [&](const thermal::Error& e) {
    return thermal::Error{e.kind, endpoint() + ": " + std::string(command) + ": " + e.message};
  };
  if (auto st = link_->write_line(command, config_.response_timeout_ms); !st) return std::unexpected(prefix(st.error()));
  auto line = link_->read_line(config_.response_timeout_ms);
  if (!line) return std::unexpected(prefix(line.error()));
  return std::string(thermal::trim_espec(*line));
}

thermal::Result<std::string> EspecChamber::query(std::string_view command) {
  thermal::Result<std::string> r;
  for (int attempt = 0; attempt <= config_.retries; ++attempt) {
    if (attempt > 0 && config_.backoff_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(config_.backoff_ms));
    r = exchange_once(command);
    if (r) {
      if (auto refused = thermal::espec_refusal(*r, command)) {
        refused->message = endpoint() + ": " + refused->message;
        r = std::unexpected(*refused);
      }
    }
    if (r || r.error().kind != thermal::OutcomeKind::retryable) return r;
  }
  return r;
}

thermal::Status EspecChamber::command(const std::string& line) {
  auto reply = query(line);
  if (!reply) return std::unexpected(reply.error());
  if (auto st = thermal::check_set_reply(*reply, line); !st)
    return std::unexpected(thermal::Error{st.error().kind, endpoint() + ": " + st.error().message});
  return {};
}

thermal::Result<thermal::ChamberReading> EspecChamber::read() {
  auto temp = query("TEMP?");
  if (!temp) return std::unexpected(temp.error());
  auto t = thermal::parse_temp_reply(*temp);
  if (!t) return fatal(endpoint() + ": " + t.error().message);
  auto mon = query("MON?");
  if (!mon) return std::unexpected(mon.error());
  auto m = thermal::parse_mon_reply(*mon);
  if (!m) return fatal(endpoint() + ": " + m.error().message);
  thermal::ChamberReading r;
  r.air_temp_c = t->pv_c;
  r.setpoint_c = t->sp_c;
  r.running = m->mode == protocol_.run_mode;
  r.mode = m->mode;
  r.alarm_bits = static_cast<std::uint32_t>(m->alarm_count);
  return r;
}

thermal::Result<double> EspecChamber::read_setpoint_c() {
  auto temp = query("TEMP?");
  if (!temp) return std::unexpected(temp.error());
  auto t = thermal::parse_temp_reply(*temp);
  if (!t) return fatal(endpoint() + ": " + t.error().message);
  return t->sp_c;
}

double EspecChamber::setpoint_resolution_c(double) const { return protocol_.setpoint_step_c(); }

thermal::Status EspecChamber::write_setpoint_c(double setpoint_c) {
  if (!std::isfinite(setpoint_c) || setpoint_c < protocol_.range_min_c || setpoint_c > protocol_.range_max_c)
    return fatal(endpoint() + ": setpoint " + echt::temp_text(setpoint_c) + " °C is outside the range of protocol " +
                 protocol_.name + " (" + echt::temp_text(protocol_.range_min_c) + ".." + echt::temp_text(protocol_.range_max_c) +
                 " °C); not sent");
  return command(thermal::temp_set_command(setpoint_c, protocol_.setpoint_decimals));
}

thermal::Status EspecChamber::write_ramp_rate_c_per_min(double) {
  return fatal(endpoint() + ": protocol " + protocol_.name +
               " has no controller-side ramp (constant mode only): the station ramps the setpoint itself");
}

thermal::Status EspecChamber::start() { return command(thermal::mode_set_command(protocol_.run_mode)); }
thermal::Status EspecChamber::stop() { return command(thermal::mode_set_command(protocol_.stop_mode)); }

thermal::Status EspecChamber::check_takes_setpoint(double held_c) {
  const double step = protocol_.setpoint_step_c();
  const double probe_c = held_c - step >= protocol_.range_min_c ? held_c - step : held_c + step;
  for (const double target : {probe_c, held_c}) {
    const std::string cmd = thermal::temp_set_command(target, protocol_.setpoint_decimals);
    if (auto st = command(cmd); !st) return st;
    auto back = read_setpoint_c();
    if (!back) return std::unexpected(back.error());
    if (std::abs(*back - target) > step / 2)
      return fatal(endpoint() + ": the controller does not take setpoints: \"" + cmd + "\" was answered but it holds " +
                   echt::temp_text(*back) + " °C; likely cause: the controller is in local (front-panel) operation, a "
                   "program is running, or the setpoint is locked");
  }
  return {};
}

thermal::Status EspecChamber::connect() {
  if (auto st = link_->open(); !st) return std::unexpected(st.error());
  auto id = query(protocol_.identity_query);
  if (!id && id.error().kind == thermal::OutcomeKind::retryable) return std::unexpected(id.error());
  identity_ = id ? *id : "";  // a refusal: the model has no identity query

  auto temp = query("TEMP?");
  if (!temp) return std::unexpected(temp.error());
  auto t = thermal::parse_temp_reply(*temp);
  if (!t) return fatal(endpoint() + ": " + t.error().message);
  const std::string mismatch = endpoint() + ": the controller does not match protocol " + protocol_.name + ": ";
  for (const auto& [what, v] : {std::pair{"PV", t->pv_c}, std::pair{"SP", t->sp_c}})
    if (!thermal::plausible_temp_c(v))
      return fatal(mismatch + what + " " + thermal::implausible_temp_reason(v));
  const double tol = protocol_.setpoint_step_c();
  const bool upper_out = t->upper_c > protocol_.range_max_c + tol || t->upper_c < protocol_.range_min_c - tol;
  const bool lower_out = t->lower_c < protocol_.range_min_c - tol || t->lower_c > protocol_.range_max_c + tol;
  if (upper_out || lower_out || !(t->lower_c < t->upper_c)) {
    const double v = upper_out ? t->upper_c : t->lower_c;
    return fatal(mismatch + "it reports its " + (upper_out ? "upper" : "lower") + " limit as " + echt::temp_text(v) +
                 " (limits " + echt::temp_text(t->lower_c) + ".." + echt::temp_text(t->upper_c) + "), outside the protocol's range " +
                 echt::temp_text(protocol_.range_min_c) + ".." + echt::temp_text(protocol_.range_max_c) +
                 " °C; likely cause: the controller is set to °F (" + echt::temp_text(v) + " °F = " + echt::temp_text(echt::f_to_c(v)) +
                 " °C) or the protocol file names another chamber model");
  }
  auto mode = query("MODE?");
  if (!mode) return std::unexpected(mode.error());
  if (auto m = thermal::parse_mode_reply(*mode); !m) return fatal(mismatch + m.error().message);
  return check_takes_setpoint(t->sp_c);
}

thermal::Result<std::unique_ptr<EspecChamber>> open_espec_chamber(const std::string& endpoint,
                                                                  const SerialSettings& serial,
                                                                  const thermal::EspecProtocol& protocol,
                                                                  const thermal::LinkConfig& link_config) {
  if (auto st = thermal::validate(link_config); !st) return fatal(endpoint + ": " + st.error().message);
  auto link = make_line_link(endpoint, serial, LineEnding::crlf);
  if (!link) return std::unexpected(link.error());
  auto chamber = std::make_unique<EspecChamber>(std::move(link).value(), protocol, link_config);
  if (auto st = chamber->connect(); !st) return std::unexpected(st.error());
  if (auto st = thermal::check_chamber_at_connect(*chamber); !st) {
    if (st.error().kind == thermal::OutcomeKind::retryable) return std::unexpected(st.error());
    return fatal(st.error().message + " (protocol file " + (protocol.file.empty() ? protocol.name : protocol.file) + ")");
  }
  return chamber;
}

}  // namespace ats::station
