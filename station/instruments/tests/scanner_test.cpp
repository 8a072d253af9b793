// scanner_test.cpp — ScpiScanner ↔ SimScannerServer over a real pseudo-terminal.
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/instruments/scpi.hpp"
#include "ats/station/rig/shared_stepped_clock.hpp"
#include "ats/station/rig/sim_scanner_server.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <unistd.h>

namespace ats::station {
namespace scanner_test {

using thermal::OutcomeKind;

/// Known values: volts 1.2345678 + 0.01·(ch − 100) + 1e-4·t, °C 20 + 0.5·(ch − 100) + 0.01·t.
class KnownSource final : public ScanSource {
 public:
  double value(int channel, ChannelKind kind, double time_s) override {
    if (kind == ChannelKind::temp_c) return temp_override_c.value_or(20.0 + 0.5 * (channel - 100) + 0.01 * time_s);
    return 1.2345678 + 0.01 * (channel - 100) + 1e-4 * time_s;
  }
  std::optional<double> temp_override_c;
};

// Readings are printed with 7 significant digits; anything further off is a real error.
double resolution(double v) { return std::abs(v) * scpi::kReadingRelativeResolution + 1e-15; }

constexpr int kReplyTimeoutMs = 2000;  // shared machine: generous, the sim answers in microseconds
constexpr int kFaultTimeoutMs = 100;   // for faults that must time out: keeps the test fast

class ScannerOverPty : public ::testing::Test {
 protected:
  void start(int reply_timeout_ms = kReplyTimeoutMs, SimScannerOptions options = {}) {
    sim_ = std::make_unique<SimScannerServer>(source_, clock_, options);
    ASSERT_TRUE(sim_->start());
    ScpiScannerOptions o;
    o.device = sim_->client_path();
    o.reply_timeout_ms = reply_timeout_ms;
    scanner_ = std::make_unique<ScpiScanner>(o);
    auto s = scanner_->connect();
    ASSERT_TRUE(s) << s.error().message;
  }
  static ScanConfig six_channels(double nplc = 10) {
    ScanConfig c;
    c.volts_channels = {104, 101, 102, 103};  // out of order on purpose: the scan is ascending
    c.temp_channels = {110, 109};
    c.nplc = nplc;
    return c;
  }
  void configure(const ScanConfig& c) {
    auto s = scanner_->configure(c);
    ASSERT_TRUE(s) << s.error().message;
  }
  void expect_matches_source(const Scan& scan) {
    const auto times = sim_->last_sample_times_s();
    ASSERT_EQ(times.size(), scan.readings.size());
    for (std::size_t i = 0; i < scan.readings.size(); ++i) {
      const auto& r = scan.readings[i];
      const double expected = source_.value(r.channel, r.kind, times[i]);
      EXPECT_NEAR(r.value, expected, resolution(expected)) << "channel " << r.channel;
    }
  }

