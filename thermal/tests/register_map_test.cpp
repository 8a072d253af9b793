// register_map_test.cpp — map files load, bad files are refused with file/line/key, values round-trip.
#include "ats/thermal/register_map.hpp"
#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/test/text_edit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace ats::thermal {
namespace {

const char* kMinimalMap = R"(
[controller]
model = "Test"
source = "test"
verified = false

[pv]
address = 10
encoding = "int16"
decimals = 1
access = "read_only"
units = "degC"

[setpoint]
address = 11
encoding = "int16"
decimals = 1
access = "read_write"
units = "degC"

[run]
address = 12
encoding = "uint16"
access = "read_write"
units = "none"
run_value = 1
stop_value = 0
)";

Result<RegisterMap> parse_with(const std::string& replace_from, const std::string& replace_to) {
  return parse_register_map(test::replace_once(kMinimalMap, replace_from, replace_to), "test.toml");
}

TEST(RegisterMapFiles, EveryShippedMapLoadsAndCitesItsSource) {
  const auto names = builtin_register_map_names();
  for (const char* required : {"watlow-f4", "watlow-f4t", "eurotherm-3200", "csz-ezt570i", "generic"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  for (const auto& n : names) {
    auto m = load_register_map(builtin_register_map_dir() + "/" + n + ".toml");
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m.value().name, n);
    EXPECT_FALSE(m.value().source.empty()) << n;
    EXPECT_FALSE(m.value().verified) << n << ": shipped maps are unverified until checked on hardware";
  }
}

TEST(RegisterMapFiles, WatlowF4UsesSigned16BitTenthsAtPv100Sp300) {
  auto m = load_register_map(builtin_register_map_dir() + "/watlow-f4.toml").value();
  EXPECT_EQ(m.pv.address, 100);
  EXPECT_EQ(m.setpoint.address, 300);
  EXPECT_EQ(m.pv.encoding, Encoding::int16);
  EXPECT_DOUBLE_EQ(m.pv.scale, 0.1);
}

TEST(RegisterMapFiles, WatlowF4tUsesTwoRegisterFloats) {
  auto m = load_register_map(builtin_register_map_dir() + "/watlow-f4t.toml").value();
  EXPECT_EQ(m.pv.address, 2820);
  EXPECT_EQ(m.setpoint.address, 2782);
  EXPECT_EQ(m.run.reg.address, 2730);
  EXPECT_EQ(m.pv.encoding, Encoding::float32);
  EXPECT_EQ(m.pv.word_count(), 2);
}

/// One bad edit of kMinimalMap: the map is refused (fatal) with a message holding `names`.
struct BadMapEdit {
  const char* test_name;
  const char* replace_from;
  const char* replace_to;
  const char* names;  ///< a piece of the message that says what is wrong and where
};

class RegisterMapBadEdit : public ::testing::TestWithParam<BadMapEdit> {};

TEST_P(RegisterMapBadEdit, RefusesTheMapNamingWhatIsWrong) {
  const BadMapEdit& e = GetParam();
  auto r = parse_with(e.replace_from, e.replace_to);
  ASSERT_FALSE(r);
  EXPECT_EQ(kind_of(r), OutcomeKind::fatal);
  EXPECT_NE(r.error().message.find(e.names), std::string::npos) << r.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Parsing, RegisterMapBadEdit,
    ::testing::Values(
        BadMapEdit{"UnknownKeyIsAnErrorNamingFileLineAndKey", "decimals = 1\naccess = \"read_only\"",
                   "decimals = 1\ncolour = \"red\"\naccess = \"read_only\"", "test.toml:11: pv.colour: unknown key"},
        BadMapEdit{"MissingRequiredTableIsNamed", "[setpoint]", "[setpoint_typo]", "setpoint_typo"},
        BadMapEdit{"BadEncodingWordListsTheAlternatives", "encoding = \"int16\"\ndecimals = 1\naccess = \"read_only\"",
                   "encoding = \"int17\"\ndecimals = 1\naccess = \"read_only\"",
                   "pv.encoding: expected \"int16\" | \"uint16\""},
        BadMapEdit{"FloatWithoutWordOrderIsRefused", "encoding = \"int16\"\ndecimals = 1\naccess = \"read_only\"",
                   "encoding = \"float32\"\naccess = \"read_only\"", "pv.word_order: missing"},
        BadMapEdit{"OverlappingRegistersAreRefused", "address = 11", "address = 10", "overlaps pv"},
        BadMapEdit{"RegistersInsideTheSimulatorControlBlockAreRefused", "address = 12", "address = 9004",
                   "simulator control block"},
        BadMapEdit{"ReadOnlySetpointIsRefused", "access = \"read_write\"\nunits = \"degC\"",
                   "access = \"read_only\"\nunits = \"degC\"", "setpoint.access"}),
    [](const ::testing::TestParamInfo<BadMapEdit>& info) { return std::string(info.param.test_name); });

TEST(RegisterMapParsing, TomlSyntaxErrorNamesTheLine) {
  auto r = parse_register_map("[controller]\nmodel = \n", "broken.toml");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("broken.toml:2"), std::string::npos) << r.error().message;
}

