// text.hpp — is this text what a person can have typed? UTF-8 and control characters.
//
// Every text ATS reads from outside (CSV files, plans, register maps, rig and spec
// files, names given on the command line) must be well-formed UTF-8 (RFC 3629: no
// overlong forms, no surrogates U+D800..U+DFFF, nothing above U+10FFFF, no cut
// sequence) and must not hold control characters: C0 U+0000..U+001F, DEL U+007F,
// C1 U+0080..U+009F. Files may hold TAB and line ends (LF, or CR directly before
// LF); one-line values (a serial number, a lot, an operator) may hold none of them.
//
// Positions are 1-based: line = count of LF before the byte + 1, column = characters
// (code points, each invalid byte counted as one) from the start of the line + 1.
// Nothing here throws, allocates per byte, or reads outside the view it is given.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::input {

/// One place where a text breaks the rules.
struct TextIssue {
  std::size_t line = 1;         ///< 1-based line
  std::size_t column = 1;       ///< 1-based character in that line
  std::size_t byte_offset = 0;  ///< 0-based offset of the offending byte in the text
  std::string message;          ///< "invalid UTF-8 (byte 0xFF)", "control character U+0000 (NUL)", ...
};

/// What a file may hold besides printable characters.
struct TextRules {
  bool allow_tab = true;         ///< U+0009
  bool allow_line_ends = true;   ///< LF, and CR directly before LF
  bool allow_bom = true;         ///< a byte-order mark (EF BB BF) as the very first bytes; false: U+FEFF anywhere is refused
};

/// Rules for a one-line value: no TAB, no line end, no (invisible) U+FEFF.
inline constexpr TextRules kOneLine{false, false, false};

/// The first `max_issues` places (in text order) where `text` breaks `rules`;
/// empty when the text is clean. A cut multi-byte sequence is one issue.
std::vector<TextIssue> find_text_issues(std::string_view text, const TextRules& rules = {},
                                        std::size_t max_issues = 1);

/// How many places break `rules` (what find_text_issues would return without a cap),
/// without building a message for each.
std::size_t count_text_issues(std::string_view text, const TextRules& rules = {});

/// The first issue, or nullopt when the text is clean.
std::optional<TextIssue> first_text_issue(std::string_view text, const TextRules& rules = {});

/// For a one-line value (kOneLine rules): nullopt when clean, else one sentence such as
/// "character 2 is the control character U+0000 (NUL)" or "byte 3 (0xFF) is not UTF-8".
std::optional<std::string> one_line_problem(std::string_view value);

/// `raw` made safe to print inside a one-line message: valid UTF-8 kept, LF/CR/TAB as
/// \n \r \t, the invisible U+FEFF as \uFEFF, other control characters and invalid bytes
/// as \xNN; the result passes the kOneLine rules. Clean one-line text is unchanged
/// (so applying it twice changes nothing more than once).
std::string printable(std::string_view raw);

/// `value` as a TOML basic string (TOML 1.0, "Basic strings"): in double quotes, with
/// " and \ as \" and \\, TAB/LF/CR as \t \n \r and every other control character
/// (U+0000..U+001F, U+007F) as \uXXXX (upper-case hex); all other bytes, UTF-8 included,
/// unchanged. Read back by a TOML parser it is `value` again.
std::string toml_basic_string(std::string_view value);

}  // namespace ats::input
