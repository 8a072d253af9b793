// tcp_link_test.cpp — the TCP LineLink against a SCPI peer ATS did not write
// (tests/python/scpi_tcp_peer.py: Python's socketserver; replies end "\r\n" and
// leave in several TCP segments, READ? answers late, unknown headers get none).
#include "ats/station/instruments/line_link.hpp"
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"

#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <thread>

namespace ats::station {
namespace tcp_link_test {

// Generous on a shared machine: the peer answers in ~20 ms (its split reply) or
// ~170 ms (READ?, its integration delay); a timeout far above both can only
// fail when a line is never put together.
constexpr int kReplyTimeoutMs = 3000;
// Short: what this waits for never comes (an unknown header has no reply).
constexpr int kNoReplyWaitMs = 300;

/// The Python peer as a child process, once it listens.
struct Peer {
  test::Child child;
  int port = 0;
  std::string endpoint() const { return "tcp://127.0.0.1:" + std::to_string(port); }
};

std::optional<Peer> start_peer(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{(test::source_dir() / "tests/python/scpi_tcp_peer.py").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  test::Child child = test::Child::spawn("/usr/bin/python3", args);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < until) {
    if (auto ready = test::last_json_line_where(child.stdout_text(), "type", "peer_ready"))
      return Peer{std::move(child), ready->at("port").get<int>()};
    if (!child.running()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "the SCPI peer did not start: " << child.stdout_text() << child.stderr_text();
  return std::nullopt;
}

/// A port nothing listens on: bound (so it is ours), never listened on, closed.
int closed_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), len);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// A link to `peer`, opened (null, with a test failure, when it does not open).
std::unique_ptr<LineLink> open_link(const Peer& peer) {
  auto link = make_line_link(peer.endpoint(), {}).value();
  if (auto st = link->open(); !st) {
    ADD_FAILURE() << st.error().message;
    return nullptr;
  }
  return link;
}

/// `command` sent, then one line read within `timeout_ms`.
thermal::Result<std::string> ask(LineLink& link, const std::string& command, int timeout_ms = kReplyTimeoutMs) {
  if (auto st = link.write_line(command, kReplyTimeoutMs); !st) return std::unexpected(st.error());
  return link.read_line(timeout_ms);
}

TEST(TcpLink, EndpointsParseAndBadOnesSayWhatWasExpected) {
  auto a = parse_tcp_endpoint("tcp://10.0.0.5:5025");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->host, "10.0.0.5");
  EXPECT_EQ(a->port, 5025);
  auto v6 = parse_tcp_endpoint("tcp://[::1]:5025");
  ASSERT_TRUE(v6) << v6.error().message;
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(tcp_endpoint_text(*v6), "tcp://[::1]:5025");
  auto link = make_line_link("tcp://daq970a.lab:5025", {});
  ASSERT_TRUE(link);
  EXPECT_EQ((*link)->endpoint(), "tcp://daq970a.lab:5025");

  const std::pair<const char*, const char*> bad[] = {
      {"tcp://10.0.0.5", "the port is missing"},
      {"tcp://:5025", "the host is missing"},
      {"tcp://10.0.0.5:0", "expected a TCP port 1 to 65535, got \"0\""},
      {"tcp://10.0.0.5:70000", "expected a TCP port 1 to 65535, got \"70000\""},
      {"tcp://10.0.0.5:50x", "got \"50x\""},
      {"tcp://::1:5025", "an IPv6 address goes in brackets"},
  };
  for (const auto& [text, why] : bad) {
    auto r = make_line_link(text, {});
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().kind, thermal::OutcomeKind::fatal);
    EXPECT_NE(r.error().message.find(std::string("endpoint \"") + text + "\""), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
  }
}

TEST(TcpLink, ARefusedConnectionIsFatalAndNamesTheEndpoint) {
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(closed_port());
  auto link = make_line_link(endpoint, {});
  ASSERT_TRUE(link);
  auto st = (*link)->open();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().kind, thermal::OutcomeKind::fatal);
  EXPECT_EQ(st.error().message, endpoint + ": cannot connect: Connection refused");
  EXPECT_FALSE((*link)->is_open());
  auto w = (*link)->write_line("*IDN?", kReplyTimeoutMs);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().kind, thermal::OutcomeKind::fatal);
}

TEST(TcpLink, RepliesSplitAcrossSegmentsAndEndedCrLfAreWholeLinesAndALateOneIsWaitedFor) {
  auto peer = start_peer();
  ASSERT_TRUE(peer);
  auto link = open_link(*peer);
  ASSERT_TRUE(link);
  auto id = ask(*link, "*IDN?");
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_EQ(*id, "KEYSIGHT-PEER,DAQ970A,MY00000019,A.03.02-02.40-03.15-00.52-02-01");

  // Two commands in one go, then the delayed READ?: 101 → 0.101 V, 102 → 0.102 V.
  ASSERT_TRUE(link->write_line("ROUT:SCAN (@101,102)", kReplyTimeoutMs));
  auto read = ask(*link, "READ?");
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(*read, "+1.01000000E-01,+1.02000000E-01");
}

TEST(TcpLink, NoReplyIsARetryableTimeoutAndTheLinkGoesOn) {
  auto peer = start_peer();
  ASSERT_TRUE(peer);
  auto link = open_link(*peer);
  ASSERT_TRUE(link);
  auto none = ask(*link, "BOGUS?", kNoReplyWaitMs);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().kind, thermal::OutcomeKind::retryable);
  EXPECT_EQ(none.error().message, peer->endpoint() + ": no reply line within 300 ms");
  auto err = ask(*link, "SYST:ERR?");
  ASSERT_TRUE(err) << err.error().message;
  EXPECT_EQ(*err, "-113,\"Undefined header\"");
}

