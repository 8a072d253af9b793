// engine_verdict_test.cpp — the verdict: the end-of-run checks over a run's readings, and the
// acceptance checks over the numbers of a fit (the firmware residual above all), stored with
// their values.
#include "ats/station/run/verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::station {
namespace {


/// Readings over a −40..+70 °C sweep at a_i = +1 and −1, all valid.
DeviceData synthetic_device(std::size_t samples = 1200) {
  DeviceData d;
  d.serial = "SN-1";
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = -40.0 + 110.0 * static_cast<double>(k) / static_cast<double>(samples - 1);
    for (double a : {1.0, -1.0}) d.readings.push_back({t, a, 1.3 * a, true});
  }
  d.expected_readings = d.readings.size();
  return d;
}

/// A fit within DOMAIN.md's illustrative magnitudes: 1.2 mg, 20 µg/°C, 150 ppm/°C,
/// firmware residual 6 µg rms with 5 µg of noise.
AcceptanceInputs good_fit() {
  AcceptanceInputs in;
  in.bias_g = 1.2e-3;
  in.bias_tc_g_per_c = 20e-6;
  in.sf_tc_per_c = 150e-6;
  in.firmware_residual_ug = 6.0;
  in.noise_ug = 5.0;
  in.firmware_what = "blob format 2: K0, K1, h";
  return in;
}

