// plan_bad_input_test.cpp — plans that are not text, not files, or not what the instruments
// accept are refused at validation with a file:line:col (issues #14 and #17).
//
// Each case edits fixtures/plans/minimal.toml in memory; the line an error must point at
// is found in the edited text, so the tests say what they mean rather than a number.
#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/plan/plan.hpp"

#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/test/text_edit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace plan_bad_input_test {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace ats::station;

std::string minimal() { return ats::test::read_file(ats::test::fixture("fixtures/plans/minimal.toml")); }

/// minimal.toml (or `text`) with `from` replaced by `to` (which must be there).
std::string edited(const std::string& from, const std::string& to, std::string text = minimal()) {
  return ats::test::replace_once(std::move(text), from, to);
}

/// 1-based line of the first line of `text` that starts with `start`.
int line_of(const std::string& text, const std::string& start) {
  int line = 1;
  for (std::size_t i = 0; i < text.size(); i = text.find('\n', i) + 1, ++line) {
    if (text.compare(i, start.size(), start) == 0) return line;
    if (text.find('\n', i) == std::string::npos) break;
  }
  throw std::runtime_error("no line starts with '" + start + "'");
}

PlanLoadResult load(const std::string& text) {
  return load_plan_text(text, "p.toml", PlanLoadOptions{ats::test::fixture("thermal/register-maps")});
}

std::string all_errors(const PlanLoadResult& r) {
  std::string out;
  for (const auto& e : r.errors) out += format_plan_error(e) + "\n";
  return out;
}

/// An error as printed on the line of `text` that starts with `line_start`:
/// "p.toml:LINE" followed by `rest` (":COL: key: message").
std::string printed_at(const std::string& text, const std::string& line_start, const std::string& rest) {
  return "p.toml:" + std::to_string(line_of(text, line_start)) + rest;
}

/// The one error of `text`, as printed ("p.toml:LINE:COL: key: message"); a note when there are not exactly one.
std::string only_error(const std::string& text) {
  const auto r = load(text);
  if (r.errors.size() != 1) return std::to_string(r.errors.size()) + " errors instead of one:\n" + all_errors(r);
  return format_plan_error(r.errors[0]);
}

/// `text` fails with exactly one error: at `key`, on the line starting with `line_start`, saying `fragment`.
void expect_one_error(const std::string& text, const std::string& key, const std::string& line_start,
                      const std::string& fragment) {
  const auto r = load(text);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_EQ(r.errors[0].key, key);
  EXPECT_EQ(r.errors[0].line, line_of(text, line_start));
  EXPECT_THAT(r.errors[0].message, HasSubstr(fragment));
}

TEST(PlanBadInput, ATomlErrorQuotingANewlineIsOneLine) {
  // Measured before: "expected 'true', saw 'tru<newline>'" printed as two lines.
  const auto r = load(edited("interval_s = 10", "interval_s = tru"));
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].message.find('\n'), std::string::npos);
  EXPECT_THAT(r.errors[0].message, HasSubstr("TOML syntax error: Error while parsing boolean: expected 'true', saw 'tru\\n'"));
}

TEST(PlanBadInput, AnAbsentSectionsDefaultIsReportedAtTheTableThatMakesItWrong) {
  // Measured before: "p.toml: safe_state.safe_temp_c: ..." with no line.
  std::string text = edited("[profile]\n", "[profile]\nstart_temp_c = 30\n");
  text = edited("target_c = 20\n", "target_c = 30\n", text);
  text = edited("min_air_temp_c = -45", "min_air_temp_c = 25", text);
  text = edited("min_dut_temp_c = -42", "min_dut_temp_c = 25", text);
  const auto r = load(text);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_EQ(format_plan_error(r.errors[0]),
            printed_at(text, "[limits]",
                       ":1: safe_state.safe_temp_c: expected a temperature inside the air and DUT limits [25, 72] °C "
                       "(limits), got 20 (the default: [safe_state] does not set safe_temp_c)"));
}

TEST(PlanBadInput, TheFitReferenceDefaultOutsideTheLimitsHasALine) {
  std::string text = edited("max_dut_temp_c = 72", "max_dut_temp_c = 24");
  text = edited("target_c = 40", "target_c = 22", text);
  text = edited("max_air_temp_c = 75", "max_air_temp_c = 30", text);
  expect_one_error(text, "fit.t_ref_c", "[limits]", "got 25 (the default: [fit] does not set t_ref_c)");
}

TEST(PlanBadInput, TheCascadeDefaultWithoutATemperatureChannelHasALine) {
  expect_one_error(edited("\n[control]\nmode = \"air_following\"\n", "\n"), "control.mode", "[scanner]",
                   "(the default: [control] does not set mode)");
}

TEST(PlanBadInput, EveryBrokenFixtureErrorHasALine) {
  for (const auto& f : fs::directory_iterator(ats::test::fixture("fixtures/plans/broken"))) {
    const auto r = load_plan(f.path(), PlanLoadOptions{ats::test::fixture("thermal/register-maps")});
    ASSERT_FALSE(r.ok()) << f.path();
    for (const auto& e : r.errors) EXPECT_GE(e.line, 1) << format_plan_error(e);
  }
}

TEST(PlanBadInput, AnIntegrationTimeTheScannerDoesNotHaveIsRefusedAtItsLine) {
  // Measured before (issue #17): demo-16.toml with nplc 5 validated, then the scanner refused it at connect.
  const std::string text = edited("device = \"/tmp/ats-rig/scanner\"", "device = \"/tmp/ats-rig/scanner\"\nnplc = 5");
  EXPECT_EQ(only_error(text),
            printed_at(text, "nplc",
                       ":8: scanner.nplc: expected one of the scanner's integration times 0.02, 0.2, 1, 2, 10, 20, "
                       "100 or 200 power-line cycles, got 5"));
}

