// text.cpp — UTF-8 and control-character checks (rules in text.hpp).
#include "ats/input/text.hpp"

#include <array>
#include <cstdint>
#include <cstdio>

namespace ats::input {
namespace {

constexpr std::array<const char*, 32> kC0Names{
    "NUL", "SOH", "STX", "ETX", "EOT", "ENQ", "ACK", "BEL", "BS",  "TAB", "LF",  "VT",  "FF", "CR",  "SO", "SI",
    "DLE", "DC1", "DC2", "DC3", "DC4", "NAK", "SYN", "ETB", "CAN", "EM",  "SUB", "ESC", "FS", "GS",  "RS", "US"};

std::string hex_byte(unsigned char b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", b);
  return buf;
}

std::string code_point_text(std::uint32_t cp) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(cp));
  return buf;
}

/// One decoded character: its code point, or (length 1, valid false) one bad byte.
struct Decoded {
  std::uint32_t cp = 0;
  std::size_t length = 1;
  bool valid = false;
};

/// RFC 3629 decoding of the sequence at text[i] (Table 3-7 of the Unicode standard:
/// the second byte's range depends on the first, which rules out overlongs,
/// surrogates and code points above U+10FFFF).
Decoded decode_at(std::string_view text, std::size_t i) {
  const auto b0 = static_cast<unsigned char>(text[i]);
  if (b0 < 0x80) return {b0, 1, true};
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;
  std::uint32_t cp = 0;
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2;
    cp = b0 & 0x1Fu;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3;
    cp = b0 & 0x0Fu;
    if (b0 == 0xE0) lo = 0xA0;  // no overlong 3-byte form
    if (b0 == 0xED) hi = 0x9F;  // no surrogates
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4;
    cp = b0 & 0x07u;
    if (b0 == 0xF0) lo = 0x90;  // no overlong 4-byte form
    if (b0 == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
  } else {
    return {};  // continuation byte, C0/C1 overlong lead, F5..FF
  }
  if (i + n > text.size()) return {};
  for (std::size_t k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(text[i + k]);
    if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return {};
    cp = (cp << 6) | (b & 0x3Fu);
  }
  return {cp, n, true};
}

bool is_control(std::uint32_t cp) { return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F); }

std::string control_text(std::uint32_t cp) {
  std::string name = cp < 0x20 ? kC0Names[cp] : cp == 0x7F ? "DEL" : "a C1 control";
  return "control character " + code_point_text(cp) + " (" + name + ")";
}

/// Walks `text` and calls on_issue(line, column, byte_offset, message) for each place that
/// breaks `rules` until it returns false. The message is built only when `with_message`.
template <class OnIssue>
void scan_text(std::string_view text, const TextRules& rules, bool with_message, OnIssue&& on_issue) {
  std::size_t line = 1, column = 1, i = 0;
  if (rules.allow_bom && text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;
  while (i < text.size()) {
    const Decoded d = decode_at(text, i);
    bool bad = false;
    std::string problem;
    if (!d.valid) {
      bad = true;
      if (with_message) problem = "invalid UTF-8 (byte " + hex_byte(static_cast<unsigned char>(text[i])) + ")";
    } else if (d.cp == '\n' && rules.allow_line_ends) {
      ++line;
      column = 1;
      i += 1;
      continue;
    } else if (d.cp == '\r' && rules.allow_line_ends && i + 1 < text.size() && text[i + 1] == '\n') {
      // CR of a CRLF line end: the LF ends the line.
    } else if (d.cp == '\t' && rules.allow_tab) {
      // allowed
    } else if (d.cp == 0xFEFF && !rules.allow_bom) {
      bad = true;
      if (with_message) problem = "invisible character U+FEFF (a byte-order mark)";
    } else if (is_control(d.cp)) {
      bad = true;
      if (with_message) problem = control_text(d.cp) + (d.cp == '\r' ? " not followed by LF" : "");
    }
    if (bad && !on_issue(line, column, i, std::move(problem))) return;
    i += d.length;
    ++column;
  }
}

}  // namespace

std::vector<TextIssue> find_text_issues(std::string_view text, const TextRules& rules, std::size_t max_issues) {
  std::vector<TextIssue> out;
  if (max_issues == 0) return out;
  scan_text(text, rules, true, [&](std::size_t line, std::size_t column, std::size_t at, std::string message) {
    out.push_back({line, column, at, std::move(message)});
    return out.size() < max_issues;
  });
  return out;
}

std::size_t count_text_issues(std::string_view text, const TextRules& rules) {
  std::size_t n = 0;
  scan_text(text, rules, false, [&](std::size_t, std::size_t, std::size_t, std::string) {
    ++n;
    return true;
  });
  return n;
}

std::optional<TextIssue> first_text_issue(std::string_view text, const TextRules& rules) {
  auto issues = find_text_issues(text, rules, 1);
  if (issues.empty()) return std::nullopt;
  return std::move(issues.front());
}

std::optional<std::string> one_line_problem(std::string_view value) {
  const auto issue = first_text_issue(value, kOneLine);
  if (!issue) return std::nullopt;
  return "character " + std::to_string(issue->column) + " is " +
         (issue->message.starts_with("invalid") ? "not UTF-8 (byte " +
                                                      hex_byte(static_cast<unsigned char>(value[issue->byte_offset])) + ")"
                                                : "the " + issue->message);
}

std::string printable(std::string_view raw) {
  std::string out;
  out.reserve(raw.size());
  std::size_t i = 0;
  while (i < raw.size()) {
    const Decoded d = decode_at(raw, i);
    if (d.valid && d.cp == 0xFEFF) {
      out += "\\uFEFF";  // invisible: a one-line message must show it
    } else if (d.valid && !is_control(d.cp)) {
      out.append(raw.substr(i, d.length));
    } else if (d.valid && d.cp == '\n') {
      out += "\\n";
    } else if (d.valid && d.cp == '\r') {
      out += "\\r";
    } else if (d.valid && d.cp == '\t') {
      out += "\\t";
    } else {
      for (std::size_t k = 0; k < d.length; ++k) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(raw[i + k]));
        out += buf;
      }
    }
    i += d.length;
  }
  return out;
}

std::string toml_basic_string(std::string_view value) {
  std::string out = "\"";
  for (const char ch : value) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

}  // namespace ats::input
