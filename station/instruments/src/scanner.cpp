// scanner.cpp — SCPI scanner driver over a serial line.
#include "ats/station/instruments/scanner.hpp"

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

namespace {
constexpr double kAllowedNplc[] = {0.02, 0.2, 1, 2, 10, 20, 100, 200};
constexpr double kAllowedRangeV[] = {0.1, 1, 10, 100, 300};

bool one_of(double v, const double* begin, const double* end) {
  return std::any_of(begin, end, [v](double a) { return std::abs(a - v) <= 1e-9 * a; });
}

bool valid_channel(int c) { return c >= 101 && c <= 399 && c % 100 >= 1 && c % 100 <= 40; }

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

std::optional<double> Scan::value(int channel) const {
  for (const auto& r : readings) {
    if (r.channel == channel) return r.value;
  }
  return std::nullopt;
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
      if (!valid_channel(ch)) {
        return bad(std::string(field) + ": channel " + std::to_string(ch) + " does not exist (expected 101…399, slot channel 01…40)");
      }
      if (!seen.insert(ch).second) return bad(std::string(field) + ": channel " + std::to_string(ch) + " listed twice");
    }
  }
  if (!one_of(c.nplc, std::begin(kAllowedNplc), std::end(kAllowedNplc))) {
    return bad("nplc " + fmt(c.nplc) + " (expected 0.02, 0.2, 1, 2, 10, 20, 100 or 200)");
  }
  if (!one_of(c.volts_range_v, std::begin(kAllowedRangeV), std::end(kAllowedRangeV))) {
    return bad("volts_range_v " + fmt(c.volts_range_v) + " (expected 0.1, 1, 10, 100 or 300)");
  }
  if (!(c.over_range_fraction >= 1.0 && c.over_range_fraction <= 1.2)) {
    return bad("over_range_fraction " + fmt(c.over_range_fraction) + " (expected 1.0 to 1.2)");
  }
  if (!(c.temp_min_c < c.temp_max_c)) return bad("temp_min_c must be below temp_max_c");
  return {};
}

ScpiScanner::ScpiScanner(ScpiScannerOptions options) : options_(std::move(options)) {}

std::string ScpiScanner::endpoint() const { return "scpi:" + options_.device + "@" + describe(options_.serial); }

Status ScpiScanner::connect() {
  if (auto s = port_.open(options_.device, options_.serial); !s) return s;
  auto id = identify();
  if (!id) return std::unexpected(id.error());
  identity_ = id.value();
  return {};
}

Status ScpiScanner::send(const std::string& command) {
  auto s = port_.write_line(command, options_.reply_timeout_ms);
  if (!s) return std::unexpected(Error{s.error().kind, "scanner " + endpoint() + ": " + command + ": " + s.error().message});
  return s;
}

Result<std::string> ScpiScanner::query(const std::string& command, int timeout_ms) {
  port_.discard_input();  // a late reply to an earlier query must not be taken for this one
  if (auto s = send(command); !s) return std::unexpected(s.error());
  auto line = port_.read_line(timeout_ms);
  if (!line) return std::unexpected(Error{line.error().kind, "scanner " + endpoint() + ": " + command + ": " + line.error().message});
  last_raw_ = line.value();
  return line;
}

Result<std::string> ScpiScanner::identify() {
  auto reply = query("*IDN?", options_.reply_timeout_ms);
  if (!reply) return reply;
  const auto& r = reply.value();
  if (std::count(r.begin(), r.end(), ',') != 3) {
    return fatal("scanner " + endpoint() + ": *IDN? reply \"" + scpi::printable(r) +
                     "\" is not \"maker,model,serial,firmware\"");
  }
  return reply;
}

Status ScpiScanner::check_error_queue(const std::string& context) {
  std::string errors;
  for (int i = 0; i < options_.max_queue_errors; ++i) {
    auto reply = query("SYST:ERR?", options_.reply_timeout_ms);
    if (!reply) return std::unexpected(reply.error());
    const auto e = scpi::parse_queue_error(reply.value());
    if (!e) {
      return retryable("scanner " + endpoint() + ": SYST:ERR? reply \"" +
                           scpi::printable(reply.value()) + "\" is not code,\"text\"");
    }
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
  port_.discard_input();
  if (auto s = send("SYSTem:RIG:RUN \"" + guid + "\""); !s) return s;
  return check_error_queue("SYSTem:RIG:RUN");
}

Status ScpiScanner::configure(const ScanConfig& config) {
  if (auto s = validate(config); !s) return s;
  config_.reset();
  layout_.clear();
  const std::string nplc = fmt(config.nplc);
  std::vector<std::string> commands = {"*CLS"};
  if (!config.volts_channels.empty()) {
    const auto list = scpi::format_channel_list(config.volts_channels);
    commands.push_back("CONF:VOLT:DC " + fmt(config.volts_range_v) + ",DEF," + list);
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
  port_.discard_input();
  for (const auto& c : commands) {
    if (auto s = send(c); !s) return s;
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
  const double volts_limit = config_->over_range_fraction * config_->volts_range_v;
  for (std::size_t i = 0; i < layout_.size(); ++i) {
    const double v = values.value()[i];
    auto& r = scan.readings[i];
    r.value = v;
    std::string why;
    if (std::abs(v) >= scpi::kOverloadValue * 0.999) {
      why = "overload";
    } else if (r.kind == ChannelKind::volts_dc && std::abs(v) > volts_limit) {
      why = "expected |V| <= " + fmt(volts_limit) + " on the " + fmt(config_->volts_range_v) + " V range";
    } else if (r.kind == ChannelKind::temp_c && (v < config_->temp_min_c || v > config_->temp_max_c)) {
      why = "expected " + fmt(config_->temp_min_c) + " to " + fmt(config_->temp_max_c) + " degC";
    }
    if (!why.empty()) {
      return retryable("scanner " + endpoint() + ": READ?: channel " + std::to_string(r.channel) +
                           " reading " + scpi::format_reading(v) + " is out of range (" + why +
                           "); raw reply \"" + scpi::printable(raw) + "\"");
    }
  }
  return scan;
}

}  // namespace ats::station
