// plan_demo_test.cpp — the shipped plans (demo.toml, minimal.toml) validate, and
// load_plan normalises them: defaults filled in, register map resolved, snapshot kept.
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_json.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace ats::station;

namespace plan_demo_test {

const fs::path kPlansDir = fs::path(ATS_SOURCE_DIR) / "fixtures" / "plans";

/// Exact decimal values read from TOML and copied through: only binary
/// rounding of the parsed literal can differ.
constexpr double kExact = 1e-12;

const fs::path kRepoMaps = fs::path(ATS_SOURCE_DIR) / "thermal" / "register-maps";

/// Bare register-map names resolve in the repository's thermal/register-maps
/// (given explicitly so an ATS_REGISTER_MAP_DIR in the environment cannot interfere).
class ShippedPlans : public ::testing::Test {
 protected:
  static PlanLoadOptions options() { return PlanLoadOptions{kRepoMaps}; }
};

std::string errors_text(const PlanLoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += format_plan_error(e) + "\n";
  return s;
}

TEST_F(ShippedPlans, DemoPlanPassesValidation) {
  const auto r = load_plan(kPlansDir / "demo.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
}

TEST_F(ShippedPlans, DemoPlanHasFourDevicesReadAtZeroAndOneEightyDegrees) {
  const auto r = load_plan(kPlansDir / "demo.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
  const Plan& p = *r.plan;
  ASSERT_GE(p.devices.size(), 4u);
  ASSERT_TRUE(p.positioner.has_value());
  EXPECT_EQ(p.positioner->positions_deg, (std::vector<double>{0.0, 180.0}));
  for (const auto& d : p.devices) {
    EXPECT_EQ(d.positions_deg, (std::vector<double>{0.0, 180.0})) << d.serial;
    EXPECT_EQ(d.lot, "L2026-12");
    EXPECT_TRUE(d.temp_channel.has_value()) << d.serial;
  }
  EXPECT_EQ(p.devices[0].serial, "QA-0001");
  EXPECT_EQ(p.devices[3].serial, "QA-0004");
}

TEST_F(ShippedPlans, DemoPlanSpansMinusFortyToSeventyAtOneDegreePerMinuteWithSoaks) {
  const auto r = load_plan(kPlansDir / "demo.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
  const auto& prof = r.plan->profile;
  double lo = prof.start_temp_c, hi = prof.start_temp_c;
  int soaks = 0;
  for (const auto& s : prof.segments) {
    lo = std::min(lo, s.target_c);
    hi = std::max(hi, s.target_c);
    if (s.kind == ats::thermal::SegmentKind::ramp) {
      EXPECT_NEAR(s.rate_c_per_min, 1.0, kExact);
    }
    if (s.kind == ats::thermal::SegmentKind::soak) ++soaks;
  }
  EXPECT_NEAR(lo, -40.0, kExact);
  EXPECT_NEAR(hi, 70.0, kExact);
  EXPECT_GE(soaks, 3);
  EXPECT_NEAR(r.plan->interval_s, 10.0, kExact);
}

TEST_F(ShippedPlans, DemoPlanPointsAtTheVirtualRigEndpoints) {
  const auto r = load_plan(kPlansDir / "demo.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
  const auto* tcp = std::get_if<TcpEndpoint>(&r.plan->chamber.transport);
  ASSERT_NE(tcp, nullptr);
  EXPECT_EQ(tcp->host, "127.0.0.1");
  EXPECT_EQ(tcp->port, 15020);
  EXPECT_EQ(r.plan->chamber.register_map_name, "watlow-f4t");
  EXPECT_EQ(r.plan->chamber.register_map, fs::weakly_canonical(kRepoMaps / "watlow-f4t.toml"));
  EXPECT_EQ(r.plan->scanner.device, "/tmp/ats-rig/scanner");
  EXPECT_EQ(r.plan->positioner->device, "/tmp/ats-rig/positioner");
}

TEST_F(ShippedPlans, DemoPlanKeepsItsSourceTextAsTheSnapshot) {
  const auto r = load_plan(kPlansDir / "demo.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
  std::ifstream in(kPlansDir / "demo.toml", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(r.plan->source_text, text);
  EXPECT_EQ(r.plan->path, kPlansDir / "demo.toml");
}

TEST_F(ShippedPlans, MinimalPlanTakesTheDocumentedDefaults) {
  const auto r = load_plan(kPlansDir / "minimal.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
  const Plan& p = *r.plan;
  EXPECT_EQ(std::get<TcpEndpoint>(p.chamber.transport).port, 502);
  EXPECT_EQ(p.chamber.unit_id, 1);
  EXPECT_EQ(p.chamber.response_timeout_ms, 500);
  EXPECT_EQ(p.chamber.retries, 2);
  EXPECT_NEAR(p.scanner.nplc, 10.0, kExact);
  EXPECT_NEAR(p.scanner.mains_hz, 50.0, kExact);
  EXPECT_NEAR(p.scanner.settle_ms, 20.0, kExact);
  EXPECT_EQ(p.scanner.channels, (std::vector<int>{101, 102}));  // derived from the devices
  EXPECT_FALSE(p.positioner.has_value());
  EXPECT_EQ(p.devices[0].positions_deg, (std::vector<double>{0.0}));
  EXPECT_NEAR(p.profile.start_temp_c, 20.0, kExact);
  EXPECT_EQ(p.profile.repeat_count, 1);
  EXPECT_EQ(p.control_mode, ats::thermal::ControlMode::air_following);
  EXPECT_EQ(p.safe_state.action, ats::thermal::SafeAction::go_to_safe_temp);
  EXPECT_NEAR(p.safe_state.safe_temp_c, 20.0, kExact);
  EXPECT_NEAR(p.fit.t_ref_c, 25.0, kExact);
  EXPECT_EQ(p.fit.max_bias_order, 3);
  EXPECT_EQ(p.fit.max_sf_order, 2);
  EXPECT_FALSE(p.training.has_value());
  EXPECT_FALSE(p.acceptance.has_value());
  EXPECT_FALSE(p.check.has_value());
}

TEST_F(ShippedPlans, NormalisedJsonCarriesEverySectionAndTheScanDuration) {
  const auto r = load_plan(kPlansDir / "demo.toml", options());
  ASSERT_TRUE(r.ok()) << errors_text(r);
  const auto j = plan_to_json(*r.plan);
  for (const char* k : {"station", "chamber", "scanner", "positioner", "devices", "profile", "sampling", "limits",
                        "control", "safe_state", "fit", "training", "acceptance", "check"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["devices"].size(), r.plan->devices.size());
  EXPECT_NEAR(j["sampling"]["scan_duration_s"].get<double>(), scan_duration_s(*r.plan), kExact);
  EXPECT_EQ(j["profile"]["segments"][1]["kind"], "ramp");
  EXPECT_EQ(j["chamber"]["transport"], "tcp");
}

TEST(RegisterMapLookup, BareNamesLiveInTheSourceTreesRegisterMapFolderByDefault) {
  ::unsetenv("ATS_REGISTER_MAP_DIR");
  EXPECT_EQ(default_register_map_dir(), fs::path(ATS_SOURCE_DIR) / "thermal" / "register-maps");
}

TEST(RegisterMapLookup, APathIsRelativeToThePlansDirectory) {
  const fs::path dir = fs::temp_directory_path() / ("ats-plan-relmap-" + std::to_string(::getpid()));
  fs::create_directories(dir / "maps");
  fs::copy_file(kRepoMaps / "generic.toml", dir / "maps" / "my-controller.toml", fs::copy_options::overwrite_existing);
  std::ifstream in(kPlansDir / "minimal.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "register_map = \"watlow-f4t\"";
  text.replace(text.find(from), from.size(), "register_map = \"maps/my-controller.toml\"");
  std::ofstream(dir / "plan.toml") << text;

  const auto r = load_plan(dir / "plan.toml");
  ASSERT_TRUE(r.ok()) << errors_text(r);
  EXPECT_EQ(r.plan->chamber.register_map, fs::weakly_canonical(dir / "maps" / "my-controller.toml"));
  fs::remove_all(dir);
}

TEST(PlanFile, AnUnreadableFileIsOneErrorNamingTheFile) {
  const auto r = load_plan("/nonexistent/dir/plan.toml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(format_plan_error(r.errors[0]), "/nonexistent/dir/plan.toml: cannot read the plan: no such file");
}

}  // namespace plan_demo_test
