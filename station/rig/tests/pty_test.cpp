// pty_test.cpp — pseudo-terminal pairs and the line server the simulators use.
#include "ats/station/rig/pty.hpp"
#include "ats/station/rig/pty_line_server.hpp"
#include "ats/station/instruments/serial_port.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace ats::station {
namespace pty_test {

constexpr int kReplyTimeoutMs = 2000;  // generous: the machine is shared; replies take microseconds

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ats-inst-" + std::to_string(::getpid()) + "-" + name)).string();
}

TEST(PtyPair, SymlinkPointsAtTheSlaveAndIsRemovedOnClose) {
  const std::string link = temp_path("dir") + "/scanner";
  {
    PtyPair pty;
    ASSERT_TRUE(pty.open(link));
    EXPECT_EQ(pty.client_path(), link);
    EXPECT_EQ(std::filesystem::read_symlink(link).string(), pty.slave_path());
    EXPECT_EQ(pty.slave_path().rfind("/dev/pts/", 0), 0u);
  }
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));
  std::filesystem::remove_all(temp_path("dir"));
}

TEST(PtyPair, RefusesToReplaceARegularFile) {
  const std::string path = temp_path("regular");
  std::ofstream(path) << "keep me";
  PtyPair pty;
  auto s = pty.open(path);
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), thermal::OutcomeKind::fatal);
  EXPECT_NE(s.error().message.find(path), std::string::npos);
  EXPECT_TRUE(std::filesystem::is_regular_file(path));
  std::filesystem::remove(path);
}

TEST(PtyLineServer, HandsEachLineToTheHandlerInOrderAndRepliesReachTheClient) {
  PtyLineServer server;
  ASSERT_TRUE(server.start("", [&server](const std::string& line) { server.reply("echo:" + line); }));
  SerialPort port;
  ASSERT_TRUE(port.open(server.client_path(), {}));
  ASSERT_TRUE(port.write_line("one"));
  ASSERT_TRUE(port.write_line("two\r"));  // CR before LF is dropped by the server
  auto a = port.read_line(kReplyTimeoutMs);
  auto b = port.read_line(kReplyTimeoutMs);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(a.value(), "echo:one");
  EXPECT_EQ(b.value(), "echo:two");
  server.stop();
  EXPECT_FALSE(server.running());
}

TEST(PtyLineServer, ClientsMayCloseAndReopenTheSlave) {
  PtyLineServer server;
  ASSERT_TRUE(server.start("", [&server](const std::string& line) { server.reply(line); }));
  for (int i = 0; i < 3; ++i) {
    SerialPort port;
    ASSERT_TRUE(port.open(server.client_path(), {}));
    ASSERT_TRUE(port.write_line("ping" + std::to_string(i)));
    auto r = port.read_line(kReplyTimeoutMs);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r.value(), "ping" + std::to_string(i));
  }
}

}  // namespace pty_test
}  // namespace ats::station
