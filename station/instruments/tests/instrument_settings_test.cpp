// instrument_settings_test.cpp — the one table of allowed settings is what the drivers accept.
#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/instruments/serial_port.hpp"
#include "ats/station/rig/pty.hpp"

#include <gtest/gtest.h>

namespace instrument_settings_test {

using namespace ats::station;

TEST(InstrumentSettings, EveryBaudRateOfTheTableOpensAndOthersAreRefused) {
  PtyPair pty;
  ASSERT_TRUE(pty.open());
  for (const int baud : kSerialBaudRates) {
    SerialPort port;
    const auto s = port.open(pty.slave_path(), SerialSettings{baud});
    EXPECT_TRUE(s) << baud << ": " << (s ? "" : s.error().message);
  }
  for (const int baud : {0, 1199, 12345, 460800, 921600}) {
    SerialPort port;
    const auto s = port.open(pty.slave_path(), SerialSettings{baud});
    ASSERT_FALSE(s) << baud;
    EXPECT_NE(s.error().message.find("unsupported baud rate"), std::string::npos) << s.error().message;
  }
}

TEST(InstrumentSettings, TheScannerAcceptsExactlyTheIntegrationTimesOfTheTable) {
  ScanConfig c;
  c.volts_channels = {101, 240, 340};
  for (const double nplc : kScannerNplcChoices) {
    c.nplc = nplc;
    EXPECT_TRUE(validate(c)) << nplc;
  }
  for (const double nplc : {0.0, 0.5, 5.0, 50.0, 1000.0}) {
    c.nplc = nplc;
    const auto s = validate(c);
    ASSERT_FALSE(s) << nplc;
    EXPECT_NE(s.error().message.find("expected 0.02, 0.2, 1, 2, 10, 20, 100 or 200"), std::string::npos)
        << s.error().message;
  }
}

TEST(InstrumentSettings, ChannelsAreSlotTimesHundredPlusOneToForty) {
  for (const int ch : {101, 140, 201, 240, 301, 340}) EXPECT_TRUE(scanner_channel_exists(ch)) << ch;
  for (const int ch : {0, 100, 141, 150, 200, 241, 341, 401, 9999, -101}) EXPECT_FALSE(scanner_channel_exists(ch)) << ch;
  EXPECT_EQ(scanner_channels_text(), "101…140, 201…240 or 301…340");
}

TEST(InstrumentSettings, ADecimalWrittenInAPlanIsTheTablesSetting) {
  EXPECT_TRUE(scanner_nplc_allowed(0.2));
  EXPECT_TRUE(scanner_nplc_allowed(0.1 + 0.1));  // 0.2000000000000000111 vs 0.2: same setting
  EXPECT_FALSE(scanner_nplc_allowed(0.2001));
}

}  // namespace instrument_settings_test
