// scanner.cpp — SCPI scanner driver over a LineLink (serial line or TCP).
#include "ats/station/instruments/scanner.hpp"

#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/input/number_text.hpp"
#include "ats/station/instruments/scpi.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace ats::station {

using thermal::Error;
using thermal::Result;
using thermal::Status;
using thermal::fatal;
using thermal::retryable;

std::optional<double> Scan::value(int channel) const {
  for (const auto& r : readings) {
    if (r.channel == channel) return r.fault.empty() ? std::optional<double>(r.value) : std::nullopt;
  }
  return std::nullopt;
}

std::optional<std::string> Scan::fault(int channel) const {
  for (const auto& r : readings) {
    if (r.channel == channel) return r.fault.empty() ? std::nullopt : std::optional<std::string>(r.fault);
  }
  return std::nullopt;
}

std::vector<int> Scan::faulted_channels() const {
  std::vector<int> out;
  for (const auto& r : readings)
    if (!r.fault.empty()) out.push_back(r.channel);
  return out;
}

void Scan::replace(const ScanReading& reading) {
  for (auto& r : readings)
    if (r.channel == reading.channel) r = reading;
}

double scan_duration_s(std::size_t channels, double nplc, double mains_hz, double settle_s) {
  return static_cast<double>(channels) * (nplc / mains_hz + settle_s);
}

Status validate(const ScanConfig& c) {
  auto bad = [](const std::string& m) { return fatal("scan config: " + m); };
  if (c.volts_channels.empty() && c.temp_channels.empty()) return bad("volts_channels and temp_channels are both empty");
  std::set<int> seen;
  for (const auto* list : {&c.volts_channels, &c.temp_channels}) {
    const char* field = list == &c.volts_channels ? "volts_channels" : "temp_channels";
    for (int ch : *list) {
      if (!scanner_channel_exists(ch)) {
        return bad(std::string(field) + ": channel " + std::to_string(ch) + " does not exist (expected " +
                   scanner_channels_text() + ")");
      }
      if (!seen.insert(ch).second) return bad(std::string(field) + ": channel " + std::to_string(ch) + " listed twice");
    }
  }
  if (!scanner_nplc_allowed(c.nplc)) {
    return bad("nplc " + input::number_text("%g", c.nplc) + " (expected " + choices_text(kScannerNplcChoices) + ")");
  }
  if (!scanner_range_allowed(c.volts_range_v)) {
    return bad("volts_range_v " + input::number_text("%g", c.volts_range_v) + " (expected " +
               choices_text(kScannerVoltsRangesV) + ")");
  }
  if (!(c.over_range_fraction >= 1.0 && c.over_range_fraction <= 1.2)) {
    return bad("over_range_fraction " + input::number_text("%g", c.over_range_fraction) + " (expected 1.0 to 1.2)");
  }
  if (!(c.temp_min_c < c.temp_max_c)) return bad("temp_min_c must be below temp_max_c");
  return {};
}

ScpiScanner::ScpiScanner(ScpiScannerOptions options) : options_(std::move(options)) {}

std::string ScpiScanner::endpoint() const { return "scpi:" + describe_endpoint(options_.device, options_.serial); }

Status ScpiScanner::connect() {
  if (auto s = open_line_link(link_, options_.device, options_.serial, "scanner"); !s) return s;
  auto id = identify();
  if (!id) {
    link_->close();
    return std::unexpected(id.error());
  }
  identity_ = id.value();
  return {};
}

void ScpiScanner::disconnect() {
  if (link_) link_->close();
}

Status ScpiScanner::reconnect() {
  disconnect();
  config_.reset();
  layout_.clear();
  return connect();
}

Status ScpiScanner::send(const std::string& command) {
  if (!link_) return fatal("scanner " + endpoint() + ": " + command + ": not connected");
  auto s = link_->write_line(command, options_.reply_timeout_ms);
  if (!s) return std::unexpected(Error{s.error().kind, "scanner " + endpoint() + ": " + command + ": " + s.error().message});
  return s;
}

Status ScpiScanner::send_fresh(const std::string& command) {
  if (link_) link_->discard_input();  // a late reply to an earlier query must not be taken for this one
  return send(command);
}

Result<std::string> ScpiScanner::query(const std::string& command, int timeout_ms) {
  if (auto s = send_fresh(command); !s) return std::unexpected(s.error());
  auto line = link_->read_line(timeout_ms);
  if (!line) return std::unexpected(Error{line.error().kind, "scanner " + endpoint() + ": " + command + ": " + line.error().message});
  last_raw_ = line.value();
  return line;
}

Result<std::string> ScpiScanner::identify() {
  auto reply = query("*IDN?", options_.reply_timeout_ms);
  if (!reply) return reply;
  if (auto s = scpi::check_identity("scanner", endpoint(), reply.value()); !s) return std::unexpected(s.error());
  return reply;
}

Status ScpiScanner::check_error_queue(const std::string& context) {
  std::string errors;
  for (int i = 0; i < options_.max_queue_errors; ++i) {
    auto reply = query("SYST:ERR?", options_.reply_timeout_ms);
    if (!reply) return std::unexpected(reply.error());
    const auto e = scpi::parse_queue_error(reply.value());
    if (!e) return scpi::unexpected_reply("scanner", endpoint(), "SYST:ERR?", reply.value(), "is not code,\"text\"");
    if (e->code == 0) {
      if (errors.empty()) return {};
      return fatal("scanner " + endpoint() + ": instrument reported after " + context + ": " + errors);
    }
    if (!errors.empty()) errors += "; ";
    errors += scpi::format_queue_error(*e);
  }
  return fatal("scanner " + endpoint() + ": error queue not empty after " +
                   std::to_string(options_.max_queue_errors) + " reads after " + context + ": " + errors);
}

