// scanner_scpi_text_test.cpp — SCPI text helpers used by the scanner and positioner.
#include "ats/station/instruments/scpi.hpp"

#include <gtest/gtest.h>

namespace ats::station::scpi {
namespace {

TEST(ScpiHeader, ShortAndLongFormsMatchInAnyCaseWithOptionalNodes) {
  const char* pattern = "[SENSe:]VOLTage[:DC]:NPLCycles";
  EXPECT_TRUE(header_matches("SENS:VOLT:DC:NPLC", pattern));
  EXPECT_TRUE(header_matches("volt:nplc", pattern));
  EXPECT_TRUE(header_matches(":SENSE:VOLTAGE:DC:NPLCYCLES", pattern));
  EXPECT_FALSE(header_matches("SENS:VOL:DC:NPLC", pattern)) << "neither short nor long form";
  EXPECT_FALSE(header_matches("SENS:VOLT:DC", pattern));
  EXPECT_FALSE(header_matches("SENS:VOLT:DC:NPLC:EXTRA", pattern));
  EXPECT_TRUE(header_matches("*idn", "*IDN"));
}

TEST(ScpiCommand, QueryFlagAndArgumentsAreSplitOff) {
  const auto c = parse_command("  CONF:VOLT:DC 10,DEF,(@101:108)\r");
  EXPECT_EQ(c.header, "CONF:VOLT:DC");
  EXPECT_FALSE(c.query);
  EXPECT_EQ(c.args, "10,DEF,(@101:108)");
  const auto q = parse_command("READ?");
  EXPECT_TRUE(q.query);
  EXPECT_EQ(q.header, "READ");
}

TEST(ScpiChannelList, FormattingSortsDeduplicatesAndCompressesRuns) {
  EXPECT_EQ(format_channel_list({105, 101, 102, 103, 103, 110}), "(@101:103,105,110)");
  EXPECT_EQ(format_channel_list({}), "(@)");
}

TEST(ScpiChannelList, ParsingUndoesFormatting) {
  const std::vector<int> channels = {101, 102, 103, 105, 110, 111, 201};
  auto parsed = parse_channel_list(format_channel_list(channels));
  ASSERT_TRUE(parsed) << parsed.error().message;
  EXPECT_EQ(parsed.value(), channels);
}

TEST(ScpiChannelList, MalformedListsAreFatalErrorsQuotingTheText) {
  for (const char* bad : {"101:108", "(@108:101)", "(@1a1)", "(@101::103)", "(@101:99999)"}) {
    auto r = parse_channel_list(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(kind_of(r), thermal::OutcomeKind::fatal);
    EXPECT_NE(r.error().message.find(bad), std::string::npos) << r.error().message;
  }
}

TEST(ScpiNumber, OnlyDecimalNumbersAreAccepted) {
  EXPECT_DOUBLE_EQ(*parse_number("+1.234567E+00"), 1.234567);
  EXPECT_DOUBLE_EQ(*parse_number(" -.5 "), -0.5);
  EXPECT_DOUBLE_EQ(*parse_number("10"), 10.0);
  for (const char* bad : {"", "inf", "nan", "0x10", "1.0V", "1,0", "--1"}) EXPECT_FALSE(parse_number(bad)) << bad;
}

TEST(ScpiReadings, SevenSignificantDigitsRoundTripWithinTheStatedResolution) {
  for (double v : {1.23456789, -0.000987654321, 9.9999996, 12.0, 3.14159e-7}) {
    const auto back = parse_number(format_reading(v));
    ASSERT_TRUE(back);
    EXPECT_LE(std::abs(*back - v), std::abs(v) * kReadingRelativeResolution) << format_reading(v);
  }
}

TEST(ScpiReadings, WrongCountOrNonNumberIsRetryableAndKeepsTheRawReply) {
  auto short_list = parse_readings("+1.0E+00,+2.0E+00", 3);
  ASSERT_FALSE(short_list);
  EXPECT_EQ(kind_of(short_list), thermal::OutcomeKind::retryable);
  EXPECT_NE(short_list.error().message.find("+1.0E+00,+2.0E+00"), std::string::npos);
  auto garbage = parse_readings("+1.0E+00,#@!", 2);
  ASSERT_FALSE(garbage);
  EXPECT_NE(garbage.error().message.find("#@!"), std::string::npos);
  auto ok = parse_readings("+1.0E+00, -2.5E-03", 2);
  ASSERT_TRUE(ok);
  EXPECT_DOUBLE_EQ(ok.value()[1], -2.5e-3);
}

TEST(ScpiErrorQueue, RepliesParseAndFormatBothWays) {
  const auto e = parse_queue_error("-222,\"Data out of range\"");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, -222);
  EXPECT_EQ(e->text, "Data out of range");
  EXPECT_EQ(format_queue_error({0, "No error"}), "+0,\"No error\"");
  EXPECT_FALSE(parse_queue_error("garbage"));
  EXPECT_FALSE(parse_queue_error("-1.5,\"x\""));
  // tests/fuzz/findings/scpi/queue_error_code_beyond_int: a code no int holds was cast (undefined).
  EXPECT_FALSE(parse_queue_error("-8021111111111111111112,\"u\""));
  EXPECT_FALSE(parse_queue_error("+32768,\"x\""));
  ASSERT_TRUE(parse_queue_error("-32768,\"x\""));
  EXPECT_EQ(parse_queue_error("-32768,\"x\"")->code, kMinQueueErrorCode);
}

TEST(ScpiReplies, AnIdentityOfFourFieldsPassesAnyOtherIsFatalNamingTheInstrumentAndTheReply) {
  EXPECT_TRUE(check_identity("scanner", "scpi:/dev/ttyUSB0", "Keysight Technologies,DAQ970A,MY59001234,A.03.02"));
  for (const char* reply : {"DAQ970A", "a,b,c", "a,b,c,d,e", ""}) {
    const auto s = check_identity("positioner", "scpi:/dev/ttyUSB1", reply);
    ASSERT_FALSE(s) << reply;
    EXPECT_EQ(kind_of(s), thermal::OutcomeKind::fatal) << reply;
    EXPECT_EQ(s.error().message, "positioner scpi:/dev/ttyUSB1: *IDN? reply \"" + std::string(reply) +
                                     "\" is not \"maker,model,serial,firmware\"");
  }
}

TEST(ScpiReplies, AnUnexpectedReplyIsRetryableAndQuotedPrintable) {
  const thermal::Status e = unexpected_reply("positioner", "scpi:tcp://10.0.0.9:5025", "POS:SETT?", "2\r\x01", "is not 0 or 1");
  EXPECT_EQ(kind_of(e), thermal::OutcomeKind::retryable);
  EXPECT_EQ(e.error().message, "positioner scpi:tcp://10.0.0.9:5025: POS:SETT? reply \"2\\r\\x01\" is not 0 or 1");
}

}  // namespace
}  // namespace ats::station::scpi
