// espec_codec_test.cpp — ESPEC reply text as controllers and other tools write it
// (sign, leading zeros, spaces, "OK:" with or without a space, "NA:" refusals),
// and the commands the driver sends.
#include "ats/thermal/espec_codec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace espec_codec_test {

using ::testing::HasSubstr;
using namespace ats::thermal;

// Decimal text parses to the nearest double: compared exactly except for this.
constexpr double kParseTolC = 1e-12;

TEST(EspecCodec, NumbersAreReadWithSignLeadingZerosSpacesAndTheSetpointPrefix) {
  EXPECT_NEAR(parse_espec_number("25.0", "f").value(), 25.0, kParseTolC);
  EXPECT_NEAR(parse_espec_number("+025.00", "f").value(), 25.0, kParseTolC);
  EXPECT_NEAR(parse_espec_number(" -5 ", "f").value(), -5.0, kParseTolC);
  EXPECT_NEAR(parse_espec_number("S23.5", "f", true).value(), 23.5, kParseTolC);
  for (const char* bad : {"", " ", "nan", "inf", "-", ".", "25.0C", "0x10", "S23.5", "2-5", "+-5"})
    EXPECT_FALSE(parse_espec_number(bad, "TEMP? PV")) << bad;
  EXPECT_EQ(parse_espec_number("25.0C", "TEMP? PV").error().message, "TEMP? PV: expected a number, got \"25.0C\"");
}

TEST(EspecCodec, TempReplyGivesPvSpAndTheLimitsInOrder) {
  const auto t = parse_temp_reply("+023.40,+025.00,+180.00,-070.00").value();
  EXPECT_NEAR(t.pv_c, 23.4, kParseTolC);
  EXPECT_NEAR(t.sp_c, 25.0, kParseTolC);
  EXPECT_NEAR(t.upper_c, 180.0, kParseTolC);
  EXPECT_NEAR(t.lower_c, -70.0, kParseTolC);
  EXPECT_NEAR(parse_temp_reply("23.4, S25.0, 180.0, -70.0").value().sp_c, 25.0, kParseTolC);
  EXPECT_THAT(parse_temp_reply("23.4,25.0,180.0").error().message, HasSubstr("expected \"PV,SP,upper,lower\""));
  EXPECT_THAT(parse_temp_reply("23.4,25.0,hot,-70").error().message, HasSubstr("TEMP? upper limit"));
}

TEST(EspecCodec, NotReadyIsRetryableAndEveryOtherRefusalFatal) {
  const auto busy = parse_temp_reply("NA:DATA NOT READY");
  ASSERT_FALSE(busy);
  EXPECT_EQ(busy.error().kind, OutcomeKind::retryable);
  EXPECT_EQ(kind_of(check_set_reply("NA: DATA NOT READY", "TEMP, S25.0")), OutcomeKind::retryable);
  const auto range = check_set_reply("NA:DATA OUT OF RANGE", "TEMP, S250.0");
  ASSERT_FALSE(range);
  EXPECT_EQ(range.error().kind, OutcomeKind::fatal);
  EXPECT_EQ(range.error().message, "TEMP, S250.0: the controller refused (\"NA:DATA OUT OF RANGE\")");
  EXPECT_TRUE(check_set_reply("OK: TEMP, S25.0", "TEMP, S25.0"));
  EXPECT_TRUE(check_set_reply("OK:TEMP,S25.0", "TEMP, S25.0"));
  EXPECT_THAT(check_set_reply("25.0", "TEMP, S25.0").error().message, HasSubstr("unexpected reply \"25.0\""));
}

TEST(EspecCodec, MonitorReplyWithAndWithoutHumidity) {
  const auto m = parse_mon_reply("23.4,,STANDBY,0").value();
  EXPECT_NEAR(m.temp_c, 23.4, kParseTolC);
  EXPECT_FALSE(m.humidity_pct);
  EXPECT_EQ(m.mode, "STANDBY");
  EXPECT_EQ(m.alarm_count, 0);
  const auto h = parse_mon_reply("+023.40, 45.0, CONSTANT, 2").value();
  EXPECT_NEAR(*h.humidity_pct, 45.0, kParseTolC);
  EXPECT_EQ(h.mode, "CONSTANT");
  EXPECT_EQ(h.alarm_count, 2);
  EXPECT_FALSE(parse_mon_reply("23.4,,standby,0"));
  EXPECT_FALSE(parse_mon_reply("23.4,,STANDBY,-1"));
  EXPECT_FALSE(parse_mon_reply("23.4,,STANDBY,1.5"));
  EXPECT_EQ(parse_mode_reply("RUN 1").value(), "RUN");
}

TEST(EspecCodec, CommandsCarryTheProtocolsDecimals) {
  EXPECT_EQ(temp_set_command(23.0, 1), "TEMP, S23.0");
  EXPECT_EQ(temp_set_command(-40.25, 2), "TEMP, S-40.25");
  EXPECT_EQ(temp_set_command(23.04, 1), "TEMP, S23.0");
  EXPECT_EQ(mode_set_command("CONSTANT"), "MODE, CONSTANT");
  EXPECT_THROW((void)temp_set_command(NAN, 1), std::invalid_argument);
}

}  // namespace espec_codec_test
