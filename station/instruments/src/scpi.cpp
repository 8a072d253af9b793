// scpi.cpp — SCPI text helpers (headers, channel lists, readings, error queue).
#include "ats/station/instruments/scpi.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ats::station::scpi {

using thermal::Result;
using thermal::fatal;
using thermal::retryable;

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const auto pos = s.find(sep, start);
    out.push_back(s.substr(start, pos == std::string_view::npos ? std::string_view::npos : pos - start));
    if (pos == std::string_view::npos) return out;
    start = pos + 1;
  }
}

struct Node {
  std::string short_form;  // upper-case letters of the mnemonic
  std::string long_form;   // whole mnemonic, upper-cased
  bool optional = false;
};

std::vector<Node> parse_pattern(std::string_view pattern) {
  std::vector<Node> nodes;
  std::string current;
  bool optional = false;
  auto flush = [&] {
    if (current.empty()) return;
    Node n;
    n.optional = optional;
    for (char c : current) {
      if (std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c))) n.short_form += c;
      n.long_form += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    nodes.push_back(n);
    current.clear();
  };
  for (char c : pattern) {
    if (c == '[') {
      flush();
      optional = true;
    } else if (c == ']') {
      flush();
      optional = false;
    } else if (c == ':') {
      flush();
    } else {
      current += c;
    }
  }
  flush();
  return nodes;
}

bool node_matches(const Node& n, const std::string& word) {
  return word == n.short_form || word == n.long_form;
}

bool match_from(const std::vector<Node>& nodes, std::size_t ni, const std::vector<std::string>& words,
                std::size_t wi) {
  if (ni == nodes.size()) return wi == words.size();
  if (nodes[ni].optional && match_from(nodes, ni + 1, words, wi)) return true;
  return wi < words.size() && node_matches(nodes[ni], words[wi]) && match_from(nodes, ni + 1, words, wi + 1);
}

}  // namespace

Command parse_command(std::string_view line) {
  line = trim(line);
  Command c;
  const auto blank = line.find_first_of(" \t");
  std::string_view head = line.substr(0, blank);
  if (blank != std::string_view::npos) c.args = std::string(trim(line.substr(blank + 1)));
  if (!head.empty() && head.back() == '?') {
    c.query = true;
    head.remove_suffix(1);
  }
  c.header = std::string(head);
  return c;
}

bool header_matches(std::string_view header, std::string_view pattern) {
  if (!header.empty() && header.front() == ':') header.remove_prefix(1);
  if (header.empty()) return false;
  std::vector<std::string> words;
  for (auto w : split(header, ':')) {
    if (w.empty()) return false;
    std::string up;
    for (char c : w) up += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    words.push_back(up);
  }
  return match_from(parse_pattern(pattern), 0, words, 0);
}

std::string format_channel_list(std::vector<int> channels) {
  std::sort(channels.begin(), channels.end());
  channels.erase(std::unique(channels.begin(), channels.end()), channels.end());
  std::string out = "(@";
  for (std::size_t i = 0; i < channels.size();) {
    std::size_t j = i;
    while (j + 1 < channels.size() && channels[j + 1] == channels[j] + 1) ++j;
    if (i > 0) out += ',';
    out += std::to_string(channels[i]);
    if (j > i) out += ':' + std::to_string(channels[j]);
    i = j + 1;
  }
  return out + ")";
}

Result<std::vector<int>> parse_channel_list(std::string_view text) {
  const auto t = trim(text);
  auto bad = [&](const std::string& why) {
    return fatal("channel list \"" + printable(text) + "\": " + why);
  };
  if (t.size() < 3 || t.substr(0, 2) != "(@" || t.back() != ')') return bad("expected the form (@101:108,110)");
  std::vector<int> out;
  const auto body = t.substr(2, t.size() - 3);
  if (trim(body).empty()) return out;
  for (auto item : split(body, ',')) {
    const auto parts = split(trim(item), ':');
    if (parts.size() > 2) return bad("range with more than one ':'");
    int ends[2] = {0, 0};
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const auto p = trim(parts[k]);
      if (p.empty() || !std::all_of(p.begin(), p.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }) ||
          p.size() > 6) {
        std::string quoted = "\"";  // built in steps: g++ 12 warns (-Wrestrict) on "\"" + std::string + ...
        quoted += printable(p);
        return bad(quoted + "\" is not a channel number");
      }
      ends[k] = std::stoi(std::string(p));
    }
    if (parts.size() == 1) ends[1] = ends[0];
    if (ends[1] < ends[0]) return bad("range " + std::to_string(ends[0]) + ":" + std::to_string(ends[1]) + " runs backwards");
    if (out.size() + static_cast<std::size_t>(ends[1] - ends[0] + 1) > kMaxChannels) {
      return bad("more than " + std::to_string(kMaxChannels) + " channels");
    }
    for (int c = ends[0]; c <= ends[1]; ++c) out.push_back(c);
  }
  return out;
}

