// plan_rules_test.cpp — the rules of individual plan sections, each from a
// one-line change to fixtures/plans/minimal.toml held in memory.
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_toml_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace ats::station;

namespace plan_rules_test {

/// Decimal literals copied through unchanged: only parse rounding may differ.
constexpr double kExact = 1e-12;

class PlanRules : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    maps_dir_ = fs::temp_directory_path() / ("ats-plan-rules-maps-" + std::to_string(::getpid()));
    fs::create_directories(maps_dir_);
    // The shipped map, plus (per test) broken ones.
    fs::copy_file(fs::path(ATS_SOURCE_DIR) / "thermal" / "register-maps" / "watlow-f4t.toml",
                  maps_dir_ / "watlow-f4t.toml", fs::copy_options::overwrite_existing);
    std::ifstream in(fs::path(ATS_SOURCE_DIR) / "fixtures" / "plans" / "minimal.toml");
    minimal_.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  static void TearDownTestSuite() { fs::remove_all(maps_dir_); }

  /// minimal.toml with `from` replaced by `to` (from must occur).
  static std::string edited(const std::string& from, const std::string& to) {
    std::string t = minimal_;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in minimal.toml";
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  }
  static PlanLoadResult load(const std::string& text) {
    return load_plan_text(text, "mem.toml", PlanLoadOptions{maps_dir_});
  }
  /// The one error of `r`, which must have exactly one.
  static PlanError only_error(const PlanLoadResult& r) {
    EXPECT_EQ(r.errors.size(), 1u) << dump(r);
    return r.errors.empty() ? PlanError{} : r.errors[0];
  }
  static std::string dump(const PlanLoadResult& r) {
    std::string s;
    for (const auto& e : r.errors) s += format_plan_error(e) + "\n";
    return s;
  }
  static fs::path maps_dir_;
  static std::string minimal_;
};
fs::path PlanRules::maps_dir_;
std::string PlanRules::minimal_;

const std::string kTcp = "transport = \"tcp\"\nhost = \"127.0.0.1\"";
const std::string kDevice0Tail = "output_channel = 101\nload_ohm = 1000.0";
const std::string kPositioner =
    "[positioner]\ndevice = \"/tmp/ats-rig/positioner\"\nsettle_s = 1\npositions_deg = [0, 90, 180]\n\n"
    "[[devices]]\nserial = \"QA-0101\"";

TEST_F(PlanRules, TheMinimalPlanIsValid) { EXPECT_TRUE(load(minimal_).ok()) << dump(load(minimal_)); }

TEST_F(PlanRules, AnRtuChamberReadsDeviceBaudParityAndFraming) {
  const auto r = load(edited(kTcp, "transport = \"rtu\"\ndevice = \"/dev/ttyUSB0\"\nbaud = 9600\nparity = \"E\"\n"
                                   "stop_bits = 2"));
  ASSERT_TRUE(r.ok()) << dump(r);
  const auto& rtu = std::get<RtuEndpoint>(r.plan->chamber.transport);
  EXPECT_EQ(rtu.device, "/dev/ttyUSB0");
  EXPECT_EQ(rtu.baud, 9600);
  EXPECT_EQ(rtu.parity, 'E');
  EXPECT_EQ(rtu.data_bits, 8);
  EXPECT_EQ(rtu.stop_bits, 2);
}

TEST_F(PlanRules, AnRtuChamberRejectsAParityOtherThanNoneEvenOdd) {
  const auto e = only_error(load(edited(kTcp, "transport = \"rtu\"\ndevice = \"/dev/ttyUSB0\"\nparity = \"X\"")));
  EXPECT_EQ(e.key, "chamber.parity");
  EXPECT_NE(e.message.find("expected one of \"N\", \"E\", \"O\", got \"X\""), std::string::npos) << e.message;
}

TEST_F(PlanRules, AnRtuChamberWithoutADeviceSaysTheDeviceIsMissing) {
  const auto e = only_error(load(edited(kTcp, "transport = \"rtu\"")));
  EXPECT_EQ(e.key, "chamber.device");
  EXPECT_EQ(e.line, 8);  // the [chamber] header
  EXPECT_NE(e.message.find("missing in [chamber]"), std::string::npos) << e.message;
}

