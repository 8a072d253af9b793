#include "ats/station/run/progress.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace ats::station {

std::string format_duration(double seconds) {
  if (!(seconds > 0.0)) return "0s";
  auto total = static_cast<long long>(std::llround(seconds));
  const long long h = total / 3600, m = (total % 3600) / 60, s = total % 60;
  char buf[48];
  if (h > 0)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", h, m, s);
  else if (m > 0)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", m, s);
  else
    std::snprintf(buf, sizeof buf, "%llds", s);
  return buf;
}

namespace {
std::string temp_or_dash(const std::optional<double>& t, const char* fmt) {
  if (!t) return "--";
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, *t);
  return buf;
}
}  // namespace

std::string format_status_line(const ProgressSnapshot& p) {
  std::string line = p.state;
  if (p.segment > 0) {
    line += " | seg " + std::to_string(p.segment) + "/" + std::to_string(p.segment_count);
    if (!p.segment_label.empty()) line += " " + p.segment_label;
    if (p.cycle_count > 1) line += " | cycle " + std::to_string(p.cycle) + "/" + std::to_string(p.cycle_count);
  }
  line += " | air " + temp_or_dash(p.air_temp_c, "%+.1f") + " °C DUT " +
          temp_or_dash(p.dut_temp_c, "%+.1f") + " °C " + temp_or_dash(p.rate_c_per_min, "%+.2f") +
          " °C/min";
  line += " | samples " + std::to_string(p.samples) + " missed " + std::to_string(p.missed_deadlines);
  line += " | ETA " + (p.eta_s ? format_duration(*p.eta_s) : std::string("--"));
  return line;
}

std::string format_progress_json(const ProgressSnapshot& p) {
  auto opt = [](const std::optional<double>& v) -> nlohmann::json {
    return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  nlohmann::json j{{"type", "progress"},
                   {"run_id", p.run_id},
                   {"guid", p.run_guid},
                   {"state", p.state},
                   {"segment", p.segment},
                   {"segment_count", p.segment_count},
                   {"segment_label", p.segment_label},
                   {"cycle", p.cycle},
                   {"cycle_count", p.cycle_count},
                   {"air_temp_c", opt(p.air_temp_c)},
                   {"dut_temp_c", opt(p.dut_temp_c)},
                   {"rate_c_per_min", opt(p.rate_c_per_min)},
                   {"samples", p.samples},
                   {"missed_deadlines", p.missed_deadlines},
                   {"time_s", p.time_s},
                   {"eta_s", opt(p.eta_s)}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

ProgressMode choose_progress_mode(bool json, bool stdout_is_tty) {
  if (json) return ProgressMode::json_lines;
  return stdout_is_tty ? ProgressMode::tty_line : ProgressMode::plain_lines;
}

ProgressPrinter::ProgressPrinter(std::ostream& out, ProgressMode mode, double min_period_s)
    : out_(out), mode_(mode), min_period_s_(min_period_s) {}

void ProgressPrinter::update(const ProgressSnapshot& p, double wall_s, bool force) {
  if (mode_ == ProgressMode::quiet) return;
  if (!force && last_wall_s_ && wall_s - *last_wall_s_ < min_period_s_) return;
  last_wall_s_ = wall_s;
  switch (mode_) {
    case ProgressMode::tty_line: {
      const std::string line = format_status_line(p);
      out_ << '\r' << line;
      // Blank out what is left of a longer previous line.
      if (line.size() < last_len_) out_ << std::string(last_len_ - line.size(), ' ');
      last_len_ = line.size();
      line_open_ = true;
      out_.flush();
      break;
    }
    case ProgressMode::plain_lines: out_ << format_status_line(p) << '\n' << std::flush; break;
    case ProgressMode::json_lines: out_ << format_progress_json(p) << '\n' << std::flush; break;
    case ProgressMode::quiet: break;
  }
}

void ProgressPrinter::clear_tty_line() {
  if (!line_open_) return;
  out_ << '\r' << std::string(last_len_, ' ') << '\r';
  line_open_ = false;
  last_len_ = 0;
}

void ProgressPrinter::message(const std::string& text) {
  switch (mode_) {
    case ProgressMode::quiet: return;
    case ProgressMode::json_lines:
      out_ << nlohmann::json{{"type", "message"}, {"text", text}}.dump(-1, ' ', false,
                                                                      nlohmann::json::error_handler_t::replace)
           << '\n' << std::flush;
      return;
    case ProgressMode::tty_line: clear_tty_line(); [[fallthrough]];
    case ProgressMode::plain_lines: out_ << text << '\n' << std::flush; return;
  }
}

void ProgressPrinter::finish() {
  if (mode_ == ProgressMode::tty_line && line_open_) {
    out_ << '\n' << std::flush;
    line_open_ = false;
    last_len_ = 0;
  }
}

}  // namespace ats::station
