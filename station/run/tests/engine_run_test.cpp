// RunEngine against in-process simulations (no Modbus, no ptys): see
// engine_bench.hpp (the chamber model behind thermal::InProcessChamber with
// outage windows, a scanner that reads the model, a stepped clock, an
// in-memory recorder).
#include "engine_bench.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>

namespace ats::station {
namespace {

using namespace engine_bench;

// Nominal profile 150 s + 60 s; the cascade and preconditioning add some.
constexpr double kNominalProfile_s = 210.0;
constexpr double kProfileSlack_s = 240.0;

TEST(RunEngine, RunsAPlanToCompletionWithOneSampleOnEveryDeadline) {
  Bench b;
  const RunSummary sum = b.run({});
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  EXPECT_GE(sum.run_time_s, kNominalProfile_s);
  EXPECT_LE(sum.run_time_s, kNominalProfile_s + kProfileSlack_s);
  ASSERT_FALSE(b.recorder.samples.empty());
  for (std::size_t i = 0; i < b.recorder.samples.size(); ++i) {
    ASSERT_EQ(b.recorder.samples[i].seq, i);
    ASSERT_DOUBLE_EQ(b.recorder.samples[i].time_s, 2.0 * static_cast<double>(i));
    ASSERT_EQ(b.recorder.samples[i].readings.size(), 2u);
  }
  EXPECT_EQ(sum.missed_deadlines, 0u);
  EXPECT_EQ(b.recorder.statuses.back(), RunState::completed);
  std::size_t at = 0;
  for (const char* state : {"preparing:", "connecting:", "preconditioning:", "running:", "finishing:", "completed:"}) {
    const auto it = std::find_if(b.recorder.events.begin() + static_cast<long>(at), b.recorder.events.end(),
                                 [&](auto& e) { return e.first == db::EventKind::state && e.second.rfind(state, 0) == 0; });
    ASSERT_NE(it, b.recorder.events.end()) << state << " missing or out of order";
    at = static_cast<std::size_t>(it - b.recorder.events.begin());
  }
  ASSERT_EQ(sum.verdicts.size(), 2u);
  for (const auto& v : sum.verdicts) EXPECT_EQ(v.overall, OverallVerdict::pass) << format_verdict_line(v);
}

TEST(RunEngine, RefusesAnInfeasibleIntervalBeforeTouchingTheChamber) {
  std::string text = kPlanText;
  text.replace(text.find("interval_s = 2"), 14, "interval_s = 0.01");
  // load_plan itself refuses it too; the engine checks again for API users.
  auto loaded = load_plan_text(text, "unit-plan.toml");
  ASSERT_FALSE(loaded.ok());
  Bench b;
  b.plan.interval_s = 0.01;
  const RunSummary sum = b.run({});
  EXPECT_EQ(sum.final_state, RunState::aborted);
  EXPECT_NE(sum.reason.find("shorter than one sample"), std::string::npos) << sum.reason;
  EXPECT_EQ(b.chamber->calls(), 0u);
  EXPECT_EQ(b.scanner->scans, 0);
}

TEST(RunEngine, PauseFreezesTheProfileAndWritesNoSetpointUntilResume) {
  Bench plain;
  const RunSummary reference = plain.run({});
  Bench b;
  std::size_t writes_at_pause = 0, writes_before_resume = 0;
  constexpr std::uint64_t kPauseAt = 10, kResumeAt = 40;  // 30 samples = 60 s paused
  const RunSummary sum = b.run({}, [&](RunEngine& e, std::uint64_t k) {
    if (k == kPauseAt) e.request_pause();
    if (k == kPauseAt + 1) writes_at_pause = b.chamber->written_setpoints_c().size();
    if (k == kResumeAt) {
      writes_before_resume = b.chamber->written_setpoints_c().size();
      e.request_resume();
    }
  });
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  EXPECT_EQ(writes_before_resume, writes_at_pause);
  EXPECT_EQ(b.recorder.samples[kPauseAt + 5].state, "paused");
  // The profile is 60 s longer (had the pause counted towards it, the
  // difference would be ~0). Tolerance: the reference governor may stretch
  // the ramp differently after the devices drifted during the pause, plus one
  // sample interval on either side.
  constexpr double kPauseTolerance_s = 20.0;
  EXPECT_NEAR(sum.run_time_s - reference.run_time_s, 60.0, kPauseTolerance_s);
  EXPECT_TRUE(b.recorder.has("paused: operator pause"));
  EXPECT_TRUE(b.recorder.has("running: operator resume"));
}

TEST(RunEngine, AbortSendsTheChamberToItsSafeTemperatureAndEndsAborted) {
  Bench b;
  const RunSummary sum = b.run({}, [](RunEngine& e, std::uint64_t k) {
    if (k == 20) e.request_abort();
  });
  EXPECT_EQ(sum.final_state, RunState::aborted);
  EXPECT_EQ(sum.reason, "operator abort");
  ASSERT_FALSE(b.chamber->written_setpoints_c().empty());
  EXPECT_DOUBLE_EQ(b.chamber->written_setpoints_c().back(), b.plan.safe_state.safe_temp_c);
  EXPECT_EQ(b.recorder.statuses.back(), RunState::aborted);
  EXPECT_TRUE(sum.verdicts.empty());
}

TEST(RunEngine, InterruptLeavesTheChamberHoldingTheDeviceTemperatureAndTheRunResumable) {
  // SIGTERM mid-ramp: the cascade's setpoint leads the devices; the stop hold takes that lead
  // back at the rate limit and leaves the setpoint at the device temperature (safe_state.on_stop default).
  Bench b;
  std::size_t writes = 0;
  double device_c = NAN;
  const RunSummary sum = b.run({}, [&](RunEngine& e, std::uint64_t k) {
    if (k == 40) {
      writes = b.chamber->written_setpoints_c().size();
      device_c = b.model->true_fixture_temp_c();  // what the fixture channel read in this sample
      e.request_interrupt();
    }
  });
  EXPECT_EQ(sum.final_state, RunState::interrupted);
  const auto& w = b.chamber->written_setpoints_c();
  ASSERT_GT(w.size(), writes + 1) << "the hold was reached by rate-limited writes";
  EXPECT_NEAR(w.back(), device_c, 1e-6);
  const double step_c = b.plan.limits.max_rate_c_per_min * b.plan.interval_s / 60.0;
  for (std::size_t i = writes; i < w.size(); ++i) EXPECT_LE(std::abs(w[i] - w[i - 1]), step_c + 1e-9) << i;
  EXPECT_TRUE(b.recorder.has("station stopping"));
}


TEST(RunEngine, ALinkOutageSuspendsAndTheRunResumesByItselfWhenItClears) {
  Bench b(kPlanText, outage(60.0, 90.0));
  const RunSummary sum = b.run({});
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  EXPECT_EQ(sum.suspensions, 1u);
  EXPECT_TRUE(b.recorder.has("suspended: chamber link lost"));
  EXPECT_TRUE(b.recorder.has("running: condition cleared"));
  // Sampling continued through the suspension: no deadline missed.
  EXPECT_EQ(sum.missed_deadlines, 0u);
}

TEST(RunEngine, ALinkOutageAbortsWhenThePlanSaysNotToResume) {
  std::string text = kPlanText;
  text.replace(text.find("resume_when_clear = true"), 24, "resume_when_clear = false");
  Bench b(text, outage(60.0, 1e9));
  const RunSummary sum = b.run({});
  EXPECT_EQ(sum.final_state, RunState::aborted);
  EXPECT_NE(sum.reason.find("resume_when_clear = false"), std::string::npos) << sum.reason;
}

TEST(RunEngine, AResumedRunContinuesTheGridAndTheSegmentInProgress) {
  Bench b;
  EngineOptions o;
  ResumePoint r;
  r.next_sample = 50;          // data ended at sample 49 (t = 98 s)
  r.segment_index = 0;         // in the ramp
  r.segment_elapsed_s = 40.0;
  r.samples_before = 50;
  o.resume = r;
  o.epoch_s = b.clock.now_s() - 50 * 2.0;
  const RunSummary sum = b.run(o);
  ASSERT_EQ(sum.final_state, RunState::completed) << sum.reason;
  ASSERT_FALSE(b.recorder.samples.empty());
  EXPECT_EQ(b.recorder.samples.front().seq, 50u);
  EXPECT_DOUBLE_EQ(b.recorder.samples.front().time_s, 100.0);
  for (std::size_t i = 1; i < b.recorder.samples.size(); ++i)
    ASSERT_EQ(b.recorder.samples[i].seq, b.recorder.samples[i - 1].seq + 1);
  EXPECT_LE(b.recorder.samples.front().segment, 1);  // still the ramp (0 while preconditioning)
  EXPECT_EQ(b.recorder.samples.back().segment, 2);   // ended in the hold
}

TEST(RemainingTimeline, ShortensTheHoldInProgressAndKeepsEverythingAfterIt) {
  Bench b;
  std::vector<int> origin;
  auto tl = remaining_timeline(b.plan, 1, 25.0, 24.0, origin);
  ASSERT_TRUE(tl.has_value()) << tl.error().message;
  ASSERT_EQ(tl.value().segments.size(), 1u);
  EXPECT_DOUBLE_EQ(tl.value().segments[0].spec.duration_s, 35.0);
  EXPECT_EQ(origin, std::vector<int>{1});
  EXPECT_DOUBLE_EQ(tl.value().start_temp_c, 25.0);  // a hold restarts at its own temperature
  auto all = remaining_timeline(b.plan, 0, 10.0, 21.0, origin);
  ASSERT_TRUE(all.has_value());
  EXPECT_EQ(origin, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(all.value().start_temp_c, 21.0);  // a ramp restarts where the devices are
  EXPECT_FALSE(remaining_timeline(b.plan, 7, 0.0, 20.0, origin).has_value());
}

}  // namespace
}  // namespace ats::station
