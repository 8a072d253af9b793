// The start page's form applied to a plan template: values written in place (comments
// and line numbers kept), each field checked with a message naming it, plan errors
// reported against the template's file:line.
#include "ats/station/serve/start_form.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace ats::station::serve {
namespace start_form_test {

using test::fixture;
using test::read_file;

const std::filesystem::path kDemo = fixture("fixtures/plans/demo.toml");

StartForm demo_form() { return {{"SN-A1", "SN-A2", "SN-A3", "SN-A4"}, "Ada Operator", "LOT-77"}; }

std::size_t lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

/// 1-based line `n` of `text`, without its newline.
std::string line_of(const std::string& text, int n) {
  std::size_t b = 0;
  for (int i = 1; i < n; ++i) b = text.find('\n', b) + 1;
  return text.substr(b, text.find('\n', b) - b);
}

bool has_field(const PreparedPlan& p, const std::string& field) {
  return std::any_of(p.field_errors.begin(), p.field_errors.end(), [&](const auto& e) { return e.field == field; });
}

TEST(StartForm, WritesSerialsOperatorAndLotInPlaceKeepingCommentsAndLines) {
  // GIVEN the demo plan (4 slots, comments on the value lines) and a filled form
  const std::string text = read_file(kDemo);
  // WHEN it is applied
  const PreparedPlan p = apply_start_form(text, kDemo, demo_form());
  // THEN the plan validates with the typed values, every other line is unchanged
  ASSERT_TRUE(p.ok()) << (p.plan_errors.empty() ? "" : format_plan_error(p.plan_errors[0]));
  ASSERT_EQ(p.plan->devices.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(p.plan->devices[i].serial, demo_form().serials[i]);
    EXPECT_EQ(p.plan->devices[i].lot, "LOT-77");
  }
  EXPECT_EQ(p.plan->operator_name, "Ada Operator");
  EXPECT_EQ(lines(p.text), lines(text));
  // demo.toml line 40: serial = "QA-0001"             # unique serial number
  EXPECT_EQ(line_of(p.text, 40), "serial = \"SN-A1\"" + line_of(text, 40).substr(18));
  EXPECT_EQ(line_of(p.text, 7), "operator = \"Ada Operator\"" + line_of(text, 7).substr(26));
  EXPECT_EQ(p.text.find("QA-0001"), std::string::npos);
}

TEST(StartForm, TrimsWhatABarcodeScannerAddsAroundASerial) {
  StartForm f = demo_form();
  f.serials[0] = "  SN-A1\r\n";
  f.serials[1] = "\tSN-A2 ";
  const PreparedPlan p = apply_start_form(read_file(kDemo), kDemo, f);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.plan->devices[0].serial, "SN-A1");
  EXPECT_EQ(p.plan->devices[1].serial, "SN-A2");
}

TEST(StartForm, NamesEachBadFieldAndAppliesNothing) {
  StartForm f = demo_form();
  f.serials[1] = "";                       // slot 2: empty
  f.serials[2] = std::string("SN\x01X");   // slot 3: control character
  f.serials[3] = std::string("SN-\xC3");   // slot 4: truncated UTF-8
  f.lot = std::string(kMaxFieldBytes + 1, 'L');
  f.operator_name = " ";
  const PreparedPlan p = apply_start_form(read_file(kDemo), kDemo, f);
  EXPECT_FALSE(p.ok());
  EXPECT_TRUE(p.text.empty());
  for (const char* field : {"serial[2]", "serial[3]", "serial[4]", "lot", "operator"}) EXPECT_TRUE(has_field(p, field)) << field;
  EXPECT_FALSE(has_field(p, "serial[1]"));
  const auto slot2 = std::find_if(p.field_errors.begin(), p.field_errors.end(), [](const auto& e) { return e.field == "serial[2]"; });
  EXPECT_EQ(slot2->message, "serial of slot 2: empty (type or scan it)");
}

TEST(StartForm, ADuplicateSerialIsAPlanErrorAtTheTemplatesLineAndOnTheSlot) {
  StartForm f = demo_form();
  f.serials[2] = "SN-A1";
  const PreparedPlan p = apply_start_form(read_file(kDemo), kDemo, f);
  EXPECT_FALSE(p.ok());
  ASSERT_FALSE(p.plan_errors.empty());
  EXPECT_EQ(p.plan_errors[0].file, kDemo.string());
  EXPECT_EQ(p.plan_errors[0].key, "devices[2].serial");
  // demo.toml: the third [[devices]] has its serial on line 57
  EXPECT_EQ(p.plan_errors[0].line, 57) << format_plan_error(p.plan_errors[0]);
  EXPECT_TRUE(has_field(p, "serial[3]"));
}

TEST(StartForm, QuotesAndBackslashesInAValueAreEscapedAndReadBackUnchanged) {
  StartForm f = demo_form();
  f.serials[0] = R"(SN"7\b)";
  f.operator_name = "Zoë O'Neil";
  const PreparedPlan p = apply_start_form(read_file(kDemo), kDemo, f);
  ASSERT_TRUE(p.ok()) << (p.plan_errors.empty() ? "" : format_plan_error(p.plan_errors[0]));
  EXPECT_EQ(p.plan->devices[0].serial, R"(SN"7\b)");
  EXPECT_EQ(p.plan->operator_name, "Zoë O'Neil");
}

TEST(StartForm, ARelativeRegisterMapPathBecomesAbsoluteSoThePlanRunsFromAnotherFolder) {
  // GIVEN a template in its own folder naming its register map by a relative path
  test::TempDir dir("ats-start-form");
  std::filesystem::create_directories(dir.path() / "maps");
  std::filesystem::copy_file(fixture("thermal/register-maps/watlow-f4t.toml"), dir.path() / "maps" / "f4t.toml");
  std::string text = read_file(fixture("fixtures/plans/minimal.toml"));
  test::replace_all(text, "register_map = \"watlow-f4t\"", "register_map = \"maps/f4t.toml\"");
  const auto path = dir.path() / "plan.toml";
  test::write_file(path, text);
  // WHEN the form is applied and the text is read from somewhere else
  const PreparedPlan p = apply_start_form(text, path, {{"A", "B"}, "op", "lot"});
  ASSERT_TRUE(p.ok()) << (p.plan_errors.empty() ? "" : format_plan_error(p.plan_errors[0]));
  const PlanLoadResult elsewhere = load_plan_text(p.text, "/nonexistent/folder/plan.toml");
  // THEN the map is still found
  ASSERT_TRUE(elsewhere.ok()) << format_plan_error(elsewhere.errors[0]);
  EXPECT_EQ(elsewhere.plan->chamber.register_map, std::filesystem::absolute(dir.path() / "maps" / "f4t.toml"));
}

TEST(StartForm, ATemplateThatDoesNotValidateGivesItsOwnErrors) {
  const auto broken = fixture("fixtures/plans/broken/duplicate_channel.toml");
  const PreparedPlan p = apply_start_form(read_file(broken), broken, {{"A", "B"}, "op", "lot"});
  EXPECT_FALSE(p.ok());
  ASSERT_FALSE(p.plan_errors.empty());
  EXPECT_EQ(p.plan_errors[0].file, broken.string());
  EXPECT_GT(p.plan_errors[0].line, 0);
}

TEST(StartForm, TheFormMustGiveOneSerialPerSlot) {
  const PreparedPlan p = apply_start_form(read_file(kDemo), kDemo, {{"A", "B"}, "op", "lot"});
  EXPECT_FALSE(p.ok());
  EXPECT_TRUE(has_field(p, "serial"));
}

}  // namespace start_form_test
}  // namespace ats::station::serve
