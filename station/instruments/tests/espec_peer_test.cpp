// The ESPEC driver against a controller ATS did not write: the P-300-like
// peer on pyserial (tests/python/espec_peer.py) over a socat pty pair, with its
// own formatting ("+023.40", "OK: TEMP,S25.0", "NA:DATA NOT READY", CR LF).
// Shows: reads and writes understood; "not ready" refusals retried by the
// explicit policy; a controller set to °F and one that ignores the setpoint
// both refused at connect with nothing moved; a STANDBY from the front panel seen.
#include "ats/station/instruments/espec_chamber.hpp"
#include "ats/test/espec_peer.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/thermal/espec_protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace espec_peer_test {

using namespace ats;
using ::testing::HasSubstr;

// The peer reports two decimals and takes one: what it holds is compared with
// what the station meant within half a wire step.
constexpr double kWireC = 0.05;
// The peer's air follows its setpoint (tau 60 s at the 1× scale used here):
// in the second a test takes it moves well under this.
constexpr double kAirDriftC = 0.5;

thermal::EspecProtocol p300() {
  return thermal::load_espec_protocol(thermal::builtin_protocol_dir() + "/espec-p300.toml").value();
}

thermal::LinkConfig link(int retries = 2) {
  thermal::LinkConfig c;
  c.response_timeout_ms = 3000;  // Python on a loaded machine; it answers in a few ms
  c.retries = retries;
  c.backoff_ms = 0;
  return c;
}

TEST(EspecPeer, TheDriverReadsAndWritesThePeerInItsOwnFormatting) {
  test::TempDir dir("espec-peer");
  test::EspecPeerOptions o;
  o.setpoint_c = 20.0;
  o.not_ready_every = 3;  // every third query answered "NA:DATA NOT READY": retried, never an error
  auto peer = test::EspecPeer::start(dir.path(), o);
  auto chamber = station::open_espec_chamber(peer->device(), {}, p300(), link());
  ASSERT_TRUE(chamber) << chamber.error().message;
  auto& c = *chamber.value();
  EXPECT_EQ(c.identity(), "P-300 Ver 2.10 (foreign peer)");
  EXPECT_THAT(c.endpoint(), HasSubstr("espec:serial:" + peer->device()));
  auto r = c.read();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->air_temp_c, 20.0, kAirDriftC);
  EXPECT_NEAR(r->setpoint_c, 20.0, kWireC);
  EXPECT_FALSE(r->running);
  EXPECT_EQ(r->mode, "STANDBY");
  EXPECT_EQ(r->alarm_bits, 0u);

  auto held = c.apply_setpoint_c(25.0);
  ASSERT_TRUE(held) << held.error().message;
  EXPECT_NEAR(*held, 25.0, kWireC);
  ASSERT_TRUE(c.start());
  EXPECT_TRUE(c.read().value().running);
  ASSERT_TRUE(c.stop());
  EXPECT_EQ(c.read().value().mode, "STANDBY");
  EXPECT_FALSE(c.has_ramp_rate());
  EXPECT_FALSE(c.write_ramp_rate_c_per_min(1.0));

  // What the peer received: the connect probe (one step down and back), then the station's writes.
  const auto w = peer->writes();
  ASSERT_GE(w.size(), 5u);
  EXPECT_EQ(w[0].command, "TEMP, S19.9");
  EXPECT_EQ(w[1].command, "TEMP, S20.0");
  EXPECT_NEAR(w.back().setpoint_c, 25.0, kWireC);
  EXPECT_EQ(w.back().mode, "STANDBY");
}

TEST(EspecPeer, WithoutRetriesANotReadyRefusalIsARetryableError) {
  test::TempDir dir("espec-peer");
  test::EspecPeerOptions o;
  o.not_ready_every = 2;
  auto peer = test::EspecPeer::start(dir.path(), o);
  auto link_ = station::make_line_link(peer->device(), {}, station::LineEnding::crlf);
  ASSERT_TRUE(link_);
  station::EspecChamber c(std::move(link_).value(), p300(), link(0));
  // connect: ROM? (1st query) answers, TEMP? (2nd) is refused "not ready" and not retried.
  const auto st = c.connect();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().kind, thermal::OutcomeKind::retryable);
  EXPECT_THAT(st.error().message, HasSubstr("TEMP?: the controller refused (\"NA:DATA NOT READY\")"));
}

TEST(EspecPeer, AControllerSetToFahrenheitIsRefusedAtConnectAndNothingIsWritten) {
  test::TempDir dir("espec-peer");
  test::EspecPeerOptions o;
  o.fahrenheit = true;
  auto peer = test::EspecPeer::start(dir.path(), o);
  auto chamber = station::open_espec_chamber(peer->device(), {}, p300(), link());
  ASSERT_FALSE(chamber);
  EXPECT_EQ(chamber.error().kind, thermal::OutcomeKind::fatal);
  EXPECT_THAT(chamber.error().message, HasSubstr("does not match protocol espec-p300"));
  EXPECT_THAT(chamber.error().message, HasSubstr("upper limit as 356.00"));
  EXPECT_THAT(chamber.error().message, HasSubstr("set to °F (356.00 °F = 180.00 °C)"));
  EXPECT_TRUE(peer->writes().empty()) << "refused before anything was written";
}

TEST(EspecPeer, AControllerThatIgnoresTheSetpointIsRefusedAtConnect) {
  test::TempDir dir("espec-peer");
  test::EspecPeerOptions o;
  o.setpoint_c = 23.0;
  o.ignore_setpoint = true;
  auto peer = test::EspecPeer::start(dir.path(), o);
  auto chamber = station::open_espec_chamber(peer->device(), {}, p300(), link());
  ASSERT_FALSE(chamber);
  EXPECT_EQ(chamber.error().kind, thermal::OutcomeKind::fatal);
  EXPECT_THAT(chamber.error().message,
              HasSubstr("the controller does not take setpoints: \"TEMP, S22.9\" was answered but it holds 23.00 °C"));
  const auto w = peer->writes();
  ASSERT_EQ(w.size(), 1u) << "only the one-step probe, no restore, no start";
  EXPECT_NEAR(w[0].setpoint_c, 23.0, kWireC);
  EXPECT_EQ(w[0].mode, "STANDBY");
}

TEST(EspecPeer, AStandbyFromTheFrontPanelIsSeenByTheNextRead) {
  test::TempDir dir("espec-peer");
  test::EspecPeerOptions o;
  o.mode = "CONSTANT";
  auto peer = test::EspecPeer::start(dir.path(), o);
  auto chamber = station::open_espec_chamber(peer->device(), {}, p300(), link());
  ASSERT_TRUE(chamber) << chamber.error().message;
  ASSERT_TRUE(chamber.value()->read().value().running);
  peer->panel_standby();
  // The signal reaches the peer asynchronously; a read within a second sees it.
  bool seen = false;
  for (int i = 0; i < 50 && !seen; ++i) {
    const auto r = chamber.value()->read();
    ASSERT_TRUE(r) << r.error().message;
    seen = !r->running && r->mode == "STANDBY";
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(seen);
  EXPECT_TRUE(chamber.value()->may_restore_mode());
}

}  // namespace espec_peer_test
