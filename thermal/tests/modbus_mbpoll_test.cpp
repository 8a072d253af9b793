// modbus_mbpoll_test.cpp — an independent Modbus client (Debian's mbpoll)
// reads the simulator's process value and writes its setpoint, with the
// command lines docs/register-maps.md gives.
#include "modbus_test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

namespace ats::thermal {
namespace {

using testing::ServedChamber;
using testing::Wire;

struct Run {
  int exit_code = -1;
  std::string output;
};

Run run_command(const std::string& cmd) {
  Run r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// The value mbpoll printed for reference `ref`, e.g. "[100]: \t235".
std::optional<double> printed_value(const std::string& out, int ref) {
  std::smatch m;
  const std::regex re("\\[" + std::to_string(ref) + "\\]:\\s*(-?[0-9.eE+-]+)");
  if (!std::regex_search(out, m, re)) return std::nullopt;
  return std::stod(m[1].str());
}

/// Runs a reading mbpoll `command` and returns the value it printed for reference `ref`;
/// nullopt after a test failure that shows mbpoll's output when it exits non-zero or
/// prints no value for `ref`.
std::optional<double> mbpoll_read(const std::string& command, int ref) {
  const auto r = run_command(command);
  if (r.exit_code != 0) {
    ADD_FAILURE() << "mbpoll exited " << r.exit_code << ":\n" << r.output;
    return std::nullopt;
  }
  const auto v = printed_value(r.output, ref);
  if (!v) ADD_FAILURE() << "mbpoll printed no value for [" << ref << "]:\n" << r.output;
  return v;
}

std::string mbpoll(int port, const std::string& args) {
  return "mbpoll -m tcp -p " + std::to_string(port) + " -a 1 -0 -1 -o 1 " + args + " 127.0.0.1";
}

TEST(MbpollAgainstSimulator, ReadsTheWatlowF4ProcessValueInTenths) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4"));
  served.fake([](testing::FakeController& m) { return m.air_c = 23.4; });
  const auto v = mbpoll_read(mbpoll(served.client_endpoint.port, "-t 4 -r 100 -c 1"), 100);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 234.0);  // 23.4 °C in tenths, exact integer
}

TEST(MbpollAgainstSimulator, WritesANegativeWatlowF4SetpointAsTwosComplement) {
  // mbpoll's 16-bit type is unsigned: −40.5 °C = −405 tenths = 65536 − 405 = 65131
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4"));
  const auto r = run_command(mbpoll(served.client_endpoint.port, "-t 4 -r 300") + " 65131");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  constexpr double kTenthTolC = 1e-9;  // −405 · 0.1 in double arithmetic
  EXPECT_NEAR(served.fake([](testing::FakeController& m) { return m.sp_c; }), -40.5, kTenthTolC);
}

TEST(MbpollAgainstSimulator, ReadsAndWritesGenericFloatsHighWordFirst) {
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"));
  served.fake([](testing::FakeController& m) { return m.air_c = -12.25; });
  const auto v = mbpoll_read(mbpoll(served.client_endpoint.port, "-t 3:float -B -r 0 -c 1"), 0);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, -12.25);  // representable exactly in float and in mbpoll's printout
  const auto wr = run_command(mbpoll(served.client_endpoint.port, "-t 4:float -B -r 0") + " 37.5");
  ASSERT_EQ(wr.exit_code, 0) << wr.output;
  EXPECT_EQ(served.fake([](testing::FakeController& m) { return m.sp_c; }), 37.5);
}

TEST(MbpollAgainstSimulator, ReadsTheWatlowF4tFloatLowWordFirstWithoutTheBigEndianFlag) {
  ServedChamber served(Wire::tcp, testing::builtin_map("watlow-f4t"));
  served.fake([](testing::FakeController& m) { return m.air_c = 68.375; });
  const auto v = mbpoll_read(mbpoll(served.client_endpoint.port, "-t 4:float -r 2820 -c 1"), 2820);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 68.375);  // exact in float32 and in mbpoll's printout
}

TEST(MbpollAgainstSimulator, ReadsTheProcessValueOverRtuOnAPty) {
  ServedChamber served(Wire::rtu, testing::builtin_map("watlow-f4"));
  served.fake([](testing::FakeController& m) { return m.air_c = 31.7; });
  const auto v = mbpoll_read(
      "mbpoll -m rtu -b 19200 -P none -a 1 -0 -1 -o 1 -t 4 -r 100 -c 1 " + served.client_endpoint.device, 100);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 317.0);
}

TEST(MbpollAgainstSimulator, AdvancesSteppedTimeThroughTheControlBlock) {
  ServedChamber served(Wire::tcp, testing::builtin_map("generic"));
  const auto wr = run_command(mbpoll(served.client_endpoint.port, "-t 4:int -B -r 9000") + " 60000");
  ASSERT_EQ(wr.exit_code, 0) << wr.output;
  EXPECT_DOUBLE_EQ(served.server->sim_time_s(), 60.0);
  const auto v = mbpoll_read(mbpoll(served.client_endpoint.port, "-t 4:int -B -r 9002 -c 1"), 9002);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 60000.0);
}

}  // namespace
}  // namespace ats::thermal
