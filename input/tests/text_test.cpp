// text_test.cpp — UTF-8 validity, control characters and their positions (text.hpp).
#include "ats/input/text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace text_test {

using ats::input::find_text_issues;
using ats::input::first_text_issue;
using ats::input::kOneLine;
using ats::input::one_line_problem;
using ats::input::printable;
using ats::input::toml_basic_string;

TEST(TextCheck, CleanUtf8WithTabsAndBothLineEndsPasses) {
  EXPECT_FALSE(first_text_issue("device,time_s\r\nSN1\t,0\n"));
  EXPECT_FALSE(first_text_issue("operator = \"Jürgen Müller\"  # °C, µg, −40 … 😀\n"));
  EXPECT_FALSE(first_text_issue("\xEF\xBB\xBFwith a byte-order mark"));
  EXPECT_FALSE(first_text_issue(""));
}

TEST(TextCheck, EveryMalformedUtf8FormIsRefusedAtItsByte) {
  // GIVEN one malformed sequence after "ab" on line 2, WHEN checked, THEN the issue
  // points at line 2, column 3, byte 5 — whatever the kind of malformation.
  for (const std::string bad : {"\xFF", "\xC0\xAF", "\xE0\x80\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80",
                                "\x80", "\xC3", "\xE2\x82", "\xF0\x9F\x98"}) {
    const auto issue = first_text_issue("x\nab" + bad + "cd");
    ASSERT_TRUE(issue) << printable(bad);
    EXPECT_EQ(issue->line, 2u) << printable(bad);
    EXPECT_EQ(issue->column, 3u) << printable(bad);
    EXPECT_EQ(issue->byte_offset, 4u) << printable(bad);
    EXPECT_NE(issue->message.find("invalid UTF-8"), std::string::npos) << issue->message;
  }
}

TEST(TextCheck, ControlCharactersAreNamedWithTheirCodePoint) {
  const std::string nul("A\0B", 3);
  auto issue = first_text_issue(nul);
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->column, 2u);
  EXPECT_EQ(issue->message, "control character U+0000 (NUL)");
  issue = first_text_issue("a\x7F");
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->message, "control character U+007F (DEL)");
  issue = first_text_issue("a\xC2\x85z");  // U+0085 NEL, a C1 control
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->message, "control character U+0085 (a C1 control)");
  issue = first_text_issue("a\rb");  // a CR that is not part of CRLF
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->message, "control character U+000D (CR) not followed by LF");
}

TEST(TextCheck, ColumnsCountCharactersNotBytes) {
  // "µ°" is 4 bytes and 2 characters: the NUL after them is character 3.
  const std::string text = std::string("\xC2\xB5\xC2\xB0") + std::string(1, '\0');
  const auto issue = first_text_issue(text);
  ASSERT_TRUE(issue);
  EXPECT_EQ(issue->column, 3u);
  EXPECT_EQ(issue->byte_offset, 4u);
}

TEST(TextCheck, IssuesAreCollectedUpToTheCap) {
  const std::string text("\x01\n\x02\n\x03\n\x04", 7);
  EXPECT_EQ(find_text_issues(text, {}, 3).size(), 3u);
  EXPECT_EQ(find_text_issues(text, {}, 10).size(), 4u);
  EXPECT_EQ(find_text_issues(text, {}, 10).back().line, 4u);
  EXPECT_EQ(ats::input::count_text_issues(text), 4u);
  EXPECT_EQ(ats::input::count_text_issues(text, kOneLine), 7u) << "the three LFs count for one-line values";
}

TEST(OneLine, SerialsWithTabNewlineNulOrBadBytesAreRefused) {
  EXPECT_FALSE(one_line_problem("QA-0001"));
  EXPECT_FALSE(one_line_problem("Ärger 1"));
  EXPECT_EQ(one_line_problem(std::string("A\0B", 3)).value(), "character 2 is the control character U+0000 (NUL)");
  EXPECT_EQ(one_line_problem("A\tB").value(), "character 2 is the control character U+0009 (TAB)");
  EXPECT_EQ(one_line_problem("AB\n").value(), "character 3 is the control character U+000A (LF)");
  EXPECT_EQ(one_line_problem("A\xFF").value(), "character 2 is not UTF-8 (byte 0xFF)");
  EXPECT_TRUE(first_text_issue("\xEF\xBB\xBFx", kOneLine)) << "no byte-order mark inside a value";
}

TEST(Printable, ControlAndInvalidBytesAreEscapedAndCleanTextIsKept) {
  EXPECT_EQ(printable("saw 'tru\n'"), "saw 'tru\\n'");
  EXPECT_EQ(printable(std::string("A\0B\xFF", 4)), "A\\x00B\\xff");
  EXPECT_EQ(printable("−40 °C\t✓"), "−40 °C\\t✓");
  EXPECT_EQ(printable("\t\xEF\xBB\xBF"), "\\t\\uFEFF") << "a byte-order mark is invisible: shown, not kept";
  const std::string once = printable("a\r\n\x01");
  EXPECT_EQ(printable(once), once) << "escaping twice changes nothing more";
  EXPECT_FALSE(first_text_issue(printable("x\xC0\x0B\x7F"), kOneLine)) << "the result is always one clean line";
}

TEST(TomlBasicString, QuotesBackslashesAndControlCharactersAreEscapedAndTheRestKept) {
  // Known answers written from TOML 1.0 "Basic strings": the escapes \" \\ \t \n \r, else \uXXXX.
  EXPECT_EQ(toml_basic_string("SN-1001"), "\"SN-1001\"");
  EXPECT_EQ(toml_basic_string(""), "\"\"");
  EXPECT_EQ(toml_basic_string("say \"hi\" C:\\dir"), "\"say \\\"hi\\\" C:\\\\dir\"");
  EXPECT_EQ(toml_basic_string("a\tb\nc\rd"), "\"a\\tb\\nc\\rd\"");
  EXPECT_EQ(toml_basic_string(std::string("\0\x01\x1F\x7F", 4)), "\"\\u0000\\u0001\\u001F\\u007F\"")
      << "other control characters as \\uXXXX, upper-case hex";
  EXPECT_EQ(toml_basic_string("−40 °C"), "\"−40 °C\"") << "UTF-8 is kept as it is";
}

}  // namespace text_test