TEST(PlanBadInput, EverySettingThePlanAcceptsTheScannerDriverAccepts) {
  // The validator and the driver read one table (instrument_settings.hpp): for each allowed
  // integration time, the plan validates and the driver's own check of the scan passes.
  for (const double nplc : kScannerNplcChoices) {
    const auto r = load(edited("[sampling]\ninterval_s = 10", "[sampling]\ninterval_s = 3600",
                               edited("device = \"/tmp/ats-rig/scanner\"",
                                      "device = \"/tmp/ats-rig/scanner\"\nnplc = " + std::to_string(nplc))));
    ASSERT_TRUE(r.ok()) << nplc << ": " << all_errors(r);
    ScanConfig c;
    for (const auto& d : r.plan->devices) c.volts_channels.push_back(d.output_channel);
    c.nplc = r.plan->scanner.nplc;
    const auto s = validate(c);
    EXPECT_TRUE(s) << nplc << ": " << (s ? "" : s.error().message);
  }
}

TEST(PlanBadInput, AChannelTheScannerDoesNotHaveIsRefused) {
  expect_one_error(edited("output_channel = 102", "output_channel = 150"), "devices[1].output_channel",
                   "output_channel = 150",
                   "channel 150 does not exist on the scanner (expected 101…140, 201…240 or 301…340)");
}

TEST(PlanBadInput, ABaudRateTheSerialDriverCannotSetIsRefused) {
  const std::string scanner = "device = \"/tmp/ats-rig/scanner\"";
  expect_one_error(edited(scanner, scanner + "\nbaud = 12345"), "scanner.baud", "baud",
                   "expected one of the serial-line rates 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200 or "
                   "230400 baud, got 12345");
  EXPECT_TRUE(load(edited(scanner, scanner + "\nbaud = 230400")).ok());
}

TEST(PlanBadInput, AirLimitsTheSetpointRegisterCannotHoldAreRefused) {
  // Otherwise the first setpoint beyond ±32.767 °C fails at the chamber, mid-run.
  ats::test::TempDir dir("ats-plan-bad");
  std::string map = ats::test::read_file(ats::test::fixture("thermal/register-maps/watlow-f4.toml"));
  const std::string sp = "address = 300                 # Set Point 1 (static set point)\ntype = \"holding\"\n"
                         "encoding = \"int16\"\ndecimals = 1";
  map = edited(sp, edited("decimals = 1", "decimals = 3", sp), map);
  ats::test::write_file(dir / "milli.toml", map);
  const std::string text = edited("register_map = \"watlow-f4t\"", "register_map = \"" + (dir / "milli.toml").string() + "\"");
  const auto r = load(text);
  ASSERT_EQ(r.errors.size(), 2u) << all_errors(r);
  EXPECT_EQ(r.errors[0].key, "limits.min_air_temp_c");
  EXPECT_EQ(r.errors[1].key, "limits.max_air_temp_c");
  EXPECT_EQ(r.errors[1].line, line_of(text, "max_air_temp_c"));
  EXPECT_THAT(r.errors[1].message, HasSubstr("the setpoint register of register map \"" + (dir / "milli.toml").string() +
                                             "\" cannot hold it: register setpoint (300): value 75 does not fit"));
}

TEST(PlanBadInput, ANulEscapeInASerialIsRefusedAtTheSerial) {
  // Measured before: "A\0B" and "A\0C" were two devices that both showed as "A".
  const std::string text = edited("serial = \"QA-0101\"", "serial = \"QA\\u00000101\"");
  EXPECT_EQ(only_error(text),
            printed_at(text, "serial = \"QA\\u",
                       ":10: devices[0].serial: expected a serial number string (non-empty) on one line without "
                       "control characters, got \"QA\\x000101\": character 3 is the control character U+0000 (NUL)"));
}

TEST(PlanBadInput, BytesThatAreNotTextAreRefusedWithLineAndColumn) {
  EXPECT_EQ(only_error(edited("# Two devices", "# Two d\xE9vices")),  // Latin-1 é
            "p.toml:2:8: invalid UTF-8 (byte 0xE9); a plan is UTF-8 text without control characters (TAB and "
            "line ends allowed)");
  EXPECT_THAT(only_error(edited("# Two devices", std::string("# Two devices\x07"))),
              HasSubstr("p.toml:2:14: control character U+0007 (BEL)"));
}

TEST(PlanBadInput, OnlyARegularFileOfAtMostOneMebibyteIsRead) {
  // Measured before: `ats plan validate /dev/zero` read 2 GB in 10 s and went on.
  ats::test::TempDir dir("ats-plan-bad");
  ats::test::write_file(dir / "huge.toml", minimal() + std::string(std::size_t{1} << 20, '#'));
  for (const auto& [path, why] : {std::pair<fs::path, std::string>{"/dev/zero", "is a character device, not a regular file"},
                                  {dir.path(), "is a directory, not a regular file"},
                                  {dir / "huge.toml", "more than the limit of 1 MiB"}}) {
    const auto r = load_plan(path);
    ASSERT_EQ(r.errors.size(), 1u) << path;
    EXPECT_THAT(format_plan_error(r.errors[0]), HasSubstr(path.string() + ": cannot read the plan: "));
    EXPECT_THAT(r.errors[0].message, HasSubstr(why));
  }
}

}  // namespace plan_bad_input_test
