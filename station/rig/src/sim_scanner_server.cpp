// sim_scanner_server.cpp — SCPI scanner simulator (command set: docs/instruments.md).
#include "ats/station/rig/sim_scanner_server.hpp"

#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/station/rig/pty_line_server.hpp"
#include "ats/station/rig/tcp_line_server.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

namespace ats::station {

using thermal::Status;

namespace {
constexpr std::size_t kErrorQueueSize = 20;
std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

SimScannerServer::SimScannerServer(ScanSource& source, const thermal::Clock& clock, SimScannerOptions options)
    : source_(source), clock_(clock), options_(std::move(options)) {}

Status SimScannerServer::start() {
  if (server_ && server_->running()) return thermal::fatal("scanner simulator: already serving on " + client_path());
  auto handler = [this](const std::string& line) { handle(line); };
  if (options_.tcp_port) {
    auto tcp = std::make_unique<TcpLineServer>();
    if (auto st = tcp->start(*options_.tcp_port, handler); !st) return st;
    server_ = std::move(tcp);
  } else {
    auto pty = std::make_unique<PtyLineServer>();
    if (auto st = pty->start(options_.link_path, handler); !st) return st;
    server_ = std::move(pty);
  }
  return {};
}

void SimScannerServer::stop() {
  if (server_) server_->stop();
}

const std::string& SimScannerServer::client_path() const {
  static const std::string none;
  return server_ ? server_->client_path() : none;
}

void SimScannerServer::inject_fault(ScannerFault fault, int channel) {
  std::lock_guard lock(mutex_);
  faults_.push_back({fault, channel});
}

void SimScannerServer::set_open_channel(int channel, int reads) {
  std::lock_guard lock(mutex_);
  if (reads == 0) open_channels_.erase(channel);
  else open_channels_[channel] = reads;
}

void SimScannerServer::push_error(int code, const std::string& text) {
  std::lock_guard lock(mutex_);
  error(code, text);
}

void SimScannerServer::fail_next_command(int code, const std::string& text) {
  std::lock_guard lock(mutex_);
  fail_next_command_ = scpi::QueueError{code, text};
}

double SimScannerServer::last_scan_duration_s() const {
  std::lock_guard lock(mutex_);
  return last_duration_s_;
}

std::vector<double> SimScannerServer::last_sample_times_s() const {
  std::lock_guard lock(mutex_);
  return last_times_s_;
}

long SimScannerServer::reads_served() const {
  std::lock_guard lock(mutex_);
  return reads_;
}

void SimScannerServer::error(int code, const std::string& text) {
  if (errors_.size() >= kErrorQueueSize) {
    errors_.back() = {-350, "Queue overflow"};
    return;
  }
  errors_.push_back({code, text});
}

void SimScannerServer::handle(const std::string& line) {
  const auto c = scpi::parse_command(line);
  if (c.header.empty()) return;
  if (!c.query && c.header.front() != '*') {
    std::lock_guard lock(mutex_);
    if (fail_next_command_) {
      error(fail_next_command_->code, fail_next_command_->text);
      fail_next_command_.reset();
      return;
    }
  }
  using scpi::header_matches;
  if (c.query && header_matches(c.header, "*IDN")) {
    server_->reply(options_.identity);
  } else if (c.query && header_matches(c.header, "SYSTem:ERRor[:NEXT]")) {
    std::string reply;
    {
      std::lock_guard lock(mutex_);
      scpi::QueueError e{0, "No error"};
      if (!errors_.empty()) {
        e = errors_.front();
        errors_.pop_front();
      }
      reply = scpi::format_queue_error(e);
    }
    server_->reply(reply);
  } else if (!c.query && header_matches(c.header, "*CLS")) {
    std::lock_guard lock(mutex_);
    errors_.clear();
  } else if (!c.query && header_matches(c.header, "*RST")) {
    std::lock_guard lock(mutex_);
    channels_.clear();
    scan_list_.clear();
  } else if (!c.query && header_matches(c.header, "CONFigure:VOLTage[:DC]")) {
    handle_configure(c, ChannelKind::volts_dc);
  } else if (!c.query && header_matches(c.header, "CONFigure:TEMPerature")) {
    handle_configure(c, ChannelKind::temp_c);
  } else if (!c.query && header_matches(c.header, "[SENSe:]VOLTage[:DC]:NPLCycles")) {
    handle_nplc(c, ChannelKind::volts_dc);
  } else if (!c.query && header_matches(c.header, "[SENSe:]TEMPerature:NPLCycles")) {
    handle_nplc(c, ChannelKind::temp_c);
  } else if (header_matches(c.header, "ROUTe:SCAN")) {
    if (c.query) {
      std::string reply;
      {
        std::lock_guard lock(mutex_);
        reply = scpi::format_channel_list(scan_list_);
      }
      server_->reply(reply);
    } else {
      handle_scan(c);
    }
  } else if (c.query && header_matches(c.header, "READ")) {
    handle_read();
  } else if (!c.query && header_matches(c.header, "SYSTem:RIG:RUN")) {
    // Rig only (no instrument has it): which station run starts; the GUID, quoted.
    std::string guid = c.args;
    if (guid.size() >= 2 && guid.front() == '"' && guid.back() == '"') guid = guid.substr(1, guid.size() - 2);
    if (guid.empty()) {
      std::lock_guard lock(mutex_);
      error(-109, "Missing parameter");
    } else {
      source_.announce_run(guid);
    }
  } else {
    std::lock_guard lock(mutex_);
    error(-113, "Undefined header");
  }
}

void SimScannerServer::handle_configure(const scpi::Command& c, ChannelKind kind) {
  const auto [params, list_text] = scpi::split_channel_list(c.args);
  std::lock_guard lock(mutex_);
  auto list = scpi::parse_channel_list(list_text);
  if (list_text.empty() || !list) return error(-224, "Illegal parameter value");
  std::vector<std::string> p;
  for (std::size_t start = 0; start <= params.size() && !params.empty();) {
    const auto comma = params.find(',', start);
    p.push_back(upper(params.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (kind == ChannelKind::volts_dc) {
    if (!p.empty() && p[0] != "AUTO" && p[0] != "DEF" && p[0] != "MIN" && p[0] != "MAX") {
      const auto range = scpi::parse_number(p[0]);
      if (!range || !scanner_range_allowed(*range)) {
        return error(-224, "Illegal parameter value");
      }
    }
  } else {
    // CONF:TEMP {RTD|FRTD|DEF},{85|PT100|DEF}: only platinum RTDs are simulated.
    const bool transducer_ok = p.size() >= 1 && (p[0] == "RTD" || p[0] == "FRTD" || p[0] == "DEF");
    const bool type_ok = p.size() >= 2 && (p[1] == "85" || p[1] == "PT100" || p[1] == "DEF");
    if (!transducer_ok || !type_ok) return error(-224, "Illegal parameter value");
  }
  for (int ch : list.value()) {
    if (!scanner_channel_exists(ch)) return error(-224, "Illegal parameter value");
  }
  for (int ch : list.value()) channels_[ch] = ChannelSetup{kind, 10};
}

void SimScannerServer::handle_nplc(const scpi::Command& c, ChannelKind kind) {
  const auto [value_text, list_text] = scpi::split_channel_list(c.args);
  std::lock_guard lock(mutex_);
  const auto nplc = scpi::parse_number(value_text);
  if (!nplc || !scanner_nplc_allowed(*nplc)) {
    return error(-224, "Illegal parameter value");
  }
  std::vector<int> targets;
  if (list_text.empty()) {
    for (const auto& [ch, setup] : channels_) {
      if (setup.kind == kind) targets.push_back(ch);
    }
  } else {
    auto list = scpi::parse_channel_list(list_text);
    if (!list) return error(-224, "Illegal parameter value");
    targets = list.value();
  }
  for (int ch : targets) {
    const auto it = channels_.find(ch);
    if (it == channels_.end() || it->second.kind != kind) return error(-221, "Settings conflict");
  }
  for (int ch : targets) channels_[ch].nplc = *nplc;
}

void SimScannerServer::handle_scan(const scpi::Command& c) {
  std::lock_guard lock(mutex_);
  auto list = scpi::parse_channel_list(c.args);
  if (!list) return error(-224, "Illegal parameter value");
  std::vector<int> channels = list.value();
  for (int ch : channels) {
    if (!channels_.count(ch)) return error(-221, "Settings conflict");
  }
  std::sort(channels.begin(), channels.end());
  channels.erase(std::unique(channels.begin(), channels.end()), channels.end());
  scan_list_ = channels;
}

void SimScannerServer::handle_read() {
  std::string reply;
  double wall_delay_s = 0;
  bool send = true;
  {
    std::lock_guard lock(mutex_);
    if (scan_list_.empty()) return error(-221, "Settings conflict");
    std::optional<PendingFault> fault;
    if (!faults_.empty()) {
      fault = faults_.front();
      faults_.pop_front();
    }
    const double t0_s = clock_.now_s();
    double offset_s = 0;
    last_times_s_.clear();
    for (std::size_t i = 0; i < scan_list_.size(); ++i) {
      const int ch = scan_list_[i];
      const auto& setup = channels_.at(ch);
      const double integration_s = setup.nplc / options_.mains_hz;
      const double t_s = t0_s + offset_s + integration_s / 2;
      offset_s += integration_s + options_.settle_s;
      last_times_s_.push_back(t_s);
      double v = source_.value(ch, setup.kind, t_s);
      const int fault_channel = fault && fault->channel != 0 ? fault->channel : scan_list_.front();
      if (fault && fault->fault == ScannerFault::out_of_range && ch == fault_channel) v = scpi::kOverloadValue;
      if (auto open = open_channels_.find(ch); open != open_channels_.end()) {
        v = scpi::kOverloadValue;
        if (open->second > 0 && --open->second == 0) open_channels_.erase(open);
      }
      if (i > 0) reply += ',';
      reply += scpi::format_reading(v);
    }
    last_duration_s_ = offset_s;
    ++reads_;
    if (options_.time_scale > 0) wall_delay_s = offset_s / options_.time_scale;
    if (fault) {
      switch (fault->fault) {
        case ScannerFault::garbage_reply: reply = "+1.0#3E+0\x7f,@@GARBAGE\x15"; break;
        case ScannerFault::no_reply: send = false; break;
        case ScannerFault::late_reply: wall_delay_s += options_.late_reply_delay_s; break;
        case ScannerFault::out_of_range: break;
      }
    }
  }
  if (!send) return;
  if (wall_delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wall_delay_s));
  server_->reply(reply);
}

}  // namespace ats::station
