// plan_broken_test.cpp — every deliberately broken plan in fixtures/plans/broken
// fails validation with exactly the expected errors (file, line, key, message).
//
// Each fixture is a copy of fixtures/plans/minimal.toml with one mistake (or,
// for several_errors.toml, four); its first comment line says what is wrong.
// kExpected below maps file → every error it must produce. A broken file
// without an entry here, or an entry without a file, fails the suite.
#include "ats/station/plan/plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ats::station::format_plan_error;
using ats::station::load_plan;
using ats::station::PlanError;
using ats::station::PlanLoadOptions;

namespace plan_broken_test {

struct Expected {
  int line;              ///< 1-based line the error must point at
  std::string key;       ///< dotted key it must name ("" for syntax errors)
  std::string fragment;  ///< substring of the message
};

const std::map<std::string, std::vector<Expected>> kExpected = {
    {"air_limits_inverted.toml", {{46, "limits.max_air_temp_c", "expected a temperature in °C > min_air_temp_c (75), got -45"}}},
    {"cascade_without_temperature.toml", {{53, "control.mode", "\"cascade\" needs a device temperature"}}},
    {"channel_not_in_scan_list.toml", {{28, "devices[1].output_channel", "channel 102 is not in scanner.channels"}}},
    {"duplicate_channel.toml", {{27, "devices[1].output_channel", "channel 101 is already used by devices[0].output_channel"}}},
    {"duplicate_serial.toml", {{24, "devices[1].serial", "serial \"QA-0101\" is already used by devices[0]"}}},
    {"hold_with_target.toml", {{33, "profile.segments[0].target_c", "not used by kind = \"hold\""}}},
    {"interval_is_a_string.toml", {{42, "sampling.interval_s", "expected a sampling interval in s in [0.1, 3600], got \"10\""}}},
    {"interval_shorter_than_scan.toml",
     {{42, "sampling.interval_s", "interval 0.3 s is shorter than one sample, which takes 0.44 s"}}},
    {"limits_missing.toml", {{1, "limits", "missing in the plan; expected a table [limits]"}}},
    {"load_ohm_negative.toml", {{28, "devices[1].load_ohm", "expected a number of ohms > 0, got -5"}}},
    {"positions_without_positioner.toml", {{22, "devices[0].positions_deg", "two or more positions need a [positioner]"}}},
    {"ramp_rate_above_max.toml",
     {{39, "profile.segments[1].rate_c_per_min", "expected a rate in °C/min <= limits.max_rate_c_per_min (2), got 5"}}},
    {"ramp_rate_zero.toml", {{34, "profile.segments[0].rate_c_per_min", "expected a rate in °C/min > 0, got 0"}}},
    {"register_map_missing.toml", {{11, "chamber.register_map", "register-map file not found"}}},
    {"rtu_key_with_tcp.toml", {{11, "chamber.baud", "applies only to transport = \"rtu\""}}},
    {"safe_temp_outside_limits.toml", {{56, "safe_state.safe_temp_c", "inside the air and DUT limits [-42, 72] °C (limits), got 90"}}},
    {"several_errors.toml",
     {{11, "chamber.unit_id", "expected a Modbus unit id in [1, 247] (an integer), got 300"},
      {29, "devices[1].load_ohm", "expected a number of ohms > 0, got -5"},
      {30, "devices[1].load_ohms", "unknown key; did you mean 'load_ohm'?"},
      {41, "profile.segments[1].rate_c_per_min", "<= limits.max_rate_c_per_min (2), got 3"}}},
    {"syntax_error.toml", {{15, "", "TOML syntax error"}}},
    {"target_outside_dut_limits.toml", {{33, "profile.segments[0].target_c", "inside the DUT limits [-42, 72] °C (limits), got 85"}}},
    {"training-bias_order-too-high.toml",
     {{61, "training.bias_order", "expected a polynomial order of the per-cycle fit in [0, 3] (an integer), got 4"}}},
    {"training-one-orientation.toml",
     {{55, "training", "thermal training needs every device read at two or more input-axis angles"}}},
    {"training-stop_early-not-boolean.toml", {{61, "training.stop_early", "expected true or false, got \"yes\""}}},
    {"transport_unknown.toml", {{9, "chamber.transport", "expected one of \"tcp\", \"rtu\", got \"udp\""}}},
    {"typo_in_section_name.toml",
     {{1, "limits", "missing in the plan"}, {44, "limts", "unknown key; did you mean 'limits'?"}}},
    {"typo_in_segment_key.toml",
     {{31, "profile.segments[0].rate_c_per_min", "missing in [profile.segments[0]]; expected a rate in °C/min > 0"},
      {34, "profile.segments[0].rate_c_per_mn", "unknown key; did you mean 'rate_c_per_min'?"}}},
    {"unit_id_not_integer.toml", {{11, "chamber.unit_id", "(an integer), got 1.5"}}},
};

const fs::path kBrokenDir = fs::path(ATS_SOURCE_DIR) / "fixtures" / "plans" / "broken";

/// Bare register-map names resolve in the repository's thermal/register-maps
/// (given explicitly so an ATS_REGISTER_MAP_DIR in the environment cannot interfere).
class BrokenPlans : public ::testing::Test {
 protected:
  static PlanLoadOptions options() {
    return PlanLoadOptions{fs::path(ATS_SOURCE_DIR) / "thermal" / "register-maps"};
  }
};

std::vector<std::string> broken_files() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kBrokenDir))
    if (e.path().extension() == ".toml") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string all_errors(const std::vector<PlanError>& errors) {
  std::string s;
  for (const auto& e : errors) s += "  " + format_plan_error(e) + "\n";
  return s;
}