  SharedSteppedClock clock_;
  KnownSource source_;
  std::unique_ptr<SimScannerServer> sim_;
  std::unique_ptr<ScpiScanner> scanner_;
};

TEST_F(ScannerOverPty, ConnectAsksForTheIdentity) {
  start();
  EXPECT_EQ(scanner_->identity(), "ATS,SIM-SCANNER,0,1.0");
  EXPECT_NE(scanner_->endpoint().find(sim_->client_path()), std::string::npos);
}

TEST_F(ScannerOverPty, ScanReadsVoltsAndTemperaturesInAscendingOrderWithinDisplayResolution) {
  start();
  configure(six_channels());
  clock_.wait_until_s(100.0);
  auto scan = scanner_->scan();
  ASSERT_TRUE(scan) << scan.error().message;
  const std::vector<int> expected_order = {101, 102, 103, 104, 109, 110};
  ASSERT_EQ(scan.value().readings.size(), expected_order.size());
  for (std::size_t i = 0; i < expected_order.size(); ++i) {
    EXPECT_EQ(scan.value().readings[i].channel, expected_order[i]);
    EXPECT_EQ(scan.value().readings[i].kind, expected_order[i] >= 109 ? ChannelKind::temp_c : ChannelKind::volts_dc);
  }
  expect_matches_source(scan.value());
  EXPECT_EQ(scan.value().raw_reply, scanner_->last_raw_reply());
  EXPECT_TRUE(scan.value().value(109).has_value());
  EXPECT_FALSE(scan.value().value(111).has_value());
}

TEST_F(ScannerOverPty, TheSimulatorServesTheSameOnATcpSocketAndTheNewestConnectionIsServed) {
  SimScannerOptions o;
  o.tcp_port = 0;  // a free port
  start(kReplyTimeoutMs, o);
  EXPECT_EQ(sim_->client_path().rfind("tcp://127.0.0.1:", 0), 0u) << sim_->client_path();
  EXPECT_EQ(scanner_->endpoint(), "scpi:" + sim_->client_path());
  configure(six_channels(1));
  auto scan = scanner_->scan();
  ASSERT_TRUE(scan) << scan.error().message;
  expect_matches_source(*scan);

  // A station reconnecting after a lost link is served at once: the older connection is closed.
  ScpiScannerOptions second_options;
  second_options.device = sim_->client_path();
  second_options.reply_timeout_ms = kReplyTimeoutMs;
  ScpiScanner second(second_options);
  ASSERT_TRUE(second.connect());
  auto old = scanner_->scan();
  ASSERT_FALSE(old);
  // Closed by the peer, or reset when the READ? reached a closed socket first: fatal either way.
  EXPECT_EQ(old.error().kind, OutcomeKind::fatal) << old.error().message;
  ASSERT_TRUE(second.configure(six_channels(1)));
  auto again = second.scan();
  ASSERT_TRUE(again) << again.error().message;
  expect_matches_source(*again);
}

TEST_F(ScannerOverPty, SimulatedIntegrationTimeFollowsNplcInSimTimeWithoutSleeping) {
  start();
  constexpr double kNplc = 200;  // 4 s per channel at 50 Hz: 24 s of sim time per scan
  configure(six_channels(kNplc));
  const auto wall_start = std::chrono::steady_clock::now();
  auto scan = scanner_->scan();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ASSERT_TRUE(scan) << scan.error().message;
  const double expected_s = scan_duration_s(6, kNplc, 50, 0.002);
  constexpr double kSimTimeTolerance_s = 1e-9;  // pure arithmetic on the same numbers
  EXPECT_NEAR(sim_->last_scan_duration_s(), expected_s, kSimTimeTolerance_s);
  // Stepped mode must not sleep the 24 s; a generous bound for a loaded shared machine.
  constexpr double kMaxWall_s = 5.0;
  EXPECT_LT(wall_s, kMaxWall_s);
  // Each channel is sampled in the middle of its own integration window.
  const auto times = sim_->last_sample_times_s();
  ASSERT_EQ(times.size(), 6u);
  EXPECT_NEAR(times[0], kNplc / 50 / 2, kSimTimeTolerance_s);
  EXPECT_NEAR(times[1] - times[0], kNplc / 50 + 0.002, kSimTimeTolerance_s);
  expect_matches_source(scan.value());
}

TEST_F(ScannerOverPty, TimeScaledModeSleepsTheScanDurationOverTheScale) {
  SimScannerOptions options;
  options.time_scale = 10;  // 10 sim seconds per wall second
  start(kReplyTimeoutMs, options);
  configure(six_channels(10));  // 6 × 0.202 s = 1.212 sim s → 0.1212 wall s
  const auto wall_start = std::chrono::steady_clock::now();
  auto scan = scanner_->scan();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ASSERT_TRUE(scan) << scan.error().message;
  // A sleep lasts at least as long as asked, so this lower bound cannot flake.
  EXPECT_GE(wall_s, scan_duration_s(6, 10, 50, 0.002) / 10);
}

TEST(ScanDuration, IsChannelsTimesIntegrationPlusSettling) {
  constexpr double kArithmeticTolerance_s = 1e-12;
  EXPECT_NEAR(scan_duration_s(10, 10, 50, 0.002), 2.02, kArithmeticTolerance_s);
  EXPECT_NEAR(scan_duration_s(8, 1, 60, 0.0), 8.0 / 60.0, kArithmeticTolerance_s);
}

TEST_F(ScannerOverPty, GarbageReplyIsARetryableErrorKeepingTheRawText) {
  start();
  configure(six_channels());
  sim_->inject_fault(ScannerFault::garbage_reply);
  auto bad = scanner_->scan();
  ASSERT_FALSE(bad);
  EXPECT_EQ(kind_of(bad), OutcomeKind::retryable);
  EXPECT_NE(bad.error().message.find("GARBAGE"), std::string::npos) << bad.error().message;
  auto good = scanner_->scan();
  ASSERT_TRUE(good) << good.error().message;
}

TEST_F(ScannerOverPty, NoReplyIsARetryableTimeout) {
  start(kFaultTimeoutMs);
  configure(six_channels(0.02));
  sim_->inject_fault(ScannerFault::no_reply);
  auto bad = scanner_->scan();
  ASSERT_FALSE(bad);
  EXPECT_EQ(kind_of(bad), OutcomeKind::retryable);
  EXPECT_NE(bad.error().message.find("READ?"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("no reply"), std::string::npos) << bad.error().message;
  auto good = scanner_->scan();
  ASSERT_TRUE(good) << good.error().message;
}

TEST_F(ScannerOverPty, LateReplyTimesOutAndIsNotMistakenForTheNextScan) {
  SimScannerOptions options;
  options.late_reply_delay_s = 0.25;  // > kFaultTimeoutMs: arrives after the driver gave up
  start(kFaultTimeoutMs, options);
  configure(six_channels(0.02));
  sim_->inject_fault(ScannerFault::late_reply);
  auto late = scanner_->scan();
  ASSERT_FALSE(late);
  EXPECT_EQ(kind_of(late), OutcomeKind::retryable);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // let the late line arrive
  clock_.wait_until_s(1000.0);  // the next scan's values differ from the late one's
  auto next = scanner_->scan();
  ASSERT_TRUE(next) << next.error().message;
  expect_matches_source(next.value());
}

TEST_F(ScannerOverPty, AnOverloadedChannelCarriesItsFaultAndTheOtherChannelsAreKept) {
  start();
  configure(six_channels());
  sim_->inject_fault(ScannerFault::out_of_range, 103);
  auto partial = scanner_->scan();
  ASSERT_TRUE(partial) << "one loose cable must not lose the whole scan: " << partial.error().message;
  EXPECT_EQ(partial.value().faulted_channels(), std::vector<int>{103});
  const std::string why = partial.value().fault(103).value_or("");
  EXPECT_NE(why.find("channel 103"), std::string::npos) << why;
  EXPECT_NE(why.find("+9.900000E+37"), std::string::npos) << why;
  EXPECT_FALSE(partial.value().value(103).has_value()) << "a faulted reading has no value";
  for (int ch : {101, 102, 104, 109, 110}) EXPECT_TRUE(partial.value().value(ch).has_value()) << ch;
}

TEST_F(ScannerOverPty, AFaultedChannelReadAgainOnItsOwnGivesItsValueAndTheFullListIsRestored) {
  start();
  configure(six_channels());
  sim_->set_open_channel(103, 1);  // the next reading of 103 only
  auto first = scanner_->scan();
  ASSERT_TRUE(first);
  ASSERT_TRUE(first.value().fault(103));
  auto retry = scanner_->read_channel(103);
  ASSERT_TRUE(retry) << retry.error().message;
  EXPECT_TRUE(retry.value().fault.empty()) << retry.value().fault;
  const double expected = source_.value(103, ChannelKind::volts_dc, sim_->last_sample_times_s().at(0));
  EXPECT_NEAR(retry.value().value, expected, resolution(expected));
  auto next = scanner_->scan();
  ASSERT_TRUE(next) << next.error().message;
  EXPECT_EQ(next.value().readings.size(), 6u) << "the scan list is whole again after the retry";
  EXPECT_TRUE(next.value().faulted_channels().empty());
  EXPECT_FALSE(scanner_->read_channel(150)) << "a channel outside the configuration";
}

TEST_F(ScannerOverPty, TemperatureBeyondTheLimitsIsAFaultOfThatChannel) {
  start();
  configure(six_channels());
  source_.temp_override_c = 450.0;
  auto scan = scanner_->scan();
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan.value().faulted_channels(), (std::vector<int>{109, 110}));
  EXPECT_NE(scan.value().fault(109).value_or("").find("out of range"), std::string::npos);
}

TEST_F(ScannerOverPty, VoltsBeyondTheRangeAreAFaultOfEachChannel) {
  start();
  ScanConfig c = six_channels();
  c.volts_range_v = 1;  // the source gives ~1.24 V: beyond 120 % of 1 V
  configure(c);
  auto scan = scanner_->scan();
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan.value().faulted_channels(), (std::vector<int>{101, 102, 103, 104}));
  EXPECT_NE(scan.value().fault(101).value_or("").find("channel 101"), std::string::npos);
}

TEST_F(ScannerOverPty, ASecondOwnerOfTheSameScannerIsRefusedNamingTheProcessThatHoldsIt) {
  start();
  ScpiScannerOptions o;
  o.device = sim_->client_path();
  ScpiScanner second(o);
  auto s = second.connect();
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), OutcomeKind::fatal);
  EXPECT_NE(s.error().message.find("in use by pid " + std::to_string(::getpid())), std::string::npos)
      << s.error().message;
}

