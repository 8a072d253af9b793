// firmware_residual_test.cpp — the residual a unit delivers with a coefficient set, from known
// instruments: zero for an exact model, the reading noise with noise, the hysteresis for
// format 1 and much less for format 2, per run from power-on, binned by model temperature.
#include "ats/fit/lag.hpp"
#include "ats/reports/firmware_residual.hpp"
#include "coeff_test_sets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ats::reports {
namespace firmware_residual_test {

constexpr double kIntervalS = 10.0;
constexpr double kBinWidthC = 10.0;
constexpr double kNoiseUg = 5.0;  // DOMAIN.md illustrative per-reading noise

/// One thermal cycle of an instrument with the set's K0, K1 and lag τ behind the case, ±1 g
/// alternating, `h_g` added on the branch of its element rate (|rate| > 0.5 °C/min), white
/// noise of `noise_ug`; the unit reads the case temperature.
std::vector<FirmwareReading> cycle_readings(const CoefficientSet& s, double h_g, double noise_ug, int run_index,
                                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_ug * 1e-6);
  std::vector<double> t, case_c;
  for (double x = 0.0; x < testing::cycle_end_s(s.t_ref_c); x += kIntervalS) {
    t.push_back(x);
    case_c.push_back(testing::cycle_case_temp_c(s.t_ref_c, x));
  }
  const auto element = fit::lag_temperature(t, case_c, s.tau_s).temp_c;
  std::vector<FirmwareReading> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double rate = i == 0 ? 0.0 : (element[i] - element[i - 1]) / kIntervalS * 60.0;
    const double branch = rate > 0.5 ? 1.0 : rate < -0.5 ? -1.0 : 0.0;
    const double a = i % 2 == 0 ? 1.0 : -1.0;
    const double output = scale_factor_at(s, element[i]) * (bias_at_g(s, element[i]) + a + noise(rng)) +
                          s.k1_ref * h_g * branch;
    out.push_back({run_index, t[i], output, a, case_c[i], element[i]});
  }
  return out;
}

/// example_v2_set() without hysteresis: an instrument without one is described exactly.
CoefficientSet lag_only_set() {
  CoefficientSet s = testing::example_v2_set();
  s.hysteresis_g = 0.0;
  return s;
}

TEST(FirmwareResidual, AnInstrumentTheSetDescribesExactlyLeavesNothing) {
  const CoefficientSet s = lag_only_set();
  const auto readings = cycle_readings(s, 0.0, 0.0, 0, 1);
  const auto r = firmware_residual(s, readings, kBinWidthC);
  ASSERT_TRUE(r) << r.error().message;
  constexpr double kRoundOffUg = 1e-6;  // double round-off of a 1 g reading, in µg
  EXPECT_LT(r.value().max_abs_ug, kRoundOffUg);
  EXPECT_EQ(r.value().n, readings.size());
  EXPECT_EQ(r.value().format_version, kFormatV2);
  EXPECT_EQ(r.value().terms, (std::vector<std::string>{"K0", "K1", "tau"}));
}

TEST(FirmwareResidual, WhiteNoiseIsWhatRemainsAndTheNoiseFigureMeasuresIt) {
  const CoefficientSet s = lag_only_set();
  const auto r = firmware_residual(s, cycle_readings(s, 0.0, kNoiseUg, 0, 7), kBinWidthC);
  ASSERT_TRUE(r) << r.error().message;
  // ~1300 readings: the rms of the noise is within ~2 % (1/sqrt(2N)); 10 % catches a factor.
  constexpr double kRelTol = 0.10;
  EXPECT_NEAR(r.value().rms_ug, kNoiseUg, kNoiseUg * kRelTol);
  EXPECT_NEAR(r.value().noise_ug, kNoiseUg, kNoiseUg * kRelTol);
  std::size_t in_bins = 0;
  for (const auto& b : r.value().bins) {
    in_bins += static_cast<std::size_t>(b.n);
    EXPECT_GE(b.temp_lo_c, std::floor(s.cal_min_c / kBinWidthC) * kBinWidthC);
    EXPECT_EQ(b.temp_hi_c - b.temp_lo_c, kBinWidthC);
  }
  EXPECT_EQ(in_bins, r.value().n);
}

TEST(FirmwareResidual, Format1LeavesTheHysteresisFormat2RemovesMostOfIt) {
  // GIVEN h = 12 µg on the ramps, τ = 600 s, no noise
  const CoefficientSet v2 = testing::example_v2_set();
  const auto readings = cycle_readings(v2, v2.hysteresis_g, 0.0, 0, 3);
  const auto r1 = firmware_residual(as_format_1(v2), readings, kBinWidthC);
  const auto r2 = firmware_residual(v2, readings, kBinWidthC);
  ASSERT_TRUE(r1 && r2);
  // format 1: the h of the ramps, and the lag (the unit uses the case temperature as it is)
  EXPECT_GT(r1.value().max_abs_ug, v2.hysteresis_g * 1e6);
  EXPECT_EQ(r1.value().terms, (std::vector<std::string>{"K0", "K1"}));
  // format 2: only where its trailing rate estimate switches later than the instrument;
  // what it buys is at least a factor 3 in rms here.
  constexpr double kAtLeast = 3.0;
  EXPECT_LT(r2.value().rms_ug * kAtLeast, r1.value().rms_ug)
      << "format 2 " << r2.value().rms_ug << " µg, format 1 " << r1.value().rms_ug << " µg";
}

TEST(FirmwareResidual, EachRunStartsFromPowerOnSoItsTimeMayStartAgain) {
  const CoefficientSet s = lag_only_set();
  auto readings = cycle_readings(s, 0.0, 0.0, 0, 1);
  const auto second = cycle_readings(s, 0.0, 0.0, 1, 2);  // time_s from 0 again
  readings.insert(readings.begin(), second.begin(), second.end());  // any order
  const auto r = firmware_residual(s, readings, kBinWidthC);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_LT(r.value().max_abs_ug, 1e-6);
  EXPECT_EQ(r.value().n, readings.size());
}

TEST(FirmwareResidual, ReadingsBeyondTheCalibratedRangeAreClippedAndCounted) {
  CoefficientSet s = lag_only_set();
  s.tau_s = 0.0;
  s.cal_max_c = 50.0;  // the cycle goes to +70
  const auto r = firmware_residual(s, cycle_readings(s, 0.0, 0.0, 0, 1), kBinWidthC);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GT(r.value().n_clipped, 0u);
  EXPECT_LT(r.value().n_clipped, r.value().n);
  EXPECT_GT(r.value().max_abs_ug, 1.0);  // the polynomial held at 50 °C is wrong at 70 °C
}

TEST(FirmwareResidual, BadInputIsRefusedNamingIt) {
  const CoefficientSet s = testing::example_v2_set();
  EXPECT_EQ(firmware_residual(s, {}, kBinWidthC).error().code, CoeffErrorCode::bad_value);
  auto readings = cycle_readings(s, 0.0, 0.0, 0, 1);
  EXPECT_EQ(firmware_residual(s, readings, 0.0).error().code, CoeffErrorCode::bad_value);
  readings[5].read_temp_c = NAN;
  const auto r = firmware_residual(s, readings, kBinWidthC);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, CoeffErrorCode::bad_input);
  EXPECT_NE(r.error().message.find("reading at 50"), std::string::npos) << r.error().message;
}

}  // namespace firmware_residual_test
}  // namespace ats::reports