TEST(TcpLink, APeerThatHangsUpIsFatalAndOpeningAgainReconnects) {
  auto peer = start_peer({"--hangup-after-reads", "1"});
  ASSERT_TRUE(peer);
  auto link = open_link(*peer);
  ASSERT_TRUE(link);
  auto gone = ask(*link, "READ?");
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().kind, thermal::OutcomeKind::fatal);
  EXPECT_EQ(gone.error().message, peer->endpoint() + ": the instrument closed the connection");
  // Writing into the closed connection fails as an error (never SIGPIPE) sooner or later.
  bool write_failed = false;
  for (int i = 0; i < 50 && !write_failed; ++i) {
    auto w = link->write_line("*IDN?", kReplyTimeoutMs);
    write_failed = !w && w.error().kind == thermal::OutcomeKind::fatal;
    if (!write_failed) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(write_failed);

  ASSERT_TRUE(link->open());
  auto id = ask(*link, "*IDN?");
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_EQ(id->rfind("KEYSIGHT-PEER,", 0), 0u) << *id;
}

ScpiScanner scanner_at(const Peer& peer) {
  ScpiScannerOptions o;
  o.device = peer.endpoint();
  o.reply_timeout_ms = kReplyTimeoutMs;
  return ScpiScanner(o);
}

ScanConfig peer_config() {
  ScanConfig c;
  c.volts_channels = {101, 102};
  c.temp_channels = {103};
  c.nplc = 1;
  return c;
}

// The peer's own readings (scpi_tcp_peer.py): volts channel c reads c / 1000 V,
// temperature channel c reads 20 + (c mod 100) / 10 °C; printed "%+.8E", so
// parsing them back is exact to a part in 1e8 of the value.
constexpr double kPrintedRelTol = 1e-8;

void expect_peer_readings(const Scan& scan) {
  ASSERT_EQ(scan.readings.size(), 3u) << scan.raw_reply;
  EXPECT_NEAR(*scan.value(101), 0.101, 0.101 * kPrintedRelTol);
  EXPECT_NEAR(*scan.value(102), 0.102, 0.102 * kPrintedRelTol);
  EXPECT_NEAR(*scan.value(103), 20.3, 20.3 * kPrintedRelTol);
  EXPECT_EQ(scan.readings[2].kind, ChannelKind::temp_c);
}

TEST(TcpLink, TheScpiScannerDriverRunsOverTcpAgainstTheForeignPeer) {
  auto peer = start_peer();
  ASSERT_TRUE(peer);
  ScpiScanner scanner = scanner_at(*peer);
  ASSERT_TRUE(scanner.connect()) << scanner.last_raw_reply();
  EXPECT_EQ(scanner.identity(), "KEYSIGHT-PEER,DAQ970A,MY00000019,A.03.02-02.40-03.15-00.52-02-01");
  EXPECT_EQ(scanner.endpoint(), "scpi:" + peer->endpoint());
  auto configured = scanner.configure(peer_config());
  ASSERT_TRUE(configured) << configured.error().message;
  auto scan = scanner.scan();
  ASSERT_TRUE(scan) << scan.error().message;
  expect_peer_readings(*scan);
  EXPECT_EQ(scan->raw_reply, "+1.01000000E-01,+1.02000000E-01,+2.03000000E+01") << "the line without its \\r";
  auto one = scanner.read_channel(102);
  ASSERT_TRUE(one) << one.error().message;
  EXPECT_NEAR(one->value, 0.102, 0.102 * kPrintedRelTol);
}

TEST(TcpLink, AScannerWhosePeerHangsUpFailsFatalAndReconnectsToScanAgain) {
  auto peer = start_peer({"--hangup-after-reads", "2"});
  ASSERT_TRUE(peer);
  ScpiScanner scanner = scanner_at(*peer);
  ASSERT_TRUE(scanner.connect());
  ASSERT_TRUE(scanner.configure(peer_config()));
  ASSERT_TRUE(scanner.scan());
  auto lost = scanner.scan();  // the peer closes the connection on this READ?
  ASSERT_FALSE(lost);
  EXPECT_EQ(lost.error().kind, thermal::OutcomeKind::fatal) << "the run engine takes the link for lost at once";
  EXPECT_EQ(lost.error().message,
            "scanner scpi:" + peer->endpoint() + ": READ?: " + peer->endpoint() + ": the instrument closed the connection");
  auto back = scanner.reconnect();
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(scanner.configure(peer_config()));
  auto scan = scanner.scan();
  ASSERT_TRUE(scan) << scan.error().message;
  expect_peer_readings(*scan);
}

TEST(TcpLink, DriversGivenABadOrDeadTcpEndpointFailFatalNamingIt) {
  ScpiScannerOptions so;
  so.device = "tcp://daq970a.lab";
  ScpiScanner scanner(so);
  auto bad = scanner.connect();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "scanner: endpoint \"tcp://daq970a.lab\": expected tcp://host:port (the port is missing)");

  ScpiPositionerOptions po;
  po.device = "tcp://127.0.0.1:" + std::to_string(closed_port());
  ScpiPositioner positioner(po);
  auto dead = positioner.connect();
  ASSERT_FALSE(dead);
  EXPECT_EQ(dead.error().kind, thermal::OutcomeKind::fatal);
  EXPECT_EQ(dead.error().message, po.device + ": cannot connect: Connection refused");
  EXPECT_EQ(positioner.endpoint(), "scpi:" + po.device);
}

}  // namespace tcp_link_test
}  // namespace ats::station
