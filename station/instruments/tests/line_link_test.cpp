// line_link_test.cpp — the serial LineLink: endpoint text, line endings, replies.
#include "ats/station/instruments/line_link.hpp"
#include "ats/station/rig/pty.hpp"
#include "ats/test/pty_lines.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

namespace ats::station {
namespace line_link_test {

constexpr int kReplyTimeoutMs = 2000;  // generous on a shared machine; the data is already there

std::string master_read_line(const PtyPair& pty) { return test::read_master_line(pty.master_fd()); }

TEST(LineLink, SerialEndpointNamesDeviceAndSettings) {
  auto link = make_line_link("/dev/ttyUSB9", {19200, Parity::even, 7, 1});
  ASSERT_TRUE(link);
  EXPECT_EQ((*link)->endpoint(), "serial:/dev/ttyUSB9@19200 7E1");
  EXPECT_FALSE((*link)->is_open());
}

TEST(LineLink, SerialLinkSendsTheChosenLineEndingAndReadsReplies) {
  PtyPair pty;
  ASSERT_TRUE(pty.open());
  auto crlf = make_serial_link(pty.slave_path(), {}, LineEnding::crlf);
  ASSERT_TRUE(crlf->open());
  ASSERT_TRUE(crlf->write_line("TEMP?", kReplyTimeoutMs));
  EXPECT_EQ(master_read_line(pty), "TEMP?\r\n");
  const std::string reply = "23.5,25.0,100.0,-40.0\r\n";
  ASSERT_EQ(::write(pty.master_fd(), reply.data(), reply.size()), static_cast<ssize_t>(reply.size()));
  auto line = crlf->read_line(kReplyTimeoutMs);
  ASSERT_TRUE(line) << line.error().message;
  EXPECT_EQ(*line, "23.5,25.0,100.0,-40.0");
  crlf->close();

  auto lf = make_serial_link(pty.slave_path(), {}, LineEnding::lf);
  ASSERT_TRUE(lf->open());
  ASSERT_TRUE(lf->write_line("*IDN?", kReplyTimeoutMs));
  EXPECT_EQ(master_read_line(pty), "*IDN?\n");
}

TEST(LineLink, TcpEndpointsAreToldApart) {
  EXPECT_TRUE(is_tcp_endpoint("tcp://10.0.0.5:5025"));
  EXPECT_FALSE(is_tcp_endpoint("/dev/ttyUSB0"));
  EXPECT_FALSE(is_tcp_endpoint("/tmp/tcp://odd"));
}

}  // namespace line_link_test
}  // namespace ats::station