TEST_F(PlanRules, SerialDevicesAreNotCheckedForExistenceAtValidateTime) {
  const auto r = load(edited("device = \"/tmp/ats-rig/scanner\"", "device = \"/nonexistent/ats/scanner\""));
  EXPECT_TRUE(r.ok()) << dump(r);
}

TEST_F(PlanRules, ASoakWithoutTargetKeepsThePreviousTarget) {
  const auto r = load(edited("[sampling]", "[[profile.segments]]\nkind = \"soak\"\n\n[sampling]"));
  ASSERT_TRUE(r.ok()) << dump(r);
  const auto& soak = r.plan->profile.segments.back();
  EXPECT_EQ(soak.kind, ats::thermal::SegmentKind::soak);
  EXPECT_NEAR(soak.target_c, 20.0, kExact);
  EXPECT_NEAR(soak.stable_rate_c_per_min, 0.05, kExact);
  EXPECT_NEAR(soak.stable_for_s, 600.0, kExact);
  EXPECT_NEAR(soak.max_duration_s, 7200.0, kExact);
}

TEST_F(PlanRules, ASoakThatGivesUpBeforeItCanBeStableIsAnError) {
  const auto e = only_error(
      load(edited("[sampling]", "[[profile.segments]]\nkind = \"soak\"\nstable_for_s = 900\nmax_duration_s = 600\n\n"
                                "[sampling]")));
  EXPECT_EQ(e.key, "profile.segments[2].max_duration_s");
  EXPECT_NE(e.message.find(">= stable_for_s (900 s), got 600"), std::string::npos) << e.message;
}

TEST_F(PlanRules, ARampToWhereThePreviousSegmentEndsIsAnError) {
  const auto e = only_error(load(edited("target_c = 20", "target_c = 40")));
  EXPECT_EQ(e.key, "profile.segments[1].target_c");
  EXPECT_NE(e.message.find("a ramp must change the temperature"), std::string::npos) << e.message;
}

TEST_F(PlanRules, DevicesDefaultToEveryPositionerAngle) {
  const auto r = load(edited("[[devices]]\nserial = \"QA-0101\"", kPositioner));
  ASSERT_TRUE(r.ok()) << dump(r);
  EXPECT_EQ(r.plan->devices[1].positions_deg, (std::vector<double>{0.0, 90.0, 180.0}));
}

TEST_F(PlanRules, ADevicePositionMustBeOneOfThePositionerAngles) {
  std::string t = edited("[[devices]]\nserial = \"QA-0101\"", kPositioner);
  t.replace(t.find(kDevice0Tail), kDevice0Tail.size(), kDevice0Tail + "\npositions_deg = [0, 45]");
  const auto e = only_error(load(t));
  EXPECT_EQ(e.key, "devices[0].positions_deg[1]");
  EXPECT_NE(e.message.find("angle 45° is not one of positioner.positions_deg"), std::string::npos) << e.message;
}

TEST_F(PlanRules, AFixedOrientationWithoutPositionerBecomesTheOnlyPosition) {
  const auto r = load(edited(kDevice0Tail, kDevice0Tail + "\norientation_deg = 90"));
  ASSERT_TRUE(r.ok()) << dump(r);
  EXPECT_EQ(r.plan->devices[0].positions_deg, (std::vector<double>{90.0}));
}

TEST_F(PlanRules, OrientationAndPositionsTogetherAreAnError) {
  const auto e = only_error(load(edited(kDevice0Tail, kDevice0Tail + "\norientation_deg = 90\npositions_deg = [90]")));
  EXPECT_EQ(e.key, "devices[0].orientation_deg");
  EXPECT_NE(e.message.find("not both"), std::string::npos) << e.message;
}

TEST_F(PlanRules, AnUnknownKeyFarFromAnyAllowedOneListsWhatIsAllowed) {
  const auto e = only_error(load(edited("[sampling]\ninterval_s = 10", "[sampling]\ninterval_s = 10\nzzzz = 1")));
  EXPECT_EQ(e.key, "sampling.zzzz");
  EXPECT_EQ(e.message, "unknown key (allowed here: interval_s)");
}