TEST(RegisterMapLookup, BareNameResolvesToTheShippedMap) {
  auto p = find_register_map("watlow-f4", "/nonexistent");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p.value(), builtin_register_map_dir() + "/watlow-f4.toml");
}

TEST(RegisterMapLookup, RelativePathIsTakenFromThePlanDirectory) {
  const auto dir = std::filesystem::temp_directory_path() / "ats-regmap-lookup";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "mine.toml") << kMinimalMap;
  auto p = find_register_map("mine.toml", dir.string());
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_TRUE(load_register_map(p.value()));
  std::filesystem::remove_all(dir);
}

TEST(RegisterMapLookup, UnknownNameListsTheShippedMaps) {
  auto p = find_register_map("watlow-f5", "/tmp");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("watlow-f4t"), std::string::npos) << p.error().message;
}

TEST(RegisterMapReads, AdjacentRegistersOfOneTypeShareOneTransaction) {
  auto m = parse_register_map(kMinimalMap, "t.toml").value();
  const auto blocks = plan_reads(m);
  ASSERT_EQ(blocks.size(), 1u);
  EXPECT_EQ(blocks[0].address, 10);
  EXPECT_EQ(blocks[0].count, 3);
}

// --- codec ------------------------------------------------------------------

RegisterSpec spec_of(Encoding e, WordOrder o = WordOrder::big, double scale = 1.0, Units u = Units::deg_c) {
  RegisterSpec s;
  s.name = "x";
  s.encoding = e;
  s.word_order = o;
  s.scale = scale;
  s.units = u;
  return s;
}

TEST(RegisterCodec, Int16TenthsRoundTripNegativeTemperatures) {
  const auto s = spec_of(Encoding::int16, WordOrder::big, 0.1);
  auto w = encode_value(s, -40.3).value();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(static_cast<std::int16_t>(w[0]), -403);
  constexpr double kTenthsTolC = 1e-9;  // -403 · 0.1 differs from -40.3 only by double rounding
  EXPECT_NEAR(decode_value(s, w.data()), -40.3, kTenthsTolC);
}

TEST(RegisterCodec, Int16OutOfRangeIsFatal) {
  const auto s = spec_of(Encoding::int16, WordOrder::big, 0.1);
  auto w = encode_value(s, 4000.0);  // 40000 tenths > 32767
  ASSERT_FALSE(w);
  EXPECT_EQ(kind_of(w), OutcomeKind::fatal);
}

TEST(RegisterCodec, FloatBigWordOrderPutsHighWordFirst) {
  const auto s = spec_of(Encoding::float32, WordOrder::big);
  auto w = encode_value(s, 1.0).value();  // 1.0f = 0x3F800000
  EXPECT_EQ(w[0], 0x3F80);
  EXPECT_EQ(w[1], 0x0000);
  EXPECT_EQ(decode_value(s, w.data()), 1.0);
}

TEST(RegisterCodec, FloatLittleWordOrderPutsLowWordFirst) {
  const auto s = spec_of(Encoding::float32, WordOrder::little);
  auto w = encode_value(s, 1.0).value();
  EXPECT_EQ(w[0], 0x0000);
  EXPECT_EQ(w[1], 0x3F80);
  EXPECT_EQ(decode_value(s, w.data()), 1.0);
}

TEST(RegisterCodec, FloatsRepresentableInSinglePrecisionRoundTripExactlyInBothOrders) {
  for (auto order : {WordOrder::big, WordOrder::little}) {
    const auto s = spec_of(Encoding::float32, order);
    for (double v : {-40.25, 0.0, 23.5, 70.125, 1e-3f * 1.0, 123456.0}) {
      const double vf = static_cast<float>(v);
      EXPECT_EQ(decode_value(s, encode_value(s, vf).value().data()), vf);
    }
  }
}

TEST(RegisterCodec, FahrenheitRegistersAreConvertedToCelsius) {
  const auto s = spec_of(Encoding::int16, WordOrder::big, 0.1, Units::deg_f);
  auto w = encode_value(s, 100.0).value();  // 212.0 °F
  EXPECT_EQ(static_cast<std::int16_t>(w[0]), 2120);
  constexpr double kConversionTolC = 1e-9;  // double rounding of ·9/5 and back
  EXPECT_NEAR(decode_value(s, w.data()), 100.0, kConversionTolC);
}

TEST(RegisterCodec, Uint32WordOrderIsHonoured) {
  const auto s = spec_of(Encoding::uint32, WordOrder::little, 1.0, Units::none);
  auto w = encode_raw(s, 0x12345678).value();
  EXPECT_EQ(w[0], 0x5678);
  EXPECT_EQ(w[1], 0x1234);
  EXPECT_EQ(decode_raw(s, w.data()), 0x12345678);
}

}  // namespace
}  // namespace ats::thermal