Status ScpiScanner::announce_rig_run(const std::string& guid) {
  if (auto s = send_fresh("SYSTem:RIG:RUN \"" + guid + "\""); !s) return s;
  return check_error_queue("SYSTem:RIG:RUN");
}

Status ScpiScanner::configure(const ScanConfig& config) {
  if (auto s = validate(config); !s) return s;
  config_.reset();
  layout_.clear();
  const std::string nplc = input::number_text("%g", config.nplc);
  std::vector<std::string> commands = {"*CLS"};
  if (!config.volts_channels.empty()) {
    const auto list = scpi::format_channel_list(config.volts_channels);
    commands.push_back("CONF:VOLT:DC " + input::number_text("%g", config.volts_range_v) + ",DEF," + list);
    commands.push_back("SENS:VOLT:DC:NPLC " + nplc + "," + list);
  }
  if (!config.temp_channels.empty()) {
    const auto list = scpi::format_channel_list(config.temp_channels);
    commands.push_back("CONF:TEMP RTD,85," + list);
    commands.push_back("SENS:TEMP:NPLC " + nplc + "," + list);
  }
  std::vector<int> all = config.volts_channels;
  all.insert(all.end(), config.temp_channels.begin(), config.temp_channels.end());
  commands.push_back("ROUT:SCAN " + scpi::format_channel_list(all));
  for (std::size_t i = 0; i < commands.size(); ++i) {
    if (auto s = i == 0 ? send_fresh(commands[i]) : send(commands[i]); !s) return s;
  }
  if (auto s = check_error_queue("configuration"); !s) return s;

  std::sort(all.begin(), all.end());
  for (int ch : all) {
    const bool is_temp = std::find(config.temp_channels.begin(), config.temp_channels.end(), ch) != config.temp_channels.end();
    layout_.push_back({ch, is_temp ? ChannelKind::temp_c : ChannelKind::volts_dc, 0.0});
  }
  config_ = config;
  return {};
}

std::string ScpiScanner::range_fault(const ScanReading& r, const std::string& raw) const {
  const double v = r.value;
  const double volts_limit = config_->over_range_fraction * config_->volts_range_v;
  std::string why;
  if (std::abs(v) >= scpi::kOverloadValue * 0.999) {
    why = "overload";
  } else if (r.kind == ChannelKind::volts_dc && std::abs(v) > volts_limit) {
    why = "expected |V| <= " + input::number_text("%g", volts_limit) + " on the " +
          input::number_text("%g", config_->volts_range_v) + " V range";
  } else if (r.kind == ChannelKind::temp_c && (v < config_->temp_min_c || v > config_->temp_max_c)) {
    why = "expected " + input::number_text("%g", config_->temp_min_c) + " to " +
          input::number_text("%g", config_->temp_max_c) + " degC";
  }
  if (why.empty()) return "";
  return "channel " + std::to_string(r.channel) + " reading " + scpi::format_reading(v) + " is out of range (" + why +
         "); raw reply \"" + scpi::printable(raw) + "\"";
}

Result<Scan> ScpiScanner::scan() {
  if (!config_) return fatal("scanner " + endpoint() + ": scan() before a successful configure()");
  const double duration_s = scan_duration_s(layout_.size(), config_->nplc, options_.mains_hz, options_.settle_s);
  const int timeout_ms = static_cast<int>(std::ceil(duration_s * 1000.0)) + options_.reply_timeout_ms;
  auto reply = query("READ?", timeout_ms);
  if (!reply) return std::unexpected(reply.error());
  const std::string& raw = reply.value();
  auto values = scpi::parse_readings(raw, layout_.size());
  if (!values) return std::unexpected(Error{values.error().kind, "scanner " + endpoint() + ": READ?: " + values.error().message});

  Scan scan;
  scan.raw_reply = raw;
  scan.readings = layout_;
  for (std::size_t i = 0; i < layout_.size(); ++i) {
    scan.readings[i].value = values.value()[i];
    scan.readings[i].fault = range_fault(scan.readings[i], raw);
  }
  return scan;
}

Result<ScanReading> ScpiScanner::read_channel(int channel) {
  if (!config_) return fatal("scanner " + endpoint() + ": read_channel() before a successful configure()");
  const auto at = std::find_if(layout_.begin(), layout_.end(), [&](const ScanReading& r) { return r.channel == channel; });
  if (at == layout_.end())
    return fatal("scanner " + endpoint() + ": channel " + std::to_string(channel) + " is not in the scan list");
  std::vector<int> all;
  for (const auto& r : layout_) all.push_back(r.channel);
  if (auto s = send("ROUT:SCAN " + scpi::format_channel_list({channel})); !s) return std::unexpected(s.error());
  const double duration_s = scan_duration_s(1, config_->nplc, options_.mains_hz, options_.settle_s);
  const int timeout_ms = static_cast<int>(std::ceil(duration_s * 1000.0)) + options_.reply_timeout_ms;
  auto reply = query("READ?", timeout_ms);
  // Restore the full list whatever the read gave, so the next scan() reads every channel.
  if (auto s = send("ROUT:SCAN " + scpi::format_channel_list(all)); !s) return std::unexpected(s.error());
  if (!reply) return std::unexpected(reply.error());
  auto values = scpi::parse_readings(reply.value(), 1);
  if (!values)
    return std::unexpected(Error{values.error().kind, "scanner " + endpoint() + ": READ? of channel " +
                                                          std::to_string(channel) + ": " + values.error().message});
  ScanReading r = *at;
  r.value = values.value()[0];
  r.fault = range_fault(r, reply.value());
  return r;
}

}  // namespace ats::station
