// text_edit.hpp — a fixture's text with one piece replaced, for the bad-input
// tests that change one key of a shipped file (plan, protocol file) at a time.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace ats::test {

/// `text` with the first occurrence of `from` replaced by `to`. Throws
/// std::runtime_error when `from` is not in `text` (the fixture changed under the test).
inline std::string replace_once(std::string text, std::string_view from, std::string_view to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("the text has no '" + std::string(from) + "'");
  return text.replace(at, from.size(), to);
}

}  // namespace ats::test
