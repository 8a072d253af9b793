// coeff_export_test.cpp — JSON and C header export of a CoefficientSet; UTC timestamps.
#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_export.hpp"
#include "coeff_test_sets.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::reports {
namespace {

using testing::example_set;

TEST(CoeffJson, DocumentReadsBackToAnEqualSetBitForBit) {
  CoefficientSet s = example_set();
  s.bias_g[2] = 0.1 + 0.2;  // a value with no short decimal form
  s.fit_id = 0xFFFFFFFFFFFFFFF0ull;  // beyond 2^53: must survive as an integer
  const std::string text = to_json(s).dump();
  auto back = coefficient_set_from_json_text(text, "set.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back.value(), s);
}

TEST(CoeffJson, DocumentCarriesFormatNameVersionAndUtcTime) {
  const auto doc = to_json(example_set());
  EXPECT_EQ(doc["format"], "ats.coefficients");
  EXPECT_EQ(doc["format_version"], 1);
  EXPECT_EQ(doc["created_utc"], "2026-12-13T16:00:00Z");
  EXPECT_EQ(doc["bias_g"].size(), 4u);
}

TEST(CoeffJson, Format2DocumentCarriesItsFiveKeysAndFormat1RefusesThem) {
  const CoefficientSet s = testing::example_v2_set();
  const auto doc = to_json(s);
  EXPECT_EQ(doc["format_version"], 2);
  EXPECT_EQ(doc["tau_s"], 600.0);
  EXPECT_EQ(doc["rate_window_s"], 120.0);
  EXPECT_EQ(coefficient_set_from_json(doc, "v2.json").value(), s);
  auto as_v1 = doc;
  as_v1["format_version"] = 1;
  const auto r = coefficient_set_from_json(as_v1, "v1.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("unknown key"), std::string::npos) << r.error().message;
  auto missing = doc;
  missing.erase("rate_deadband_c_per_min");
  EXPECT_NE(coefficient_set_from_json(missing, "m.json").error().message.find("rate_deadband_c_per_min"),
            std::string::npos);
}

TEST(CoeffJson, MissingOrMistypedOrUnknownKeysAreNamedInTheError) {
  struct Case {
    const char* name;
    void (*edit)(nlohmann::json&);
    const char* must_mention;
    CoeffErrorCode code;
  };
  const Case cases[] = {
      {"missing k1_ref", [](nlohmann::json& d) { d.erase("k1_ref"); }, "\"k1_ref\"",
       CoeffErrorCode::bad_json},
      {"string t_ref", [](nlohmann::json& d) { d["t_ref_c"] = "20"; }, "\"t_ref_c\"",
       CoeffErrorCode::bad_json},
      {"bias element", [](nlohmann::json& d) { d["bias_g"][1] = nullptr; }, "\"bias_g\"[1]",
       CoeffErrorCode::bad_json},
      {"typo key", [](nlohmann::json& d) { d["scale_ppm"] = 1; }, "\"scale_ppm\"",
       CoeffErrorCode::bad_json},
      {"negative fit id", [](nlohmann::json& d) { d["fit_id"] = -1; }, "\"fit_id\"",
       CoeffErrorCode::bad_json},
      {"bad date", [](nlohmann::json& d) { d["created_utc"] = "2026-02-30T00:00:00Z"; },
       "\"created_utc\"", CoeffErrorCode::bad_json},
      {"other format", [](nlohmann::json& d) { d["format"] = "ats.plan"; }, "\"format\"",
       CoeffErrorCode::bad_json},
      {"version 3", [](nlohmann::json& d) { d["format_version"] = 3; }, "\"format_version\"",
       CoeffErrorCode::bad_json},
      {"serial too long", [](nlohmann::json& d) { d["device_serial"] = std::string(40, 'x'); },
       "device_serial", CoeffErrorCode::bad_string},
  };
  for (const Case& c : cases) {
    auto doc = to_json(example_set());
    c.edit(doc);
    auto r = coefficient_set_from_json(doc, "unit7.json");
    ASSERT_FALSE(r) << c.name;
    EXPECT_EQ(r.error().code, c.code) << c.name << ": " << r.error().message;
    EXPECT_NE(r.error().message.find(c.must_mention), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.rfind("unit7.json: ", 0), 0u) << r.error().message;
  }
}

TEST(CoeffJson, SyntaxErrorsNameTheBytePosition) {
  auto r = coefficient_set_from_json_text("{\"format\": ", "broken.json");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, CoeffErrorCode::bad_json);
  EXPECT_NE(r.error().message.find("broken.json: not valid JSON at byte"), std::string::npos)
      << r.error().message;
}

TEST(CoeffJson, UtcTextRoundTripsAndRejectsImpossibleTimes) {
  EXPECT_EQ(format_utc(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(format_utc(946684800), "2000-01-01T00:00:00Z");
  EXPECT_EQ(format_utc(951782400), "2000-02-29T00:00:00Z");  // leap day of a /400 year
  EXPECT_EQ(format_utc(-1), "1969-12-31T23:59:59Z");
  for (std::int64_t t : {0LL, 951782400LL, 1797177600LL, -86401LL, 4102444799LL}) {
    EXPECT_EQ(parse_utc(format_utc(t)), t) << t;
  }
  EXPECT_FALSE(parse_utc("2026-12-13T16:00:00"));   // no Z
  EXPECT_FALSE(parse_utc("2026-12-13 16:00:00Z"));  // no T
  EXPECT_FALSE(parse_utc("2026-13-01T00:00:00Z"));
  EXPECT_FALSE(parse_utc("2026-12-13T24:00:00Z"));
  EXPECT_FALSE(parse_utc("1900-02-29T00:00:00Z"));  // 1900 is not a leap year
}

TEST(CoeffCHeader, HeaderHoldsEveryFieldAndTheBlobBytes) {
  const CoefficientSet s = example_set();
  auto h = to_c_header(s);
  ASSERT_TRUE(h) << h.error().message;
  const std::string& t = h.value();
  EXPECT_NE(t.find("#define ATS_COEFF_DEVICE_SERIAL \"QA-2026-00417\""), std::string::npos);
  EXPECT_NE(t.find("#define ATS_COEFF_CAL_MIN_C (-40.0)"), std::string::npos);
  EXPECT_NE(t.find("#define ATS_COEFF_K1_REF 1.3125"), std::string::npos);
  EXPECT_NE(t.find("ats_coeff_bias_g[4] = {0.0012, 1.8e-05, (-4e-08), 2e-10}"), std::string::npos) << t;
  EXPECT_NE(t.find("#define ATS_COEFF_FIT_ID 4242ULL"), std::string::npos);
  const auto blob = encode_blob(s).value();
  EXPECT_NE(t.find("#define ATS_COEFF_BLOB_LEN " + std::to_string(blob.size()) + "u"), std::string::npos);
  char last[8];
  std::snprintf(last, sizeof last, "0x%02X\n}", blob.back());
  EXPECT_NE(t.find(last), std::string::npos) << "last blob byte";
  EXPECT_NE(t.find("#ifndef ATS_COEFF_QA_2026_00417_H"), std::string::npos);
}

TEST(CoeffCHeader, InvalidSetGivesTheEncoderErrorNotAHeader) {
  CoefficientSet s = example_set();
  s.k1_ref = std::nan("");
  auto h = to_c_header(s);
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, CoeffErrorCode::bad_value);
}

}  // namespace
}  // namespace ats::reports
