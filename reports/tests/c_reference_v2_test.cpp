// c_reference_v2_test.cpp — blob format 2 and time-series compensation in the C99 reference
// (reports/firmware/ats_coeff.c): it reads what the C++ encoder wrote, agrees with the
// independently written C++ FirmwareCompensator, its lag is the fit's lag, its rate and
// branch follow a ramp, and it removes the hysteresis a stateless compensation leaves.
#include "ats/fit/lag.hpp"
#include "ats/reports/coeff_blob.hpp"
#include "ats_coeff.h"
#include "coeff_mutations.hpp"
#include "coeff_test_sets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace ats::reports {
namespace c_reference_v2_test {

using testing::Bytes;
using testing::example_v2_set;

// Requirement: firmware and station agree to 1 µg (the resolution quality engineers use).
constexpr double kAgreementG = 1e-6;
// The C lag (its own exp) and the fit's (std::exp, std::expm1) are the same equation in
// binary64: they differ by round-off, ~1e-13 °C on temperatures of tens of °C.
constexpr double kLagAgreementC = 1e-9;
constexpr double kReadingIntervalS = 10.0;  // a reading every 10 s

Bytes encode(const CoefficientSet& s) {
  auto b = encode_blob(s);
  EXPECT_TRUE(b) << (b ? "" : b.error().message);
  return b ? b.value() : Bytes{};
}

ats_coeff_set parse_ok(const Bytes& b) {
  ats_coeff_set c;
  const ats_coeff_status st = ats_coeff_parse(b.data(), b.size(), nullptr, &c);
  EXPECT_EQ(st, ATS_COEFF_OK) << ats_coeff_strerror(st);
  return c;
}

/// A time-series state as a unit has it after power-up (ats_comp_state_init).
ats_comp_state fresh_state() {
  ats_comp_state st;
  ats_comp_state_init(&st);
  return st;
}

ats_comp_result step_ok(const ats_coeff_set& c, ats_comp_state& st, double t, double output, double temp_c) {
  ats_comp_result r;
  const ats_coeff_status s = ats_coeff_compensate_step(&c, &st, t, output, temp_c, &r);
  EXPECT_EQ(s, ATS_COEFF_OK) << ats_coeff_strerror(s) << " at t = " << t;
  return r;
}

/// The test cycle read every kReadingIntervalS: times (s) and case temperatures (°C).
std::pair<std::vector<double>, std::vector<double>> cycle_readings(double t_ref_c) {
  std::vector<double> t, case_c;
  for (double x = 0.0; x < testing::cycle_end_s(t_ref_c); x += kReadingIntervalS) {
    t.push_back(x);
    case_c.push_back(testing::cycle_case_temp_c(t_ref_c, x));
  }
  return {t, case_c};
}

TEST(CReferenceV2, ParsesEveryFormat2FieldTheCppEncoderWroteAndTheSizeIs40BytesMore) {
  const CoefficientSet s = example_v2_set();
  const Bytes b = encode(s);
  EXPECT_EQ(b.size(), blob_size_bytes(s.bias_g.size(), s.scale.size()) + kBlobV2BlockBytes);
  const ats_coeff_set c = parse_ok(b);
  EXPECT_EQ(c.format_version, 2);
  EXPECT_EQ(c.tau_s, s.tau_s);
  EXPECT_EQ(c.hysteresis_g, s.hysteresis_g);
  EXPECT_EQ(c.rate_coeff_g_per_c_per_min, s.rate_coeff_g_per_c_per_min);
  EXPECT_EQ(c.rate_window_s, s.rate_window_s);
  EXPECT_EQ(c.rate_deadband_c_per_min, s.rate_deadband_c_per_min);
  for (std::size_t k = 0; k < s.bias_g.size(); ++k) EXPECT_EQ(c.bias_g[k], s.bias_g[k]) << k;
  for (std::size_t k = 0; k < s.scale.size(); ++k) EXPECT_EQ(c.scale[k], s.scale[k]) << k;
  EXPECT_EQ(c.k1_ref, s.k1_ref);
  // and the C++ decoder reads it back to the same set
  EXPECT_EQ(decode_blob(b).value(), s);
}

TEST(CReferenceV2, RejectsBadFormat2ValuesWithTheSameReasonAsTheCppDecoder) {
  const Bytes good = encode(example_v2_set());
  struct Case {
    const char* name;
    std::size_t off;
    double value;
  };
  const Case cases[] = {{"tau_negative", 184, -1.0},
                        {"h_nan", 192, std::numeric_limits<double>::quiet_NaN()},
                        {"window_zero", 208, 0.0},
                        {"deadband_negative", 216, -0.01}};
  for (const Case& k : cases) {
    Bytes b = good;
    testing::put_f64(b, k.off, k.value);
    testing::fix_crc(b);
    ats_coeff_set c;
    EXPECT_EQ(ats_coeff_parse(b.data(), b.size(), nullptr, &c), ATS_COEFF_ERR_BAD_VALUE) << k.name;
    const auto cpp = decode_blob(b);
    ASSERT_FALSE(cpp) << k.name;
    EXPECT_EQ(cpp.error().code, CoeffErrorCode::bad_value) << k.name;
  }
  for (const auto& m : testing::blob_mutations()) {  // the shared damage applies to format 2 too
    if (m.name == "format_1_relabelled_2") continue;  // a no-op on a format-2 blob
    Bytes b = good;
    m.apply(b);
    ats_coeff_set c;
    const auto st = ats_coeff_parse(b.data(), b.size(), nullptr, &c);
    const auto cpp = decode_blob(b);
    ASSERT_FALSE(cpp) << m.name;
    EXPECT_EQ(std::string(ats_coeff_status_name(st)), std::string(to_string(cpp.error().code))) << m.name;
  }
}

TEST(CReferenceV2, StatelessCompensationOfAFormat2SetAppliesK0K1OnlyAndSaysSo) {
  const ats_coeff_set c = parse_ok(encode(example_v2_set()));
  ats_comp_result r;
  ASSERT_EQ(ats_coeff_compensate(&c, 1.3, 20.0, &r), ATS_COEFF_OK);
  EXPECT_EQ(r.flags & ATS_COMP_FLAG_TERMS_IGNORED, ATS_COMP_FLAG_TERMS_IGNORED);
  const ats_coeff_set v1 = parse_ok(encode(as_format_1(example_v2_set())));
  ats_comp_result r1;
  ASSERT_EQ(ats_coeff_compensate(&v1, 1.3, 20.0, &r1), ATS_COEFF_OK);
  EXPECT_EQ(r1.flags, ATS_COMP_FLAG_NONE);
  EXPECT_EQ(r.accel_g, r1.accel_g);  // the same K0, K1
}

TEST(CReferenceV2, AFormat1SetCompensatesTheSameThroughTheTimeSeriesCall) {
  const CoefficientSet s = testing::example_set();
  const ats_coeff_set c = parse_ok(encode(s));
  ats_comp_state st = fresh_state();
  for (double t = 0.0; t < testing::cycle_end_s(s.t_ref_c); t += 97.0) {
    const double temp = testing::cycle_case_temp_c(s.t_ref_c, t);
    const double output = predict_output(s, 0.3, temp);
    ats_comp_result stateless, series = step_ok(c, st, t, output, temp);
    ASSERT_EQ(ats_coeff_compensate(&c, output, temp, &stateless), ATS_COEFF_OK);
    EXPECT_EQ(series.accel_g, stateless.accel_g) << t;
    EXPECT_EQ(series.flags, stateless.flags) << t;
    EXPECT_EQ(series.branch, 0);
  }
}

TEST(CReferenceV2, TheUnitsLagIsTheFitsLagOfTheCaseTemperature) {
  // GIVEN τ = 600 s and a cycle read every 10 s WHEN the unit tracks it THEN its model
  // temperature is fit::lag_temperature of the same readings (equilibrium at the first).
  CoefficientSet s = example_v2_set();
  const ats_coeff_set c = parse_ok(encode(s));
  const auto [t, case_c] = cycle_readings(s.t_ref_c);
  const auto fit_lag = fit::lag_temperature(t, case_c, s.tau_s).temp_c;
  ats_comp_state st = fresh_state();
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto r = step_ok(c, st, t[i], 1.3, case_c[i]);
    worst = std::max(worst, std::abs(r.model_temp_c - fit_lag[i]));
  }
  EXPECT_LT(worst, kLagAgreementC);
  // the lag is real: 1 °C/min through 600 s puts the element ~10 °C behind on a ramp
  EXPECT_GT(std::abs(fit_lag[t.size() / 3] - case_c[t.size() / 3]), 5.0);
}