std::pair<std::string, std::string> split_channel_list(std::string_view args) {
  const auto at = args.find("(@");
  if (at == std::string_view::npos) return {std::string(trim(args)), ""};
  auto head = trim(args.substr(0, at));
  if (!head.empty() && head.back() == ',') head.remove_suffix(1);
  return {std::string(trim(head)), std::string(trim(args.substr(at)))};
}

std::optional<double> parse_number(std::string_view text) {
  const auto t = trim(text);
  if (t.empty() || t.size() > 64) return std::nullopt;
  const std::string s(t);
  // strtod also accepts "inf", "nan" and hex floats; SCPI numbers are decimal only.
  if (!std::all_of(s.begin(), s.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E';
      })) {
    return std::nullopt;
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string format_reading(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.6E", value);
  return buf;
}

Result<std::vector<double>> parse_readings(std::string_view reply, std::size_t expected) {
  std::vector<double> out;
  const auto fields = split(reply, ',');
  if (trim(reply).empty() || fields.size() != expected) {
    return retryable("reading list has " + std::to_string(trim(reply).empty() ? 0 : fields.size()) +
                         " values, expected " + std::to_string(expected) + "; raw reply \"" +
                         printable(reply) + "\"");
  }
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto v = parse_number(fields[i]);
    if (!v) {
      return retryable("reading " + std::to_string(i + 1) + " \"" + printable(fields[i]) +
                           "\" is not a number; raw reply \"" + printable(reply) + "\"");
    }
    out.push_back(*v);
  }
  return out;
}

std::optional<QueueError> parse_queue_error(std::string_view reply) {
  const auto t = trim(reply);
  const auto comma = t.find(',');
  if (comma == std::string_view::npos) return std::nullopt;
  const auto code = parse_number(t.substr(0, comma));
  // The range check comes first: casting a double outside int's range is undefined.
  if (!code || *code != std::floor(*code) || *code < kMinQueueErrorCode || *code > kMaxQueueErrorCode) {
    return std::nullopt;
  }
  auto text = trim(t.substr(comma + 1));
  if (text.size() < 2 || text.front() != '"' || text.back() != '"') return std::nullopt;
  return QueueError{static_cast<int>(*code), std::string(text.substr(1, text.size() - 2))};
}

std::string format_queue_error(const QueueError& e) {
  std::string out = e.code >= 0 ? "+" : "";
  out += std::to_string(e.code);
  out += ",\"";
  out += e.text;
  out += '"';
  return out;
}

std::string printable(std::string_view raw) {
  std::string out;
  for (unsigned char c : raw) {
    if (c == '\r') out += "\\r";
    else if (c == '\n') out += "\\n";
    else if (c == '"') out += "\\\"";
    else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else out += static_cast<char>(c);
  }
  return out;
}

std::unexpected<thermal::Error> unexpected_reply(std::string_view role, const std::string& endpoint,
                                                 std::string_view query, std::string_view reply,
                                                 std::string_view what) {
  return retryable(std::string(role) + " " + endpoint + ": " + std::string(query) + " reply \"" + printable(reply) +
                   "\" " + std::string(what));
}

thermal::Status check_identity(std::string_view role, const std::string& endpoint, std::string_view reply) {
  if (std::count(reply.begin(), reply.end(), ',') == 3) return {};
  return fatal(std::string(role) + " " + endpoint + ": *IDN? reply \"" + printable(reply) +
               "\" is not \"maker,model,serial,firmware\"");
}

}  // namespace ats::station::scpi
