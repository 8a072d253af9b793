// coeff_blob_test.cpp — C++ blob encoder/decoder: round trip, layout and bad input.
#include "ats/reports/coeff_blob.hpp"
#include "coeff_mutations.hpp"
#include "coeff_test_sets.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <string_view>

namespace ats::reports {
namespace {

using testing::Bytes;
using testing::example_set;

TEST(CoeffBlob, Crc32MatchesTheStandardCheckValue) {
  // GIVEN the CRC catalogue check input "123456789" THEN CRC-32/ISO-HDLC is 0xCBF43926.
  constexpr std::string_view kCheck = "123456789";
  const Bytes b(kCheck.begin(), kCheck.end());
  EXPECT_EQ(crc32_ieee(b), 0xCBF43926u);
}

TEST(CoeffBlob, EncodedSetDecodesToAnEqualSetBitForBit) {
  const CoefficientSet set = example_set();
  auto blob = encode_blob(set);
  ASSERT_TRUE(blob) << blob.error().message;
  EXPECT_EQ(blob.value().size(), blob_size_bytes(set.bias_g.size(), set.scale.size()));
  auto back = decode_blob(blob.value());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back.value(), set);  // operator== on doubles: bit-exact values
}

TEST(CoeffBlob, HeaderFieldsSitAtTheDocumentedOffsetsInLittleEndian) {
  auto blob = encode_blob(example_set());
  ASSERT_TRUE(blob);
  const Bytes& b = blob.value();
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "ATSC");
  EXPECT_EQ(b[4], 1);  // version 1, low byte first
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[6], 4);  // n_bias
  EXPECT_EQ(b[7], 3);  // n_scale
  EXPECT_EQ(b[8] | (b[9] << 8), static_cast<int>(b.size()));
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&b[16])), "QA-2026-00417");
  EXPECT_EQ(b[136] | (b[137] << 8), 4242);  // fit_id
  // T_ref = 20.0 = 0x4034000000000000: the exponent byte is last.
  EXPECT_EQ(b[152 + 7], 0x40);
  EXPECT_EQ(b[152 + 6], 0x34);
}

TEST(CoeffBlob, SetWithOnlyAConstantBiasAndNoScaleTermsRoundTrips) {
  CoefficientSet set = example_set();
  set.bias_g = {-0.5e-3};
  set.scale.clear();
  auto blob = encode_blob(set);
  ASSERT_TRUE(blob);
  EXPECT_EQ(blob.value().size(), blob_size_bytes(1, 0));
  auto back = decode_blob(blob.value());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back.value(), set);
}

TEST(CoeffBlob, EveryDamagedBlobIsRejectedWithItsReason) {
  auto good = encode_blob(example_set());
  ASSERT_TRUE(good);
  for (const auto& m : testing::blob_mutations()) {
    Bytes b = good.value();
    m.apply(b);
    auto r = decode_blob(b);
    ASSERT_FALSE(r) << m.name << " was accepted";
    EXPECT_EQ(r.error().code, m.expected) << m.name << ": " << r.error().message;
    EXPECT_FALSE(r.error().message.empty()) << m.name;
  }
}

TEST(CoeffBlob, AnySingleByteCorruptionIsDetected) {
  auto good = encode_blob(example_set());
  ASSERT_TRUE(good);
  for (std::size_t i = 0; i < good.value().size(); ++i) {
    Bytes b = good.value();
    b[i] ^= 0xA5;
    EXPECT_FALSE(decode_blob(b)) << "corruption at offset " << i << " accepted";
  }
}

TEST(CoeffBlob, EveryTruncationIsRejectedAsTooShortOrTruncated) {
  auto good = encode_blob(example_set());
  ASSERT_TRUE(good);
  for (std::size_t n = 0; n < good.value().size(); ++n) {
    Bytes b(good.value().begin(), good.value().begin() + static_cast<std::ptrdiff_t>(n));
    auto r = decode_blob(b);
    ASSERT_FALSE(r) << n;
    EXPECT_TRUE(r.error().code == CoeffErrorCode::too_short ||
                r.error().code == CoeffErrorCode::truncated)
        << n << ": " << r.error().message;
  }
}

