// toml_string_edit.hpp — replace one string value of a TOML text where it stands.
//
// toml++ tells where a value begins (line, column). Its column counts code points on
// some inputs and bytes on others (see toml++ source_region.h), so both readings are
// tried: the one where a one-line string token ("…" or '…') starts, and whose
// token, read back by toml++, equals the value the document holds, is the place.
// Multi-line strings ("""…""", '''…''') are not edited (nullopt).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station::serve {

/// Bytes [begin, end) of a string token, quotes included.
struct TextSpan {
  std::size_t begin = 0;
  std::size_t end = 0;
};

/// The token of the string `expected` whose value begins at (line, column), 1-based.
std::optional<TextSpan> locate_string_value(std::string_view text, std::size_t line, std::size_t column,
                                            std::string_view expected);

struct TextEdit {
  TextSpan span;
  std::string replacement;
};

/// `text` with every edit applied (spans must not overlap; any order).
std::string apply_edits(std::string text, std::vector<TextEdit> edits);

}  // namespace ats::station::serve
