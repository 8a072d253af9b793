// c_reference_test.cpp — the C99 firmware reference (reports/firmware/ats_coeff.c) agrees with
// the C++ model: same blob fields, same rejections, compensation within 1 µg everywhere.
#include "ats/reports/coeff_blob.hpp"
#include "ats_coeff.h"
#include "coeff_mutations.hpp"
#include "coeff_test_sets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>

namespace ats::reports {
namespace {

using testing::Bytes;
using testing::example_set;

// Requirement: firmware and station agree to 1 µg (the resolution quality engineers use).
constexpr double kAgreementG = 1e-6;
// Compensating the model's own prediction must return the input acceleration up to double
// rounding of ~1e-16 relative on outputs of ~1.3 mA; 1e-12 g leaves a wide margin.
constexpr double kInverseG = 1e-12;

Bytes encode(const CoefficientSet& s) {
  auto b = encode_blob(s);
  EXPECT_TRUE(b) << (b ? "" : b.error().message);
  return b ? b.value() : Bytes{};
}

ats_coeff_set parse_ok(const Bytes& b, const char* serial = nullptr) {
  ats_coeff_set c;
  const ats_coeff_status st = ats_coeff_parse(b.data(), b.size(), serial, &c);
  EXPECT_EQ(st, ATS_COEFF_OK) << ats_coeff_strerror(st);
  return c;
}

TEST(CReference, Crc32MatchesTheStandardCheckValueAndTheCppOne) {
  const char* check = "123456789";
  EXPECT_EQ(ats_coeff_crc32(reinterpret_cast<const std::uint8_t*>(check), 9), 0xCBF43926u);
  const Bytes b = encode(example_set());
  EXPECT_EQ(ats_coeff_crc32(b.data(), b.size()), crc32_ieee(b));
}

TEST(CReference, ParsesEveryFieldTheCppEncoderWrote) {
  const CoefficientSet s = example_set();
  const Bytes b = encode(s);
  const ats_coeff_set c = parse_ok(b);
  EXPECT_EQ(c.format_version, 1);
  EXPECT_STREQ(c.device_serial, s.device_serial.c_str());
  EXPECT_STREQ(c.model, s.model.c_str());
  EXPECT_STREQ(c.output_unit, s.output_unit.c_str());
  EXPECT_STREQ(c.fit_guid, s.fit_guid.c_str());
  EXPECT_EQ(c.fit_id, s.fit_id);
  EXPECT_EQ(c.created_unix_s, s.created_unix_s);
  EXPECT_EQ(c.t_ref_c, s.t_ref_c);
  EXPECT_EQ(c.cal_min_c, s.cal_min_c);
  EXPECT_EQ(c.cal_max_c, s.cal_max_c);
  EXPECT_EQ(c.k1_ref, s.k1_ref);
  ASSERT_EQ(c.n_bias, s.bias_g.size());
  ASSERT_EQ(c.n_scale, s.scale.size());
  for (std::size_t k = 0; k < s.bias_g.size(); ++k) EXPECT_EQ(c.bias_g[k], s.bias_g[k]) << k;
  for (std::size_t k = 0; k < s.scale.size(); ++k) EXPECT_EQ(c.scale[k], s.scale[k]) << k;
  EXPECT_EQ(c.crc32, crc32_ieee(std::span(b).first(b.size() - 4)));
}

TEST(CReference, RejectsEveryDamagedBlobWithTheSameReasonAsTheCppDecoder) {
  const Bytes good = encode(example_set());
  for (const auto& m : testing::blob_mutations()) {
    Bytes b = good;
    m.apply(b);
    ats_coeff_set c;
    std::memset(&c, 0x5A, sizeof c);
    const ats_coeff_status st = ats_coeff_parse(b.data(), b.size(), nullptr, &c);
    EXPECT_EQ(std::string(ats_coeff_status_name(st)), std::string(to_string(m.expected)))
        << m.name << ": " << ats_coeff_strerror(st);
    EXPECT_EQ(c.n_bias, 0) << m.name << ": output not cleared on error";
    EXPECT_STRNE(ats_coeff_strerror(st), "unknown status") << m.name;
  }
}

TEST(CReference, RejectsABlobForAnotherSerialNumber) {
  const Bytes b = encode(example_set());
  ats_coeff_set c;
  EXPECT_EQ(ats_coeff_parse(b.data(), b.size(), "QA-2026-00418", &c), ATS_COEFF_ERR_SERIAL_MISMATCH);
  EXPECT_EQ(ats_coeff_parse(b.data(), b.size(), "QA-2026-0041", &c), ATS_COEFF_ERR_SERIAL_MISMATCH);
  EXPECT_EQ(ats_coeff_parse(b.data(), b.size(), "QA-2026-00417", &c), ATS_COEFF_OK);
}

TEST(CReference, NullArgumentsAreReportedNotDereferenced) {
  const Bytes b = encode(example_set());
  ats_coeff_set c;
  ats_comp_result r;
  EXPECT_EQ(ats_coeff_parse(nullptr, b.size(), nullptr, &c), ATS_COEFF_ERR_NULL_ARG);
  EXPECT_EQ(ats_coeff_parse(b.data(), b.size(), nullptr, nullptr), ATS_COEFF_ERR_NULL_ARG);
  EXPECT_EQ(ats_coeff_compensate(nullptr, 1.0, 20.0, &r), ATS_COEFF_ERR_NULL_ARG);
  EXPECT_EQ(ats_coeff_compensate(&c, 1.0, 20.0, nullptr), ATS_COEFF_ERR_NULL_ARG);
}

TEST(CReference, EveryStatusHasADistinctNameAndAText) {
  std::set<std::string> names;
  for (int st = ATS_COEFF_OK; st <= ATS_COEFF_ERR_TIME_NOT_INCREASING; ++st) {
    const auto s = static_cast<ats_coeff_status>(st);
    EXPECT_TRUE(names.insert(ats_coeff_status_name(s)).second) << st;
    EXPECT_STRNE(ats_coeff_status_name(s), "UNKNOWN") << st;
    EXPECT_STRNE(ats_coeff_strerror(s), "unknown status") << st;
  }
}

TEST(CReference, CompensationInvertsTheModelInsideTheCalibratedRange) {
  // GIVEN readings predicted by the forward model for known a_i inside the range
  // WHEN the C reference compensates them THEN it returns a_i, unflagged.
  const CoefficientSet s = example_set();
  const ats_coeff_set c = parse_ok(encode(s));
  for (double temp_c = s.cal_min_c; temp_c <= s.cal_max_c; temp_c += 2.5) {
    for (double a : {-1.0, -0.25, 0.0, 0.7, 1.0}) {
      ats_comp_result r;
      ASSERT_EQ(ats_coeff_compensate(&c, predict_output(s, a, temp_c), temp_c, &r), ATS_COEFF_OK);
      EXPECT_NEAR(r.accel_g, a, kInverseG) << temp_c << " " << a;
      EXPECT_EQ(r.flags, ATS_COMP_FLAG_NONE);
      EXPECT_EQ(r.temp_used_c, temp_c);
    }
  }
}

TEST(CReference, EqualsTheCppModelWithin1ugAcrossAndBeyondTheRange) {
  // GIVEN random sets of every order, readings from −1.1 to +1.1 g at temperatures from 30 °C
  // below to 30 °C above the calibrated range THEN C and C++ agree to 1 µg, flags included.
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> accel(-1.1, 1.1);
  double worst_g = 0.0;
  int flagged = 0;
  for (std::size_t nb = 1; nb <= kMaxBiasCoeffs; ++nb) {
    for (std::size_t ns = 0; ns <= kMaxScaleCoeffs; ns += 2) {
      const CoefficientSet s = testing::random_set(rng, nb, ns);
      const ats_coeff_set c = parse_ok(encode(s));
      for (double temp_c = s.cal_min_c - 30.0; temp_c <= s.cal_max_c + 30.0; temp_c += 1.7) {
        const double output = predict_output(s, accel(rng), temp_c);
        ats_comp_result r;
        ASSERT_EQ(ats_coeff_compensate(&c, output, temp_c, &r), ATS_COEFF_OK);
        auto cpp = compensate(s, output, temp_c);
        ASSERT_TRUE(cpp) << cpp.error().message;
        worst_g = std::max(worst_g, std::abs(r.accel_g - cpp.value().accel_g));
        EXPECT_NEAR(r.accel_g, cpp.value().accel_g, kAgreementG) << nb << "/" << ns << " @" << temp_c;
        EXPECT_EQ((r.flags & ATS_COMP_FLAG_TEMP_BELOW_RANGE) != 0, cpp.value().temp_below_range);
        EXPECT_EQ((r.flags & ATS_COMP_FLAG_TEMP_ABOVE_RANGE) != 0, cpp.value().temp_above_range);
        EXPECT_EQ(r.temp_used_c, cpp.value().temp_used_c);
        flagged += r.flags != 0;
      }
    }
  }
  EXPECT_GT(flagged, 0) << "the sweep must leave the calibrated range";
  RecordProperty("worst_difference_g", std::to_string(worst_g));
}

TEST(CReference, TemperatureOutsideTheRangeIsClippedAndFlagged) {
  const CoefficientSet s = example_set();
  const ats_coeff_set c = parse_ok(encode(s));
  const double output = 1.3;
  ats_comp_result at_min, below, at_max, above;
  ASSERT_EQ(ats_coeff_compensate(&c, output, s.cal_min_c, &at_min), ATS_COEFF_OK);
  ASSERT_EQ(ats_coeff_compensate(&c, output, s.cal_min_c - 25.0, &below), ATS_COEFF_OK);
  ASSERT_EQ(ats_coeff_compensate(&c, output, s.cal_max_c, &at_max), ATS_COEFF_OK);
  ASSERT_EQ(ats_coeff_compensate(&c, output, s.cal_max_c + 0.001, &above), ATS_COEFF_OK);
  EXPECT_EQ(at_min.flags, ATS_COMP_FLAG_NONE);  // the bounds themselves are calibrated
  EXPECT_EQ(at_max.flags, ATS_COMP_FLAG_NONE);
  EXPECT_EQ(below.flags, ATS_COMP_FLAG_TEMP_BELOW_RANGE);
  EXPECT_EQ(above.flags, ATS_COMP_FLAG_TEMP_ABOVE_RANGE);
  EXPECT_EQ(below.temp_used_c, s.cal_min_c);
  EXPECT_EQ(above.temp_used_c, s.cal_max_c);
  EXPECT_EQ(below.accel_g, at_min.accel_g);  // evaluated at the bound, bit for bit
  EXPECT_EQ(above.accel_g, at_max.accel_g);
}

TEST(CReference, NonFiniteReadingsAreRefusedNotPropagated) {
  const ats_coeff_set c = parse_ok(encode(example_set()));
  ats_comp_result r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ats_coeff_compensate(&c, nan, 20.0, &r), ATS_COEFF_ERR_BAD_INPUT);
  EXPECT_EQ(ats_coeff_compensate(&c, 1.3, nan, &r), ATS_COEFF_ERR_BAD_INPUT);
  EXPECT_EQ(ats_coeff_compensate(&c, 1.3, -inf, &r), ATS_COEFF_ERR_BAD_INPUT);
  EXPECT_EQ(compensate(example_set(), inf, 20.0).error().code, CoeffErrorCode::bad_input);
}

TEST(CReference, ScaleFactorFallingToZeroIsAnErrorInBothImplementations) {
  // s_1 = −1/50 makes K1 = 0 at T_ref + 50 °C = 70 °C, inside the range.
  CoefficientSet s = example_set();
  s.scale = {-0.02};
  const ats_coeff_set c = parse_ok(encode(s));
  ats_comp_result r;
  EXPECT_EQ(ats_coeff_compensate(&c, 1.3, 70.0, &r), ATS_COEFF_ERR_SCALE_NOT_POSITIVE);
  EXPECT_EQ(compensate(s, 1.3, 70.0).error().code, CoeffErrorCode::scale_not_positive);
}

}  // namespace
}  // namespace ats::reports