TEST_F(PlanRules, AGivenScanListIsKeptAscendingAndMayHoldExtraChannels) {
  const auto r = load(edited("device = \"/tmp/ats-rig/scanner\"",
                             "device = \"/tmp/ats-rig/scanner\"\nchannels = [110, 102, 101]"));
  ASSERT_TRUE(r.ok()) << dump(r);
  EXPECT_EQ(r.plan->scanner.channels, (std::vector<int>{101, 102, 110}));
}

TEST_F(PlanRules, TrainingNeedsNoMoreAgreeingCyclesThanItMayRun) {
  const auto e = only_error(load(minimal_ + "\n[training]\nmax_cycles = 2\nlast_n = 3\n"));
  EXPECT_EQ(e.key, "training.last_n");
  EXPECT_NE(e.message.find("<= max_cycles (2), got 3"), std::string::npos) << e.message;
}

TEST_F(PlanRules, TheFitReferenceTemperatureMustLieInsideTheDutLimits) {
  const auto e = only_error(load(minimal_ + "\n[fit]\nt_ref_c = 80\n"));
  EXPECT_EQ(e.key, "fit.t_ref_c");
}

TEST_F(PlanRules, DutLimitsWiderThanAirLimitsAreAnError) {
  const auto e = only_error(load(edited("max_dut_temp_c = 72", "max_dut_temp_c = 80")));
  EXPECT_EQ(e.key, "limits.max_dut_temp_c");
  EXPECT_NE(e.message.find("cannot get hotter than the air"), std::string::npos) << e.message;
}

TEST_F(PlanRules, AllErrorsAreCollectedNotJustTheFirst) {
  std::string t = edited("interval_s = 10", "interval_s = -1");
  t.replace(t.find(kTcp), kTcp.size(), kTcp + "\nport = 0");
  const std::string rate = "max_rate_c_per_min = 2.0";
  t.replace(t.find(rate), rate.size(), "max_rate_c_per_min = \"fast\"");
  const auto r = load(t);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 3u) << dump(r);
  EXPECT_EQ(r.errors[0].key, "chamber.port");
  EXPECT_EQ(r.errors[1].key, "sampling.interval_s");
  EXPECT_EQ(r.errors[2].key, "limits.max_rate_c_per_min");
}

TEST(PlanReader, EditDistanceCountsSingleCharacterEdits) {
  EXPECT_EQ(edit_distance("load_ohm", "load_ohm"), 0u);
  EXPECT_EQ(edit_distance("load_ohms", "load_ohm"), 1u);
  EXPECT_EQ(edit_distance("rate_c_per_mn", "rate_c_per_min"), 1u);
  EXPECT_EQ(edit_distance("limts", "limits"), 1u);
  EXPECT_EQ(edit_distance("abc", "xyz"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(PlanReader, RangeTextReadsAsMathematics) {
  EXPECT_EQ(positive("x").range_text(), " > 0");
  EXPECT_EQ(non_negative("x").range_text(), " >= 0");
  EXPECT_EQ(in_range("x", 0.1, 3600).range_text(), " in [0.1, 3600]");
  EXPECT_TRUE(positive("x").admits(1e-9));
  EXPECT_FALSE(positive("x").admits(0.0));
  EXPECT_FALSE(in_range("x", 0, 1).admits(std::nan("")));
}

TEST(PlanErrorFormat, LeavesOutPositionAndKeyWhenAbsent) {
  EXPECT_EQ(format_plan_error({"p.toml", 12, 3, "devices[1].load_ohm", "bad"}), "p.toml:12:3: devices[1].load_ohm: bad");
  EXPECT_EQ(format_plan_error({"p.toml", 4, 0, "", "syntax"}), "p.toml:4: syntax");
  EXPECT_EQ(format_plan_error({"p.toml", 0, 0, "", "unreadable"}), "p.toml: unreadable");
}

TEST_F(PlanRules, AnInvalidRegisterMapIsReportedAtTheRegisterMapKey) {
  std::ofstream(maps_dir_ / "broken-map.toml") << "pv = \n";
  const auto e = only_error(load(edited("register_map = \"watlow-f4t\"", "register_map = \"broken-map\"")));
  EXPECT_EQ(e.key, "chamber.register_map");
  EXPECT_EQ(e.line, 11);
  EXPECT_NE(e.message.find("register map is not valid: "), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("broken-map.toml"), std::string::npos) << e.message;
}

}  // namespace plan_rules_test