TEST(CReferenceV2, ItsExponentialWithoutMathHMatchesTheLibraryFromTinyToHugeSteps) {
  // One step of the lag from equilibrium: T_1 = c_1 − Δc·(1 − e^{−x})/x, x = h/τ; compare the
  // lag part with std::expm1 over 14 decades of x. Relative 1e-13: round-off of a few dozen ops.
  constexpr double kRelTol = 1e-13;
  CoefficientSet s = example_v2_set();
  for (double x = 1e-7; x < 2000.0; x *= 1.7) {
    s.tau_s = kReadingIntervalS / x;
    const ats_coeff_set c = parse_ok(encode(s));
    ats_comp_state st = fresh_state();
    (void)step_ok(c, st, 0.0, 1.3, 20.0);
    const auto r = step_ok(c, st, kReadingIntervalS, 1.3, 30.0);
    const double expected_lag = 10.0 * -std::expm1(-x) / x;
    EXPECT_NEAR(30.0 - r.model_temp_c, expected_lag, kRelTol * expected_lag + 1e-14) << "x = " << x;
  }
}

TEST(CReferenceV2, RateAndBranchFollowARampWithinOneWindowAndReturnToSoakAfterIt) {
  // τ = 0 (a device-sensor fit): the trailing rate over 120 s of a 1 °C/min ramp.
  CoefficientSet s = example_v2_set();
  s.tau_s = 0.0;
  const ats_coeff_set c = parse_ok(encode(s));
  ats_comp_state st = fresh_state();
  const double ramp_start = testing::kCycleSoakS, ramp_end = ramp_start + (70.0 - s.t_ref_c) * 60.0;
  constexpr double kRateTol = 1e-9;  // a linear ramp differenced exactly: round-off only
  int warmups = 0;
  for (double t = 0.0; t < ramp_end + 3 * s.rate_window_s; t += kReadingIntervalS) {
    const auto r = step_ok(c, st, t, 1.3, testing::cycle_case_temp_c(s.t_ref_c, t));
    warmups += (r.flags & ATS_COMP_FLAG_RATE_WARMUP) != 0;
    if (t < ramp_start) {
      EXPECT_EQ(r.branch, 0) << t;
    }
    // a whole window (plus a checkpoint spacing) inside the ramp: the rate is the ramp's
    if (t > ramp_start + 1.2 * s.rate_window_s && t < ramp_end) {
      EXPECT_NEAR(r.rate_c_per_min, 1.0, kRateTol) << t;
      EXPECT_EQ(r.branch, 1) << t;
    }
    if (t > ramp_end + 1.2 * s.rate_window_s) {
      EXPECT_EQ(r.branch, 0) << t;
    }
  }
  // warm-up: the readings before half a window has passed
  EXPECT_EQ(warmups, static_cast<int>(s.rate_window_s / 2 / kReadingIntervalS));
}