TEST_F(BrokenPlans, EveryBrokenFileHasAnExpectationAndEveryExpectationHasAFile) {
  const auto files = broken_files();
  for (const auto& f : files) EXPECT_TRUE(kExpected.count(f)) << f << " has no entry in kExpected";
  for (const auto& [f, _] : kExpected)
    EXPECT_TRUE(std::find(files.begin(), files.end(), f) != files.end()) << f << " is expected but missing";
}

TEST_F(BrokenPlans, EveryBrokenFileSaysWhatIsWrongOnItsFirstLine) {
  for (const auto& f : broken_files()) {
    std::ifstream in(kBrokenDir / f);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first.rfind("# BROKEN: ", 0), 0u) << f << " first line: " << first;
  }
}

TEST_F(BrokenPlans, EveryBrokenPlanFailsWithExactlyTheExpectedErrors) {
  for (const auto& [file, expected] : kExpected) {
    SCOPED_TRACE(file);
    const auto result = load_plan(kBrokenDir / file, options());
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.errors.size(), expected.size()) << all_errors(result.errors);
    for (const auto& want : expected) {
      const bool found = std::any_of(result.errors.begin(), result.errors.end(), [&](const PlanError& e) {
        return e.line == want.line && e.key == want.key && e.message.find(want.fragment) != std::string::npos;
      });
      EXPECT_TRUE(found) << "wanted line " << want.line << " key '" << want.key << "' containing \"" << want.fragment
                         << "\"; got:\n"
                         << all_errors(result.errors);
    }
  }
}

TEST_F(BrokenPlans, EachErrorLineNamesTheFileTheLineAndTheKey) {
  const fs::path file = kBrokenDir / "load_ohm_negative.toml";
  const auto result = load_plan(file, options());
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_EQ(format_plan_error(result.errors[0]),
            file.string() + ":28:12: devices[1].load_ohm: expected a number of ohms > 0, got -5");
}

TEST_F(BrokenPlans, ErrorsAreReportedInFileOrder) {
  const auto result = load_plan(kBrokenDir / "several_errors.toml", options());
  ASSERT_GE(result.errors.size(), 2u);
  for (std::size_t i = 1; i < result.errors.size(); ++i)
    EXPECT_LE(result.errors[i - 1].line, result.errors[i].line);
}

}  // namespace plan_broken_test
