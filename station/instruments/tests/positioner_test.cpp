// positioner_test.cpp — ScpiPositioner ↔ SimPositionerServer over a pty, in stepped sim time.
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/rig/shared_stepped_clock.hpp"
#include "ats/station/rig/sim_positioner_server.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::station {
namespace {

using thermal::OutcomeKind;

constexpr int kReplyTimeoutMs = 2000;  // shared machine: generous; the sim answers at once
constexpr int kFaultTimeoutMs = 100;   // for the no-reply fault
constexpr double kAngleResolution_deg = 1e-4;  // replies carry 4 decimals

class PositionerOverPty : public ::testing::Test {
 protected:
  void start(SimPositionerOptions sim_options = {}, int timeout_ms = kReplyTimeoutMs) {
    sim_ = std::make_unique<SimPositionerServer>(clock_, sim_options);
    ASSERT_TRUE(sim_->start());
    ScpiPositionerOptions o;
    o.device = sim_->client_path();
    o.reply_timeout_ms = timeout_ms;
    o.min_angle_deg = -720;  // wider than the simulated table so the table's own refusal is tested
    o.max_angle_deg = 720;
    positioner_ = std::make_unique<ScpiPositioner>(o);
    auto s = positioner_->connect();
    ASSERT_TRUE(s) << s.error().message;
  }
  SharedSteppedClock clock_;
  std::unique_ptr<SimPositionerServer> sim_;
  std::unique_ptr<ScpiPositioner> positioner_;
};

TEST_F(PositionerOverPty, APositionerWhoseServerWentAwayAndCameBackIsReopenedByReconnect) {
  test::TempDir dir("ats-positioner");
  SimPositionerOptions o;
  o.link_path = (dir / "positioner").string();
  start(o);
  sim_->stop();  // the table's controller is gone (the rig was killed)
  auto lost = positioner_->angle_deg();
  ASSERT_FALSE(lost);
  EXPECT_EQ(kind_of(lost), OutcomeKind::fatal) << lost.error().message;
  auto early = positioner_->reconnect();
  EXPECT_FALSE(early) << "nothing behind the link yet";
  sim_ = std::make_unique<SimPositionerServer>(clock_, o);  // the same link, a new pty behind it
  ASSERT_TRUE(sim_->start());
  auto back = positioner_->reconnect();
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(positioner_->move_to_deg(90));
  EXPECT_TRUE(positioner_->angle_deg().has_value());
}

TEST_F(PositionerOverPty, ConnectAsksForTheIdentity) {
  start();
  EXPECT_EQ(positioner_->identity(), "ATS,SIM-POSITIONER,0,1.0");
}

TEST_F(PositionerOverPty, MoveTakesTravelOverRateThenSettles) {
  SimPositionerOptions o;
  o.rate_deg_per_s = 30;
  o.settle_s = 2;
  start(o);
  ASSERT_TRUE(positioner_->move_to_deg(180));
  auto s0 = positioner_->settled();
  ASSERT_TRUE(s0);
  EXPECT_FALSE(s0.value());
  clock_.wait_until_s(3.0);  // halfway: 90 deg of 180 at 30 deg/s
  auto mid = positioner_->angle_deg();
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid.value(), 90.0, kAngleResolution_deg);
  clock_.wait_until_s(6.5);  // arrived at 6 s, settling until 8 s
  EXPECT_FALSE(positioner_->settled().value());
  clock_.wait_until_s(8.0);
  EXPECT_TRUE(positioner_->settled().value());
  EXPECT_NEAR(positioner_->angle_deg().value(), 180.0, kAngleResolution_deg);
}

TEST_F(PositionerOverPty, WaitUntilSettledAdvancesTheSteppedClock) {
  start();
  ASSERT_TRUE(positioner_->move_to_deg(-90));
  auto s = wait_until_settled(*positioner_, clock_, -90, 0.01, 60, 0.5);
  ASSERT_TRUE(s) << s.error().message;
  const double expected_s = 90.0 / 30.0 + 2.0;  // travel / rate + settle
  constexpr double kPollStep_s = 0.5;           // the wait polls every 0.5 s, so it ends within one step
  EXPECT_GE(clock_.now_s(), expected_s);
  EXPECT_LE(clock_.now_s(), expected_s + kPollStep_s);
}

TEST_F(PositionerOverPty, StalledMoveIsARetryableTimeout) {
  start();
  sim_->inject_fault(PositionerFault::stall);
  ASSERT_TRUE(positioner_->move_to_deg(180));
  auto s = wait_until_settled(*positioner_, clock_, 180, 0.01, 30, 1);
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), OutcomeKind::retryable);
  EXPECT_NE(s.error().message.find("not settled"), std::string::npos);
  EXPECT_NEAR(positioner_->angle_deg().value(), 90.0, kAngleResolution_deg) << "stalls halfway";
  ASSERT_TRUE(positioner_->stop());
  clock_.wait_until_s(clock_.now_s() + 5);
  EXPECT_TRUE(positioner_->settled().value());
}

TEST_F(PositionerOverPty, MoveBeyondTheTableTravelIsRefusedByTheTable) {
  start();
  auto s = positioner_->move_to_deg(500);
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), OutcomeKind::fatal);
  EXPECT_NE(s.error().message.find("-222"), std::string::npos) << s.error().message;
}

TEST_F(PositionerOverPty, MoveBeyondTheConfiguredTravelIsRefusedBeforeSending) {
  ScpiPositionerOptions o;
  o.device = "/nonexistent/not-opened";
  ScpiPositioner p(o);
  auto s = p.move_to_deg(400);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("outside travel"), std::string::npos) << s.error().message;
}

TEST_F(PositionerOverPty, GarbageReplyIsRetryableWithTheRawText) {
  start();
  sim_->inject_fault(PositionerFault::garbage_reply);
  auto a = positioner_->angle_deg();
  ASSERT_FALSE(a);
  EXPECT_EQ(kind_of(a), OutcomeKind::retryable);
  EXPECT_NE(a.error().message.find("GARBAGE"), std::string::npos) << a.error().message;
  EXPECT_TRUE(positioner_->angle_deg());
}

TEST_F(PositionerOverPty, NoReplyIsARetryableTimeout) {
  start({}, kFaultTimeoutMs);
  sim_->inject_fault(PositionerFault::no_reply);
  auto s = positioner_->settled();
  ASSERT_FALSE(s);
  EXPECT_EQ(kind_of(s), OutcomeKind::retryable);
  EXPECT_TRUE(positioner_->settled());
}

TEST(GravityAtAngle, InputAxisSeesCosineAndPendulousAxisSine) {
  constexpr double kTrigTolerance = 1e-12;
  EXPECT_NEAR(gravity_at_angle(0).a_i_g, 1.0, kTrigTolerance);
  EXPECT_NEAR(gravity_at_angle(180).a_i_g, -1.0, kTrigTolerance);
  EXPECT_NEAR(gravity_at_angle(90).a_p_g, 1.0, kTrigTolerance);
  EXPECT_NEAR(gravity_at_angle(90).a_i_g, 0.0, kTrigTolerance);
  EXPECT_NEAR(gravity_at_angle(270).a_p_g, -1.0, kTrigTolerance);
  EXPECT_EQ(gravity_at_angle(45).a_o_g, 0.0);
}

}  // namespace
}  // namespace ats::station