TEST_F(ScannerOverPty, AScannerWhoseServerWentAwayAndCameBackIsReopenedByReconnect) {
  test::TempDir dir("ats-scanner");
  const std::string link = (dir / "scanner").string();
  SimScannerOptions first;
  first.link_path = link;
  start(kReplyTimeoutMs, first);
  configure(six_channels());
  sim_->stop();  // the instrument's side of the line is gone
  auto lost = scanner_->scan();
  ASSERT_FALSE(lost);
  EXPECT_EQ(kind_of(lost), OutcomeKind::fatal) << lost.error().message;
  // The same symlink, a new pty behind it (the rig restarted).
  SimScannerOptions so;
  so.link_path = link;
  sim_ = std::make_unique<SimScannerServer>(source_, clock_, so);
  ASSERT_TRUE(sim_->start());
  auto back = scanner_->reconnect();
  ASSERT_TRUE(back) << back.error().message;
  auto unconfigured = scanner_->scan();
  EXPECT_EQ(kind_of(unconfigured), OutcomeKind::fatal) << "reconnect leaves configuration to the caller";
  configure(six_channels());
  auto scan = scanner_->scan();
  ASSERT_TRUE(scan) << scan.error().message;
  expect_matches_source(scan.value());
}

TEST_F(ScannerOverPty, InstrumentErrorAfterConfigurationFailsConfigure) {
  start();
  sim_->fail_next_command(-221, "Settings conflict");
  auto s = scanner_->configure(six_channels());
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), OutcomeKind::fatal);
  EXPECT_NE(s.error().message.find("-221,\"Settings conflict\""), std::string::npos) << s.error().message;
  auto scan = scanner_->scan();
  ASSERT_FALSE(scan);
  EXPECT_EQ(kind_of(scan), OutcomeKind::fatal) << "a failed configure leaves the scanner unconfigured";
}

