// espec_codec.cpp — ESPEC command text and reply parsing (espec_codec.hpp).
#include "ats/thermal/espec_codec.hpp"

#include "ats/input/number_text.hpp"
#include "ats/input/text.hpp"

#include <algorithm>

#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace ats::thermal {

namespace espec_codec_text {

std::vector<std::string_view> split_fields(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == ',') {
      out.push_back(trim_espec(s.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

std::string quoted(std::string_view s) { return "\"" + input::printable(s) + "\""; }

bool is_mode_word(std::string_view w) {
  if (w.empty()) return false;
  for (char c : w)
    if (!std::isupper(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace espec_codec_text

namespace ect = espec_codec_text;

std::string_view trim_espec(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) text.remove_suffix(1);
  return text;
}

Result<double> parse_espec_number(std::string_view field, const std::string& what, bool allow_s_prefix) {
  std::string_view s = trim_espec(field);
  if (allow_s_prefix && !s.empty() && (s.front() == 'S' || s.front() == 's')) s.remove_prefix(1);
  bool well_formed = true, any_digit = false;
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    well_formed = s.empty() || s.front() != '-';  // one sign
  }
  // Digits, one point, a leading minus: nothing from_chars would read as nan/inf/hex.
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (std::isdigit(static_cast<unsigned char>(c))) any_digit = true;
    else if (!(c == '.' || (c == '-' && i == 0))) well_formed = false;
  }
  double v = 0.0;
  if (well_formed && any_digit) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc() && end == s.data() + s.size() && std::isfinite(v)) return v;
  }
  return fatal(what + ": expected a number, got " + ect::quoted(field));
}

std::optional<Error> espec_refusal(std::string_view reply, std::string_view command) {
  const std::string_view r = trim_espec(reply);
  if (!r.starts_with("NA")) return std::nullopt;
  std::string_view reason = r.substr(2);
  if (!reason.empty() && reason.front() == ':') reason.remove_prefix(1);
  reason = trim_espec(reason);
  const std::string msg = std::string(command) + ": the controller refused (" + ect::quoted(r) + ")";
  if (reason == "DATA NOT READY") return Error{OutcomeKind::retryable, msg + ", not ready yet"};
  return Error{OutcomeKind::fatal, msg};
}

Status check_set_reply(std::string_view reply, std::string_view command) {
  if (auto e = espec_refusal(reply, command)) return std::unexpected(*e);
  if (trim_espec(reply).starts_with("OK")) return {};
  return fatal(std::string(command) + ": unexpected reply " + ect::quoted(reply) + " (expected \"OK: …\" or \"NA: …\")");
}

namespace {

/// The four comma-separated fields of a query's reply; a refusal ("NA: …") or another
/// count is the error, naming `command` and what was `expected`.
Result<std::vector<std::string_view>> four_fields(std::string_view reply, std::string_view command,
                                                  std::string_view expected) {
  if (auto e = espec_refusal(reply, command)) return std::unexpected(*e);
  auto f = ect::split_fields(reply);
  if (f.size() != 4)
    return fatal(std::string(command) + ": expected " + std::string(expected) + ", got " + ect::quoted(reply));
  return f;
}

}  // namespace

Result<EspecTemp> parse_temp_reply(std::string_view reply) {
  const auto fields = four_fields(reply, "TEMP?", "\"PV,SP,upper,lower\" (4 numbers)");
  if (!fields) return std::unexpected(fields.error());
  const auto& f = *fields;
  EspecTemp t;
  double* out[] = {&t.pv_c, &t.sp_c, &t.upper_c, &t.lower_c};
  const char* names[] = {"TEMP? PV", "TEMP? SP", "TEMP? upper limit", "TEMP? lower limit"};
  for (int i = 0; i < 4; ++i) {
    auto v = parse_espec_number(f[static_cast<std::size_t>(i)], names[i], true);
    if (!v) return std::unexpected(v.error());
    *out[i] = *v;
  }
  return t;
}

Result<std::string> parse_mode_reply(std::string_view reply) {
  if (auto e = espec_refusal(reply, "MODE?")) return std::unexpected(*e);
  std::string_view w = trim_espec(reply);
  if (const auto sp = w.find(' '); sp != std::string_view::npos) w = w.substr(0, sp);  // "RUN 1" → "RUN"
  if (!ect::is_mode_word(w)) return fatal("MODE?: expected a mode word (CONSTANT, STANDBY, OFF, RUN), got " + ect::quoted(reply));
  return std::string(w);
}

Result<EspecMonitor> parse_mon_reply(std::string_view reply) {
  const auto fields = four_fields(reply, "MON?", "\"temperature,humidity,mode,alarms\" (4 fields)");
  if (!fields) return std::unexpected(fields.error());
  const auto& f = *fields;
  EspecMonitor m;
  auto t = parse_espec_number(f[0], "MON? temperature");
  if (!t) return std::unexpected(t.error());
  m.temp_c = *t;
  if (!f[1].empty()) {
    auto h = parse_espec_number(f[1], "MON? humidity");
    if (!h) return std::unexpected(h.error());
    m.humidity_pct = *h;
  }
  auto mode = parse_mode_reply(f[2]);
  if (!mode) return fatal("MON? mode: expected a mode word, got " + ect::quoted(f[2]));
  m.mode = *mode;
  auto a = parse_espec_number(f[3], "MON? alarm count");
  if (!a || *a < 0 || *a != std::floor(*a) || *a > 1000)
    return fatal("MON? alarm count: expected a whole number 0..1000, got " + ect::quoted(f[3]));
  m.alarm_count = static_cast<int>(*a);
  return m;
}

std::string espec_decimal_text(double v, int decimals) {
  static constexpr const char* kFormats[] = {"%.0f", "%.1f", "%.2f", "%.3f"};  // the protocol file's 0..3 decimals
  return input::number_text(kFormats[std::clamp(decimals, 0, 3)], v);
}

std::string temp_set_command(double setpoint_c, int decimals) {
  if (!std::isfinite(setpoint_c)) throw std::invalid_argument("temp_set_command: non-finite setpoint");
  return "TEMP, S" + espec_decimal_text(setpoint_c, decimals);
}

std::string mode_set_command(std::string_view mode) { return "MODE, " + std::string(mode); }

}  // namespace ats::thermal