const VerdictCheck& check(const std::vector<VerdictCheck>& checks, const std::string& name) {
  for (const auto& c : checks)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

TEST(AcceptanceChecks, PassAGoodFitOnTheFiveChecksWithTheirValuesInTheirUnits) {
  const auto checks = acceptance_checks(good_fit(), AcceptanceLimits{});  // 5 mg, 50, 300, 20 µg, 20 µg
  ASSERT_EQ(checks.size(), 5u);
  EXPECT_EQ(overall_of(checks), OverallVerdict::pass);
  EXPECT_DOUBLE_EQ(check(checks, "abs_bias").value, 1.2);  // mg
  EXPECT_DOUBLE_EQ(check(checks, "bias_tc").value, 20.0);  // µg/°C
  EXPECT_DOUBLE_EQ(check(checks, "sf_tc").value, 150.0);   // ppm/°C
  EXPECT_DOUBLE_EQ(check(checks, "residual").value, 6.0);
  EXPECT_EQ(check(checks, "residual").unit, "ug");
  EXPECT_NE(check(checks, "residual").detail.find("firmware residual (blob format 2: K0, K1, h)"), std::string::npos)
      << check(checks, "residual").detail;
}

TEST(AcceptanceChecks, FailADeviceWhoseFirmwareResidualExceedsTheLimit) {
  AcceptanceInputs in = good_fit();
  in.firmware_residual_ug = 18.8;  // what a format-1 blob leaves of 19 µg of hysteresis
  AcceptanceLimits limits;
  limits.max_residual_ug = 15.0;
  const auto checks = acceptance_checks(in, limits);
  EXPECT_EQ(overall_of(checks), OverallVerdict::fail);
  for (const auto& c : checks)
    EXPECT_EQ(c.status, c.name == "residual" ? CheckStatus::fail : CheckStatus::pass) << c.name;
  DeviceVerdict v{"SN-1", OverallVerdict::fail, checks};
  EXPECT_NE(format_verdict_line(v).find("residual fail (firmware residual"), std::string::npos) << format_verdict_line(v);
}

TEST(AcceptanceChecks, WithoutAFirmwareResidualTheResidualIsNotEvaluatedAndSaysWhy) {
  AcceptanceInputs in = good_fit();
  in.firmware_residual_ug.reset();
  in.noise_ug.reset();
  in.unavailable = "scale factor not determined: one orientation";
  const auto checks = acceptance_checks(in, AcceptanceLimits{});
  EXPECT_EQ(overall_of(checks), OverallVerdict::inconclusive);
  EXPECT_EQ(check(checks, "residual").status, CheckStatus::not_evaluated);
  EXPECT_NE(check(checks, "residual").detail.find("one orientation"), std::string::npos);
}

TEST(AcceptanceChecks, ATermTheFitDidNotEstimateIsJudgedAsTheZeroFirmwareUses) {
  AcceptanceInputs in = good_fit();
  in.bias_tc_g_per_c.reset();  // bias order 0
  const auto checks = acceptance_checks(in, AcceptanceLimits{});
  EXPECT_EQ(check(checks, "bias_tc").status, CheckStatus::pass);
  EXPECT_EQ(check(checks, "bias_tc").value, 0.0);
  EXPECT_NE(check(checks, "bias_tc").detail.find("b1 not estimated"), std::string::npos);
}

TEST(VerdictJson, ChecksAreStoredWithTheirNumbersAndReadBackUnchanged) {
  const auto checks = acceptance_checks(good_fit(), AcceptanceLimits{});
  const auto back = checks_from_json(nlohmann::json::parse(to_json(checks).dump()));
  ASSERT_EQ(back.size(), checks.size());
  for (std::size_t i = 0; i < checks.size(); ++i) {
    EXPECT_EQ(back[i].name, checks[i].name);
    EXPECT_EQ(back[i].status, checks[i].status);
    EXPECT_EQ(back[i].value, checks[i].value);  // the JSON number round-trips bit for bit
    EXPECT_EQ(back[i].limit, checks[i].limit);
    EXPECT_EQ(back[i].detail, checks[i].detail);
  }
  const auto broken = checks_from_json(nlohmann::json::parse(R"([{"name": "residual", "status": "maybe"}])"));
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_EQ(broken[0].status, CheckStatus::not_evaluated);
  EXPECT_NE(broken[0].detail.find("unreadable"), std::string::npos);
  const DeviceVerdict v{"SN-9", OverallVerdict::pass, checks};
  EXPECT_EQ(to_json(v)["overall"], "pass");
  EXPECT_EQ(to_json(v)["checks"].size(), 5u);
}

TEST(EvaluateDevice, PassesACompleteRunInsideTheBandOnItsTwoChecks) {
  const DeviceVerdict v = evaluate_device(synthetic_device(), VerdictOptions{});
  EXPECT_EQ(v.overall, OverallVerdict::pass) << format_verdict_line(v);
  ASSERT_EQ(v.checks.size(), 2u);
  EXPECT_EQ(v.checks[0].name, "completeness");
  EXPECT_EQ(v.checks[1].name, "temp_band");
}

TEST(EvaluateDevice, ADeviceWithTooManyMissingReadingsIsInconclusiveNotFailed) {
  DeviceData d = synthetic_device();
  for (std::size_t i = 0; i < d.readings.size(); i += 50) d.readings[i].valid = false;  // 2 % lost
  const DeviceVerdict v = evaluate_device(d, VerdictOptions{});
  EXPECT_EQ(v.checks[0].name, "completeness");
  EXPECT_EQ(v.checks[0].status, CheckStatus::not_evaluated);
  EXPECT_NEAR(v.checks[0].value, 0.98, 1e-3);
  EXPECT_NE(v.checks[0].detail.find("too many missing"), std::string::npos) << v.checks[0].detail;
  EXPECT_EQ(v.overall, OverallVerdict::inconclusive);
}

TEST(EvaluateDevice, FailsTheTemperatureBandWhenADeviceLeftTheLimits) {
  DeviceData d = synthetic_device();
  d.readings[10].temp_c = 80.0;
  const DeviceVerdict v = evaluate_device(d, VerdictOptions{});
  EXPECT_EQ(v.checks[1].name, "temp_band");
  EXPECT_EQ(v.checks[1].status, CheckStatus::fail);
  EXPECT_DOUBLE_EQ(v.checks[1].value, 1.0);
}

TEST(EvaluateDevice, ADeviceWithoutReadingsCannotBeJudged) {
  DeviceData d;
  d.serial = "SN-0";
  d.expected_readings = 10;
  const DeviceVerdict v = evaluate_device(d, VerdictOptions{});
  EXPECT_EQ(v.checks[0].status, CheckStatus::not_evaluated);
  EXPECT_EQ(v.overall, OverallVerdict::inconclusive);
}

}  // namespace
}  // namespace ats::station
