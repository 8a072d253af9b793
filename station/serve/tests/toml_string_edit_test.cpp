// Replacing one TOML string where it stands: found from toml++'s position whatever
// its column counts, checked against the value, written back escaped.
#include "../src/toml_string_edit.hpp"

#include "ats/input/text.hpp"

#include <gtest/gtest.h>
#include <toml++/toml.h>

namespace ats::station::serve {
namespace toml_string_edit_test {

/// Where toml++ says the value of `key` (a top-level key) begins.
std::pair<std::size_t, std::size_t> position_of(const std::string& text, const char* key) {
  const toml::table t = toml::parse(text);
  const auto& pos = t[key].node()->source().begin;
  return {pos.line, pos.column};
}

TEST(TomlStringEdit, FindsABasicStringAfterNonAsciiTextOnItsLine) {
  // "Δ" is two bytes: byte and code-point columns of the value differ by one.
  const std::string text = "a = 1\nname = \"x\"\n\"Δt\" = \"old value\"  # comment\n";
  const auto [line, column] = position_of(text, "Δt");
  const auto span = locate_string_value(text, line, column, "old value");
  ASSERT_TRUE(span.has_value());
  EXPECT_EQ(text.substr(span->begin, span->end - span->begin), "\"old value\"");
}

TEST(TomlStringEdit, FindsALiteralStringAndOneWithEscapes) {
  const std::string text = "p = 'C:\\dir'\nq = \"say \\\"hi\\\"\"\n";
  auto [l1, c1] = position_of(text, "p");
  auto s1 = locate_string_value(text, l1, c1, "C:\\dir");
  ASSERT_TRUE(s1.has_value());
  EXPECT_EQ(text.substr(s1->begin, s1->end - s1->begin), "'C:\\dir'");
  auto [l2, c2] = position_of(text, "q");
  auto s2 = locate_string_value(text, l2, c2, "say \"hi\"");
  ASSERT_TRUE(s2.has_value());
  EXPECT_EQ(text.substr(s2->begin, s2->end - s2->begin), "\"say \\\"hi\\\"\"");
}

TEST(TomlStringEdit, RefusesAMultiLineStringAndAValueThatDoesNotMatch) {
  const std::string text = "m = \"\"\"one\ntwo\"\"\"\ns = \"abc\"\n";
  auto [lm, cm] = position_of(text, "m");
  EXPECT_FALSE(locate_string_value(text, lm, cm, "one\ntwo").has_value());
  auto [ls, cs] = position_of(text, "s");
  EXPECT_FALSE(locate_string_value(text, ls, cs, "abd").has_value());
}

TEST(TomlStringEdit, AnEscapedValueReadsBackAsItWas) {
  const std::string value = std::string("q\"b\\s\tc\x01z") + "é";
  const std::string text = "v = " + input::toml_basic_string(value) + "\n";
  const toml::table t = toml::parse(text);
  EXPECT_EQ(t["v"].value<std::string>().value_or("?"), value);
}

TEST(TomlStringEdit, EditsApplyInAnyOrder) {
  const std::string text = "a = \"1\"\nb = \"2\"\n";
  const std::string out = apply_edits(text, {{{4, 7}, "\"one\""}, {{12, 15}, "\"two\""}});
  EXPECT_EQ(out, "a = \"one\"\nb = \"two\"\n");
}

}  // namespace toml_string_edit_test
}  // namespace ats::station::serve