TEST(CReferenceV2, TimeSeriesCompensationRemovesTheHysteresisAStatelessOneLeaves) {
  // GIVEN an instrument whose output carries +h while its element heats and −h while it
  // cools (lag τ behind the case), read every 10 s WHEN compensated THEN in the middle of the
  // ramps (a window after they start) the unit's time series returns a_i to 1e-9 g while
  // the stateless K0/K1 compensation is off by h.
  const CoefficientSet s = example_v2_set();
  const ats_coeff_set c = parse_ok(encode(s));
  constexpr double kClean = 1e-9;  // the model is the instrument: round-off only
  const auto [t, case_c] = cycle_readings(s.t_ref_c);
  const auto element = fit::lag_temperature(t, case_c, s.tau_s).temp_c;
  ats_comp_state st = fresh_state();
  int on_ramp = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double rate = (element[i] - element[i - 1]) / kReadingIntervalS * 60.0;
    const double branch = rate > 0.5 ? 1.0 : rate < -0.5 ? -1.0 : 0.0;  // well inside a ramp only
    const double output = predict_output(s, 1.0, element[i]) + s.k1_ref * s.hysteresis_g * branch;
    const auto r = step_ok(c, st, t[i], output, case_c[i]);
    if (branch == 0.0 || r.branch != static_cast<int>(branch)) continue;
    ++on_ramp;
    EXPECT_NEAR(r.accel_g, 1.0, kClean) << t[i];
    ats_comp_result stateless;
    ASSERT_EQ(ats_coeff_compensate(&c, output, element[i], &stateless), ATS_COEFF_OK);
    // stateless: off by the whole branch offset, h·K1_ref/K1(T)
    EXPECT_NEAR(std::abs(stateless.accel_g - 1.0), s.hysteresis_g * s.k1_ref / scale_factor_at(s, element[i]), kClean)
        << t[i];
  }
  EXPECT_GT(on_ramp, 500) << "most of the cycle is ramps";
}

