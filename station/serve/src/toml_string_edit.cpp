#include "toml_string_edit.hpp"

#include <toml++/toml.h>

#include <algorithm>

namespace ats::station::serve {

namespace {

/// Byte offset of the first byte of 1-based `line`, npos past the end.
std::size_t line_start(std::string_view text, std::size_t line) {
  std::size_t pos = 0;
  for (std::size_t l = 1; l < line; ++l) {
    pos = text.find('\n', pos);
    if (pos == std::string_view::npos) return pos;
    ++pos;
  }
  return pos;
}

/// Offset after advancing `n` UTF-8 code points from `pos` (not past a newline).
std::size_t advance_code_points(std::string_view text, std::size_t pos, std::size_t n) {
  while (n > 0 && pos < text.size() && text[pos] != '\n') {
    ++pos;
    while (pos < text.size() && (static_cast<unsigned char>(text[pos]) & 0xC0) == 0x80) ++pos;
    --n;
  }
  return pos;
}

/// End (exclusive) of the one-line string token starting at `pos`, nullopt if none.
std::optional<std::size_t> token_end(std::string_view text, std::size_t pos) {
  if (pos >= text.size()) return std::nullopt;
  const char q = text[pos];
  if (q != '"' && q != '\'') return std::nullopt;
  if (text.substr(pos, 3) == std::string(3, q)) return std::nullopt;  // multi-line string
  for (std::size_t i = pos + 1; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') return std::nullopt;
    if (q == '"' && c == '\\') {
      ++i;
      continue;
    }
    if (c == q) return i + 1;
  }
  return std::nullopt;
}

/// The value of the string token `token`, as toml++ reads it.
std::optional<std::string> token_value(std::string_view token) {
  try {
    const toml::table t = toml::parse("v = " + std::string(token));
    if (auto v = t["v"].value<std::string>()) return *v;
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

}  // namespace

std::optional<TextSpan> locate_string_value(std::string_view text, std::size_t line, std::size_t column,
                                            std::string_view expected) {
  const std::size_t start = line_start(text, line);
  if (start == std::string_view::npos || column == 0) return std::nullopt;
  for (const std::size_t pos : {start + column - 1, advance_code_points(text, start, column - 1)}) {
    const auto end = token_end(text, pos);
    if (!end) continue;
    const auto value = token_value(text.substr(pos, *end - pos));
    if (value && *value == expected) return TextSpan{pos, *end};
  }
  return std::nullopt;
}

std::string apply_edits(std::string text, std::vector<TextEdit> edits) {
  std::sort(edits.begin(), edits.end(), [](const TextEdit& a, const TextEdit& b) { return a.span.begin > b.span.begin; });
  for (const auto& e : edits) text.replace(e.span.begin, e.span.end - e.span.begin, e.replacement);
  return text;
}

}  // namespace ats::station::serve
