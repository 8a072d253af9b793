// plan_recovery_test.cpp — section [recovery] (RecoveryConfig, docs/plan.md):
// its documented defaults, values read as given, and each bad value refused
// at its key. Every plan is fixtures/plans/minimal.toml with text appended.
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_json.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;
using namespace ats::station;

namespace plan_recovery_test {

/// Decimal literals copied through unchanged: only parse rounding may differ.
constexpr double kExact = 1e-12;

std::string minimal() {
  std::ifstream in(fs::path(ATS_SOURCE_DIR) / "fixtures" / "plans" / "minimal.toml");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

PlanLoadResult load_with(const std::string& appended) {
  return load_plan_text(minimal() + "\n" + appended, "mem.toml",
                        PlanLoadOptions{fs::path(ATS_SOURCE_DIR) / "thermal" / "register-maps"});
}

std::string dump(const PlanLoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += format_plan_error(e) + "\n";
  return s;
}

TEST(PlanRecovery, WithoutTheSectionTheDefaultsAreTheDocumentedOnesAndGiveUpAfterTheSafeHold) {
  const auto r = load_with("");
  ASSERT_TRUE(r.ok()) << dump(r);
  const RecoveryConfig& c = r.plan->recovery;
  EXPECT_NEAR(c.clear_for_s, 60.0, kExact);
  EXPECT_EQ(c.max_suspensions_per_hour, 5);
  EXPECT_NEAR(c.recover_within_s, r.plan->safe_state.safe_hold_s, kExact);
  EXPECT_NEAR(c.reconnect_min_s, 2.0, kExact);
  EXPECT_NEAR(c.reconnect_max_s, 60.0, kExact);
  EXPECT_EQ(c.channel_retries, 1);
}

TEST(PlanRecovery, GivenValuesAreReadAndAppearInTheNormalisedJson) {
  const auto r = load_with(
      "[recovery]\nclear_for_s = 10\nmax_suspensions_per_hour = 2\nrecover_within_s = 120\n"
      "reconnect_min_s = 0.5\nreconnect_max_s = 8\nchannel_retries = 0\n");
  ASSERT_TRUE(r.ok()) << dump(r);
  const RecoveryConfig& c = r.plan->recovery;
  EXPECT_NEAR(c.clear_for_s, 10.0, kExact);
  EXPECT_EQ(c.max_suspensions_per_hour, 2);
  EXPECT_NEAR(c.recover_within_s, 120.0, kExact);
  EXPECT_NEAR(c.reconnect_min_s, 0.5, kExact);
  EXPECT_NEAR(c.reconnect_max_s, 8.0, kExact);
  EXPECT_EQ(c.channel_retries, 0);
  const auto j = plan_to_json(*r.plan);
  EXPECT_NEAR(j["recovery"]["clear_for_s"].get<double>(), 10.0, kExact);
  EXPECT_EQ(j["recovery"]["max_suspensions_per_hour"].get<int>(), 2);
}

TEST(PlanRecovery, ABackOffCeilingBelowItsFloorIsRefusedAtTheCeilingKey) {
  const auto r = load_with("[recovery]\nreconnect_min_s = 5\nreconnect_max_s = 1\n");
  ASSERT_EQ(r.errors.size(), 1u) << dump(r);
  EXPECT_EQ(r.errors[0].key, "recovery.reconnect_max_s");
  EXPECT_NE(r.errors[0].message.find(">= reconnect_min_s (5), got 1"), std::string::npos) << r.errors[0].message;
}

TEST(PlanRecovery, EachValueOutsideItsRangeIsRefusedAtItsKeyAndLine) {
  struct Case {
    const char* line;
    const char* key;
  };
  for (const Case& c : {Case{"max_suspensions_per_hour = 0", "recovery.max_suspensions_per_hour"},
                        Case{"clear_for_s = -1", "recovery.clear_for_s"},
                        Case{"recover_within_s = 0", "recovery.recover_within_s"},
                        Case{"channel_retries = 6", "recovery.channel_retries"},
                        Case{"reconnect_min_s = 0", "recovery.reconnect_min_s"}}) {
    const auto r = load_with(std::string("[recovery]\n") + c.line + "\n");
    ASSERT_EQ(r.errors.size(), 1u) << c.line << "\n" << dump(r);
    EXPECT_EQ(r.errors[0].key, c.key) << dump(r);
    EXPECT_GT(r.errors[0].line, 0) << "the error names the line: " << dump(r);
  }
}

TEST(PlanRecovery, AnUnknownKeyInTheSectionIsRefused) {
  const auto r = load_with("[recovery]\nclear_for = 10\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(dump(r).find("clear_for"), std::string::npos) << dump(r);
}

}  // namespace plan_recovery_test