TEST_F(ScannerOverPty, ConfigureClearsErrorsRaisedBeforeIt) {
  start();
  sim_->push_error(-222, "Data out of range");
  configure(six_channels());
}

TEST_F(ScannerOverPty, InvalidConfigurationsAreRefusedNamingTheField) {
  start();
  ScanConfig c = six_channels();
  c.nplc = 7;
  auto s = scanner_->configure(c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("nplc"), std::string::npos);
  c = six_channels();
  c.temp_channels.push_back(101);
  s = scanner_->configure(c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("listed twice"), std::string::npos);
  c = six_channels();
  c.volts_channels = {150};
  s = scanner_->configure(c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("150"), std::string::npos);
}

TEST_F(ScannerOverPty, SimulatorQueuesUndefinedHeaderForUnknownCommands) {
  sim_ = std::make_unique<SimScannerServer>(source_, clock_);
  ASSERT_TRUE(sim_->start());
  SerialPort port;
  ASSERT_TRUE(port.open(sim_->client_path(), {}));
  ASSERT_TRUE(port.write_line("FOO:BAR 1"));
  ASSERT_TRUE(port.write_line("SYST:ERR?"));
  auto e = port.read_line(kReplyTimeoutMs);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e.value(), "-113,\"Undefined header\"");
  ASSERT_TRUE(port.write_line("SYST:ERR?"));
  auto none = port.read_line(kReplyTimeoutMs);
  ASSERT_TRUE(none);
  EXPECT_EQ(none.value(), "+0,\"No error\"");
}

TEST(ScpiScanner, ScanBeforeConfigureIsFatal) {
  ScpiScanner scanner({});
  auto r = scanner.scan();
  ASSERT_FALSE(r);
  EXPECT_EQ(kind_of(r), OutcomeKind::fatal);
}

TEST(ScpiScanner, ConnectToAMissingDeviceIsFatalAndNamesIt) {
  ScpiScannerOptions o;
  o.device = "/nonexistent/ats-scanner";
  ScpiScanner scanner(o);
  auto s = scanner.connect();
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), OutcomeKind::fatal);
  EXPECT_NE(s.error().message.find("/nonexistent/ats-scanner"), std::string::npos);
}

}  // namespace scanner_test
}  // namespace ats::station
