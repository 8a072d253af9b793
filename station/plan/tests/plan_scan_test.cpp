// plan_scan_test.cpp — scan_duration_s() from known instrument settings, and the
// sampling-interval feasibility check at its boundary.
//
//   t_scan   = channels · (nplc / mains_hz + settle_ms / 1000)
//   t_sample = P · t_scan + (P > 1 ? P · settle_s : 0)
#include "ats/station/plan/plan.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace ats::station;

namespace {

/// A handful of products and sums of short decimals: double rounding only.
constexpr double kTimeTolerance_s = 1e-9;

Plan plan_with(int channels, double nplc, double mains_hz, double settle_ms) {
  Plan p;
  p.scanner.nplc = nplc;
  p.scanner.mains_hz = mains_hz;
  p.scanner.settle_ms = settle_ms;
  for (int i = 0; i < channels; ++i) p.scanner.channels.push_back(101 + i);
  return p;
}

}  // namespace

TEST(PlanScanDuration, OneScanIsChannelsTimesIntegrationPlusSettling) {
  // 8 channels × (10 PLC / 50 Hz + 20 ms) = 8 × 0.22 s
  EXPECT_NEAR(scan_duration_s(plan_with(8, 10, 50, 20)), 1.76, kTimeTolerance_s);
}

TEST(PlanScanDuration, SixtyHertzMainsShortensTheIntegration) {
  // 6 channels × (1 PLC / 60 Hz + 0 ms) = 0.1 s
  EXPECT_NEAR(scan_duration_s(plan_with(6, 1, 60, 0)), 0.1, kTimeTolerance_s);
}

TEST(PlanScanDuration, EachPositionAddsAMoveAndAScan) {
  Plan p = plan_with(9, 10, 50, 20);  // one scan 1.98 s
  p.positioner = PositionerConfig{"/dev/null", 9600, 2.0, {0.0, 180.0}};
  EXPECT_NEAR(scan_duration_s(p), 2 * 1.98 + 2 * 2.0, kTimeTolerance_s);
}

TEST(PlanScanDuration, APositionerWithOneAngleNeverMoves) {
  Plan p = plan_with(4, 10, 50, 20);
  p.positioner = PositionerConfig{"/dev/null", 9600, 5.0, {90.0}};
  EXPECT_NEAR(scan_duration_s(p), 4 * 0.22, kTimeTolerance_s);
}

class PlanFeasibility : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ifstream in(fs::path(ATS_SOURCE_DIR) / "fixtures" / "plans" / "minimal.toml");
    minimal_.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  PlanLoadResult with_interval(const std::string& interval) {
    std::string t = minimal_;
    const std::string from = "interval_s = 10";
    t.replace(t.find(from), from.size(), "interval_s = " + interval);
    return load_plan_text(t, "mem.toml", PlanLoadOptions{maps_dir_});
  }
  const fs::path maps_dir_ = fs::path(ATS_SOURCE_DIR) / "thermal" / "register-maps";
  std::string minimal_;
};

// minimal.toml: 2 channels × (10 PLC / 50 Hz + 20 ms) = 0.44 s per sample.
TEST_F(PlanFeasibility, AnIntervalEqualToOneSampleIsFeasible) { EXPECT_TRUE(with_interval("0.44").ok()); }

TEST_F(PlanFeasibility, AnIntervalShorterThanOneSampleSaysBothNumbers) {
  const auto r = with_interval("0.43");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].key, "sampling.interval_s");
  EXPECT_NE(r.errors[0].message.find("interval 0.43 s"), std::string::npos) << r.errors[0].message;
  EXPECT_NE(r.errors[0].message.find("takes 0.44 s"), std::string::npos) << r.errors[0].message;
}

namespace plan_scan_test {

// The scanner's endpoint: a serial path with its baud, or a LAN instrument's tcp://host:port.
class PlanScannerEndpoint : public PlanFeasibility {
 protected:
  PlanLoadResult with_scanner(const std::string& lines) {
    std::string t = minimal_;
    const std::string from = "device = \"/tmp/ats-rig/scanner\"";
    t.replace(t.find(from), from.size(), lines);
    return load_plan_text(t, "mem.toml", PlanLoadOptions{maps_dir_});
  }
};

TEST_F(PlanScannerEndpoint, ATcpEndpointIsTakenAsWritten) {
  const auto r = with_scanner("device = \"tcp://10.0.0.5:5025\"");
  ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : format_plan_error(r.errors[0]));
  EXPECT_EQ(r.plan->scanner.device, "tcp://10.0.0.5:5025");
}

TEST_F(PlanScannerEndpoint, ABadTcpEndpointOrABaudWithItIsAnErrorAtItsKey) {
  const auto port = with_scanner("device = \"tcp://10.0.0.5:99999\"");
  ASSERT_EQ(port.errors.size(), 1u);
  EXPECT_EQ(port.errors[0].key, "scanner.device");
  EXPECT_EQ(port.errors[0].message, "endpoint \"tcp://10.0.0.5:99999\": expected a TCP port 1 to 65535, got \"99999\"");
  const auto baud = with_scanner("device = \"tcp://10.0.0.5:5025\"\nbaud = 9600");
  ASSERT_EQ(baud.errors.size(), 1u);
  EXPECT_EQ(baud.errors[0].key, "scanner.baud");
  EXPECT_EQ(baud.errors[0].message, "a tcp:// device has no bit rate; give baud for a serial device only");
}

}  // namespace plan_scan_test
