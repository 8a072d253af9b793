// serial_port_test.cpp — termios line I/O against the master side of a pty.
#include "ats/station/rig/pty.hpp"
#include "ats/station/instruments/serial_port.hpp"
#include "ats/test/pty_lines.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <unistd.h>

namespace ats::station {
namespace serial_port_test {

constexpr int kReplyTimeoutMs = 2000;  // generous on a shared machine; data is already there
constexpr int kShortTimeoutMs = 50;    // for waits that must time out

void master_write(const PtyPair& pty, const std::string& bytes) {
  ASSERT_EQ(::write(pty.master_fd(), bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
}

std::string master_read_line(const PtyPair& pty) { return test::read_master_line(pty.master_fd()); }

/// A SerialPort open (default settings) on the slave side of a fresh pty; the test
/// writes and reads the master side.
class SerialPortOnPty : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(pty_.open());
    ASSERT_TRUE(port_.open(pty_.slave_path(), {}));
  }

  PtyPair pty_;
  SerialPort port_;
};

TEST(SerialPort, WritesLinesTerminatedByNewline) {
  PtyPair pty;
  ASSERT_TRUE(pty.open());
  SerialPort port;
  ASSERT_TRUE(port.open(pty.slave_path(), {19200, Parity::even, 7, 2}));
  ASSERT_TRUE(port.write_line("*IDN?"));
  EXPECT_EQ(master_read_line(pty), "*IDN?\n");
}

TEST_F(SerialPortOnPty, ReadsLinesSplitAcrossWritesAndStripsCarriageReturn) {
  master_write(pty_, "+1.0E+00,");
  master_write(pty_, "+2.0E+00\r\nsecond\n");
  auto first = port_.read_line(kReplyTimeoutMs);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first.value(), "+1.0E+00,+2.0E+00");
  auto second = port_.read_line(kReplyTimeoutMs);
  ASSERT_TRUE(second);
  EXPECT_EQ(second.value(), "second");
}

TEST_F(SerialPortOnPty, TimeoutIsRetryableAndQuotesPartialText) {
  master_write(pty_, "+1.23");
  auto r = port_.read_line(kShortTimeoutMs);
  ASSERT_FALSE(r);
  EXPECT_EQ(kind_of(r), thermal::OutcomeKind::retryable);
  EXPECT_NE(r.error().message.find(pty_.slave_path()), std::string::npos);
  EXPECT_NE(r.error().message.find("+1.23"), std::string::npos) << r.error().message;
}

TEST_F(SerialPortOnPty, DiscardInputDropsALateReply) {
  master_write(pty_, "stale\n");
  ::usleep(20000);  // let the bytes cross the pty before discarding
  port_.discard_input();
  master_write(pty_, "fresh\n");
  auto r = port_.read_line(kReplyTimeoutMs);
  ASSERT_TRUE(r);
  EXPECT_EQ(r.value(), "fresh");
}

TEST(SerialPort, MissingDeviceIsFatalAndNamesPathAndErrno) {
  SerialPort port;
  auto s = port.open("/nonexistent/ttyATS0", {});
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), thermal::OutcomeKind::fatal);
  EXPECT_NE(s.error().message.find("/nonexistent/ttyATS0"), std::string::npos);
  EXPECT_NE(s.error().message.find("No such file"), std::string::npos) << s.error().message;
}

TEST(SerialPort, NonTtyAndUnsupportedSettingsAreFatal) {
  SerialPort port;
  auto not_tty = port.open("/dev/null", {});
  ASSERT_FALSE(not_tty);
  EXPECT_NE(not_tty.error().message.find("/dev/null"), std::string::npos);
  PtyPair pty;
  ASSERT_TRUE(pty.open());
  auto baud = port.open(pty.slave_path(), {12345, Parity::none, 8, 1});
  ASSERT_FALSE(baud);
  EXPECT_NE(baud.error().message.find("12345"), std::string::npos);
  EXPECT_FALSE(port.open(pty.slave_path(), {9600, Parity::none, 9, 1}));
  EXPECT_FALSE(port.open(pty.slave_path(), {9600, Parity::none, 8, 3}));
}

TEST(SerialPort, ClosedPortReadsAndWritesAreFatal) {
  SerialPort port;
  EXPECT_EQ(kind_of(port.write_line("x")), thermal::OutcomeKind::fatal);
  EXPECT_EQ(kind_of(port.read_line(kShortTimeoutMs)), thermal::OutcomeKind::fatal);
}

TEST_F(SerialPortOnPty, EmbeddedNewlineIsAProgrammerError) {
  EXPECT_THROW((void)port_.write_line("a\nb"), std::invalid_argument);
}

TEST(SerialPort, MovingTransfersOwnershipOfTheLine) {
  PtyPair pty;
  ASSERT_TRUE(pty.open());
  SerialPort a;
  ASSERT_TRUE(a.open(pty.slave_path(), {}));
  SerialPort b = std::move(a);
  EXPECT_FALSE(a.is_open());  // NOLINT(bugprone-use-after-move): checking the moved-from state is the point
  ASSERT_TRUE(b.is_open());
  ASSERT_TRUE(b.write_line("moved"));
  EXPECT_EQ(master_read_line(pty), "moved\n");
}

TEST(SerialSettings, DescribeUsesTheUsualNotation) {
  EXPECT_EQ(describe({9600, Parity::none, 8, 1}), "9600 8N1");
  EXPECT_EQ(describe({19200, Parity::even, 7, 2}), "19200 7E2");
}

}  // namespace serial_port_test
}  // namespace ats::station