TEST(CoeffBlob, WrongVersionMessageNamesTheVersionFound) {
  auto good = encode_blob(example_set());
  ASSERT_TRUE(good);
  Bytes b = good.value();
  b[4] = 7;
  testing::fix_crc(b);
  auto r = decode_blob(b);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("format version 7"), std::string::npos) << r.error().message;
}

TEST(CoeffBlob, Format2PutsTauHysteresisAndTheRateEstimateBeforeTheCoefficients) {
  const CoefficientSet set = testing::example_v2_set();
  auto blob = encode_blob(set);
  ASSERT_TRUE(blob) << blob.error().message;
  const Bytes& b = blob.value();
  EXPECT_EQ(b[4], 2);
  EXPECT_EQ(b.size(), blob_size_bytes(4, 3, kFormatV2));
  EXPECT_EQ(b.size(), 228u + 8u * 7u);  // docs/coefficients.md: 228 + 8·(n_bias + n_scale)
  auto f64_at = [&](std::size_t off) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[off + i]) << (8 * i);
    return std::bit_cast<double>(v);
  };
  EXPECT_EQ(f64_at(184), set.tau_s);
  EXPECT_EQ(f64_at(192), set.hysteresis_g);
  EXPECT_EQ(f64_at(208), set.rate_window_s);
  EXPECT_EQ(f64_at(224), set.bias_g[0]);  // b_0 after the 40-byte format-2 block
  EXPECT_EQ(decode_blob(b).value(), set);
}

TEST(CoeffBlob, Format1CannotCarryFormat2TermsAndFormat2NeedsARateWindow) {
  CoefficientSet v1 = example_set();
  v1.hysteresis_g = 5e-6;  // a format-1 set with h: the blob would silently drop it
  auto r = encode_blob(v1);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("hysteresis_g: blob format 1 cannot carry it"), std::string::npos)
      << r.error().message;
  CoefficientSet v2 = testing::example_v2_set();
  v2.rate_window_s = 0.0;
  EXPECT_EQ(encode_blob(v2).error().code, CoeffErrorCode::bad_value);
  v2 = testing::example_v2_set();
  v2.format_version = 3;
  EXPECT_EQ(encode_blob(v2).error().code, CoeffErrorCode::unsupported_version);
  EXPECT_EQ(encode_blob(as_format_1(testing::example_v2_set())).value(), encode_blob(example_set()).value());
}

TEST(CoeffBlob, EncoderRefusesSetsTheFormatCannotHold) {
  struct Case {
    const char* name;
    void (*edit)(CoefficientSet&);
    CoeffErrorCode expected;
  };
  const Case cases[] = {
      {"serial_32_chars", [](CoefficientSet& s) { s.device_serial = std::string(32, 'S'); },
       CoeffErrorCode::bad_string},
      {"serial_empty", [](CoefficientSet& s) { s.device_serial.clear(); }, CoeffErrorCode::bad_string},
      {"unit_non_ascii", [](CoefficientSet& s) { s.output_unit = "\xC2\xB5" "A"; },
       CoeffErrorCode::bad_string},
      {"no_bias", [](CoefficientSet& s) { s.bias_g.clear(); }, CoeffErrorCode::bad_order},
      {"nine_scale", [](CoefficientSet& s) { s.scale.assign(9, 0.0); }, CoeffErrorCode::bad_order},
      {"k1_zero", [](CoefficientSet& s) { s.k1_ref = 0.0; }, CoeffErrorCode::bad_value},
      {"nan_scale", [](CoefficientSet& s) { s.scale[1] = std::nan(""); }, CoeffErrorCode::bad_value},
      {"empty_range", [](CoefficientSet& s) { s.cal_max_c = s.cal_min_c; }, CoeffErrorCode::bad_value},
  };
  for (const Case& c : cases) {
    CoefficientSet s = example_set();
    c.edit(s);
    auto r = encode_blob(s);
    ASSERT_FALSE(r) << c.name;
    EXPECT_EQ(r.error().code, c.expected) << c.name << ": " << r.error().message;
  }
}

}  // namespace
}  // namespace ats::reports
