#include "ats/station/run/run_state.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ats::station {
namespace {

using S = RunState;

RunStateMachine machine_in_running() {
  RunStateMachine m;
  m.transition(S::preparing, "plan ok", 0.0);
  m.transition(S::connecting, "links", 0.0);
  m.transition(S::preconditioning, "chamber connected", 1.0);
  m.transition(S::running, "start temperature reached", 2.0);
  return m;
}

TEST(RunStateMachine, FollowsTheNormalLifecycleAndRecordsEveryTransitionWithItsReason) {
  RunStateMachine m = machine_in_running();
  m.transition(S::finishing, "profile done", 3.0);
  m.transition(S::completed, "verdict computed", 4.0);
  ASSERT_EQ(m.history().size(), 6u);
  EXPECT_EQ(m.history()[2].from, S::connecting);
  EXPECT_EQ(m.history()[2].to, S::preconditioning);
  EXPECT_EQ(m.history()[2].reason, "chamber connected");
  EXPECT_DOUBLE_EQ(m.history()[2].time_s, 1.0);
  EXPECT_TRUE(is_terminal(m.state()));
}

TEST(RunStateMachine, RejectsSkippingPreparationAsAProgrammerError) {
  RunStateMachine m;
  EXPECT_THROW(m.transition(S::running, "too early", 0.0), std::logic_error);
  EXPECT_EQ(m.state(), S::idle);
  EXPECT_TRUE(m.history().empty());
}

TEST(RunStateMachine, NothingLeavesATerminalState) {
  RunStateMachine m = machine_in_running();
  m.transition(S::aborted, "operator abort", 5.0);
  for (S to : {S::running, S::preparing, S::completed, S::interrupted, S::paused})
    EXPECT_FALSE(m.can_transition(to)) << to_string(to);
}

TEST(RunStateMachine, PauseReturnsToTheStateItInterrupted) {
  RunStateMachine m;
  m.transition(S::preparing, "", 0);
  m.transition(S::connecting, "", 0);
  m.transition(S::preconditioning, "", 0);
  m.transition(S::paused, "operator", 1);
  EXPECT_THROW(m.transition(S::running, "wrong return", 2), std::logic_error);
  m.resume("operator resume", 2);
  EXPECT_EQ(m.state(), S::preconditioning);
}

TEST(RunStateMachine, SuspensionDuringAPauseStillReturnsToTheActiveState) {
  RunStateMachine m = machine_in_running();
  m.transition(S::paused, "operator", 1);
  m.transition(S::suspended, "chamber link lost", 2);
  m.transition(S::paused, "link back, operator pause still pending", 3);
  m.resume("operator resume", 4);
  EXPECT_EQ(m.state(), S::running);
}

TEST(RunStateMachine, ResumeOutsidePauseOrSuspensionIsAProgrammerError) {
  RunStateMachine m = machine_in_running();
  EXPECT_THROW(m.resume("nothing to resume", 1), std::logic_error);
}

TEST(RunStateMachine, CallsTheListenerOnEveryTransition) {
  RunStateMachine m;
  int calls = 0;
  std::string last_reason;
  m.set_listener([&](const Transition& t) {
    ++calls;
    last_reason = t.reason;
  });
  m.transition(S::preparing, "a", 0);
  m.transition(S::aborted, "b", 0);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(last_reason, "b");
}

TEST(RunStateMachine, InterruptionNeedsARunRecordAndFinishingOnlyComesFromRunning) {
  EXPECT_FALSE(allowed_transition(S::idle, S::interrupted));
  EXPECT_TRUE(allowed_transition(S::preparing, S::interrupted));
  EXPECT_FALSE(allowed_transition(S::preconditioning, S::finishing));
  EXPECT_FALSE(allowed_transition(S::paused, S::finishing));
  EXPECT_TRUE(allowed_transition(S::running, S::finishing));
  EXPECT_TRUE(allowed_transition(S::connecting, S::running));  // resumed run
}

TEST(RunState, NamesRoundTrip) {
  for (S s : {S::idle, S::preparing, S::connecting, S::preconditioning, S::running, S::paused,
              S::suspended, S::finishing, S::completed, S::aborted, S::interrupted}) {
    auto back = run_state_from_string(to_string(s));
    ASSERT_TRUE(back.has_value()) << to_string(s);
    EXPECT_EQ(*back, s);
  }
  EXPECT_FALSE(run_state_from_string("exploded").has_value());
}

}  // namespace
}  // namespace ats::station