TEST(CReferenceV2, EqualsTheCppFirmwareCompensatorWithin1ugOnRandomSetsAndCycles) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> accel(-1.1, 1.1);
  double worst_g = 0.0;
  for (std::size_t nb = 1; nb <= kMaxBiasCoeffs; nb += 2) {
    for (std::size_t ns = 0; ns <= kMaxScaleCoeffs; ns += 3) {
      const CoefficientSet s = testing::random_v2_set(rng, nb, ns);
      const ats_coeff_set c = parse_ok(encode(s));
      ats_comp_state st = fresh_state();
      FirmwareCompensator cpp(s);
      for (double t = 0.0; t < testing::cycle_end_s(s.t_ref_c); t += kReadingIntervalS * 1.3) {
        const double temp = testing::cycle_case_temp_c(s.t_ref_c, t) + 0.01 * accel(rng);  // sensor noise
        const double output = predict_output(s, accel(rng), temp);
        const auto r = step_ok(c, st, t, output, temp);
        const auto k = cpp.step(t, output, temp);
        ASSERT_TRUE(k) << k.error().message;
        worst_g = std::max(worst_g, std::abs(r.accel_g - k.value().accel_g));
        EXPECT_NEAR(r.accel_g, k.value().accel_g, kAgreementG) << nb << "/" << ns << " t " << t;
        EXPECT_EQ(r.flags, k.value().flags()) << t;
        EXPECT_EQ(r.branch, k.value().branch) << t;
      }
    }
  }
  RecordProperty("worst_difference_g", std::to_string(worst_g));
}

TEST(CReferenceV2, ATimeBeforeThePreviousReadingIsRefusedAndLeavesTheStateAlone) {
  const CoefficientSet s = example_v2_set();
  const ats_coeff_set c = parse_ok(encode(s));
  ats_comp_state a = fresh_state(), b = fresh_state();
  for (double t = 0.0; t <= 300.0; t += kReadingIntervalS) {
    (void)step_ok(c, a, t, 1.3, 20.0 + t / 60.0);
    (void)step_ok(c, b, t, 1.3, 20.0 + t / 60.0);
  }
  ats_comp_result r;
  EXPECT_EQ(ats_coeff_compensate_step(&c, &a, 100.0, 1.3, 25.0, &r), ATS_COEFF_ERR_TIME_NOT_INCREASING);
  EXPECT_EQ(ats_coeff_compensate_step(&c, &a, 310.0, std::numeric_limits<double>::infinity(), 25.0, &r),
            ATS_COEFF_ERR_BAD_INPUT);
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
  EXPECT_EQ(FirmwareCompensator(s).step(0.0, NAN, 1.0).error().code, CoeffErrorCode::bad_input);
  EXPECT_EQ(std::string(ats_coeff_status_name(ATS_COEFF_ERR_TIME_NOT_INCREASING)), "TIME_NOT_INCREASING");
}

}  // namespace c_reference_v2_test
}  // namespace ats::reports
