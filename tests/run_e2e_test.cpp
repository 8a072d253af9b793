// End-to-end: `ats run` (a child process) against the virtual rig (in this
// process, stepped time), with fixtures/plans/e2e-short.toml. Checks what the
// database holds afterwards: samples, events, run status.
#include "ats/db/database.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/rig/rig.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/run_store.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using namespace ats;

namespace run_e2e {

using test::read_file;
using test::start_rig;

// Readings per sample in e2e-short.toml: 2 devices × 2 positions.
constexpr std::int64_t kReadingsPerSample = 4;
constexpr double kInterval_s = 2.0;
// Nominal profile: ramp 5 °C at 2 °C/min (150 s) + hold 60 s.
constexpr double kNominalProfile_s = 210.0;
// Allowance beyond it: preconditioning (devices start at +20 °C, so short),
// the cascade finishing its ramp, a suspension in the fault tests.
constexpr double kProfileSlack_s = 240.0;
// Wall time any one `ats run` may take before the test gives up.
constexpr int kRunTimeout_s = 240;

/// The e2e plan with its device paths moved into `dir`, after `edit`.
fs::path write_plan(const fs::path& dir, const std::function<void(std::string&)>& edit = {}) {
  return test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", edit);
}

/// `ats run ARGS` with stdout+stderr in `out`.
test::Child spawn_ats(const std::vector<std::string>& args, const fs::path& out) {
  test::SpawnOptions o;
  o.stdout_path = out;
  o.merge_stderr = true;
  return test::Child::spawn_ats(args, o);
}

int wait_exit(test::Child&& child) { return child.wait(std::chrono::seconds(kRunTimeout_s)); }

std::vector<std::string> run_args(const fs::path& plan, const fs::path& db, const station::VirtualRig& rig) {
  return {"run", plan.string(), "--db", db.string(), "--json", "--chamber", rig.endpoints().chamber};
}

using Stored = test::StoredRun;

Stored read_store(const fs::path& db_path) {
  Stored s = test::read_stored_run(db_path);
  EXPECT_EQ(s.run_count, 1u) << "one run in the store, resumed or not";
  return s;
}

bool has_event(const Stored& s, db::EventKind kind, const std::string& prefix) { return s.has_event(kind, prefix); }

std::string event_dump(const Stored& s) { return s.event_dump(); }

/// Every sample index from 0 to the last is present with all its readings.
void expect_complete_grid(const Stored& s) {
  const auto ticks = s.readings_per_tick(kReadingsPerSample);
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.begin()->first, 0);
  EXPECT_EQ(static_cast<std::int64_t>(ticks.size()), ticks.rbegin()->first + 1) << "no sample index is missing";
  for (const auto& [k, n] : ticks) EXPECT_EQ(n, kReadingsPerSample) << "sample " << k;
  for (const auto& smp : s.samples)
    ASSERT_DOUBLE_EQ(smp.time_s, static_cast<double>(smp.seq / kReadingsPerSample) * kInterval_s) << "seq " << smp.seq;
}

TEST(RunEndToEnd, AShortPlanRunsToCompletionAndTheStoreHoldsItsSamplesEventsAndStatus) {
  test::TempDir dir("ats-e2e");
  const fs::path plan = write_plan(dir.path());
  auto rig = start_rig(plan);
  ASSERT_TRUE(rig);
  const fs::path db = dir / "ats.db";
  const int code = wait_exit(spawn_ats(run_args(plan, db, *rig), dir / "out.txt"));
  const std::string out = read_file(dir / "out.txt");
  ASSERT_EQ(code, 0) << out;

  const Stored s = read_store(db);
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_EQ(s.integrity, "ok");
  expect_complete_grid(s);
  const double last_s = s.samples.back().time_s;
  EXPECT_GE(last_s, kNominalProfile_s);
  EXPECT_LE(last_s, kNominalProfile_s + kProfileSlack_s);
  for (const char* state : {"preparing:", "connecting:", "preconditioning:", "running:", "finishing:", "completed:"})
    EXPECT_TRUE(has_event(s, db::EventKind::state, state)) << state << "\n" << event_dump(s);
  EXPECT_NE(out.find("\"type\":\"verdict\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"status\":\"completed\""), std::string::npos) << out;
}

TEST(RunEndToEnd, AKilledRunResumesWithTheSameGuidOnOneTimeAxisAndStoresNothingTwice) {
  test::TempDir dir("ats-e2e");
  // A longer hold, so the run lasts several wall seconds and the writer has
  // committed (every second) before the kill.
  const fs::path plan = write_plan(dir.path(), [](std::string& t) {
    t.replace(t.find("duration_s = 60"), std::string("duration_s = 60").size(), "duration_s = 3600");
  });
  auto rig = start_rig(plan);
  ASSERT_TRUE(rig);
  const fs::path db = dir / "ats.db";
  test::Child station = spawn_ats(run_args(plan, db, *rig), dir / "out1.txt");
  // Kill once some samples are durable (simulated time stands still while no station runs).
  constexpr std::int64_t kKillAfterReadings = 200;
  const bool committed = test::wait_for_count(db, "SELECT count(*) FROM samples", kKillAfterReadings,
                                              std::chrono::seconds(kRunTimeout_s));
  ASSERT_TRUE(committed) << read_file(dir / "out1.txt");
  station.signal(SIGKILL);
  ASSERT_EQ(wait_exit(std::move(station)), -SIGKILL);

  const Stored before = read_store(db);
  ASSERT_EQ(before.run.status, db::RunStatus::running) << "a killed run is left running";
  ASSERT_FALSE(before.samples.empty());
  const std::int64_t last_k_before = before.samples.back().seq / kReadingsPerSample;

  std::vector<std::string> args = {"run", "--resume", before.run.guid, "--db", db.string(), "--json",
                                   "--chamber", rig->endpoints().chamber};
  const int code = wait_exit(spawn_ats(args, dir / "out2.txt"));
  ASSERT_EQ(code, 0) << read_file(dir / "out2.txt");

  const Stored after = read_store(db);
  EXPECT_EQ(after.run.guid, before.run.guid);
  EXPECT_EQ(after.run.status, db::RunStatus::completed);
  EXPECT_EQ(after.integrity, "ok");
  // The grid is whole on both sides of the interruption; between them only
  // the samples the killed process took but had not committed (its last
  // second), which the resumed session's row counts as left out: the rig's
  // clock went on while they were taken, and so does the run's time axis.
  ASSERT_EQ(after.sessions.size(), 2u);
  const std::int64_t skipped = after.sessions[1].axis.skipped_samples;
  const auto ticks = after.readings_per_tick(kReadingsPerSample);
  EXPECT_EQ(static_cast<std::int64_t>(ticks.size()) + skipped, ticks.rbegin()->first + 1)
      << "no sample index is missing but those the interruption left out";
  for (const auto& [k, n] : ticks) EXPECT_EQ(n, kReadingsPerSample) << "sample " << k;
  EXPECT_EQ(ticks.upper_bound(last_k_before)->first, last_k_before + 1 + skipped);
  for (const auto& smp : after.samples)
    ASSERT_DOUBLE_EQ(smp.time_s, static_cast<double>(smp.seq / kReadingsPerSample) * kInterval_s) << "seq " << smp.seq;
  EXPECT_TRUE(has_event(after, db::EventKind::info, "resumed")) << event_dump(after);
  // The hold went on with what remained of it: its readings in both sessions
  // together span the planned hour (restarting it would add what was held
  // before the kill on top). One interval per session boundary of slack.
  constexpr int kHoldSegment = 1;  // 0-based: ramp, hold
  double held_s = 0.0;
  for (const auto& session : {std::pair{0.0, after.sessions[1].axis.first_time_s.value_or(0.0)},
                              std::pair{after.sessions[1].axis.first_time_s.value_or(0.0), 1e18}}) {
    std::optional<double> first, last;
    for (const auto& smp : after.samples)
      if (smp.segment == kHoldSegment && smp.time_s >= session.first && smp.time_s < session.second) {
        if (!first) first = smp.time_s;
        last = smp.time_s;
      }
    if (first) held_s += *last - *first + kInterval_s;
  }
  EXPECT_NEAR(held_s, 3600.0, 2 * kInterval_s) << event_dump(after);
  // The samples stored before the kill are unchanged.
  for (std::size_t i = 0; i < before.samples.size(); ++i) {
    ASSERT_EQ(after.samples[i].seq, before.samples[i].seq);
    ASSERT_EQ(after.samples[i].raw_value, before.samples[i].raw_value);
  }
}

/// What `ats run` of the e2e plan left: its exit code, its output, the store.
struct OutageRun {
  int code = -1;
  std::string out;
  Stored store;
};

/// `ats run` of the e2e plan (changed by `edit`) in `dir` on a fresh rig while every controller
/// reply is dropped from sim time from_s until to_s (the control block still answers).
OutageRun run_through_outage(const fs::path& dir, double from_s, double to_s,
                             const std::function<void(std::string&)>& edit = {}) {
  const fs::path plan = write_plan(dir, edit);
  auto rig = start_rig(plan);
  if (!rig) {
    ADD_FAILURE() << "the rig did not start";
    return {};
  }
  std::atomic<bool> stop{false};
  std::thread fault([&rig, from_s, to_s, &stop] {
    while (!stop && rig->sim_time_s() < from_s) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    rig->chamber_server().set_drop_reply_percent(100);
    while (!stop && rig->sim_time_s() < to_s) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    rig->chamber_server().set_drop_reply_percent(0);
  });
  const fs::path db = dir / "ats.db";
  OutageRun r;
  r.code = wait_exit(spawn_ats(run_args(plan, db, *rig), dir / "out.txt"));
  stop = true;
  fault.join();
  r.out = read_file(dir / "out.txt");
  r.store = read_store(db);
  return r;
}

TEST(RunEndToEnd, AChamberLinkOutageSuspendsTheRunAndItResumesWhenTheLinkIsBack) {
  test::TempDir dir("ats-e2e");
  // 30 s of outage, well past outage_to_safe_s = 6 s.
  const OutageRun r = run_through_outage(dir.path(), 60.0, 90.0);
  ASSERT_EQ(r.code, 0) << r.out;
  const Stored& s = r.store;
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_TRUE(has_event(s, db::EventKind::state, "suspended: chamber link lost")) << event_dump(s);
  EXPECT_TRUE(has_event(s, db::EventKind::state, "running: condition cleared")) << event_dump(s);
  EXPECT_TRUE(has_event(s, db::EventKind::fault, "safe state")) << event_dump(s);
  expect_complete_grid(s);  // sampling went on through the suspension
}

TEST(RunEndToEnd, AChamberLinkOutageAbortsCleanlyWhenThePlanSaysNotToResume) {
  test::TempDir dir("ats-e2e");
  const OutageRun r = run_through_outage(dir.path(), 60.0, 1e9, [](std::string& t) {
    t.replace(t.find("resume_when_clear = true"), std::string("resume_when_clear = true").size(),
              "resume_when_clear = false");
  });
  EXPECT_EQ(r.code, 3) << r.out;
  const Stored& s = r.store;
  EXPECT_EQ(s.run.status, db::RunStatus::aborted);
  EXPECT_TRUE(has_event(s, db::EventKind::state, "suspended: chamber link lost")) << event_dump(s);
  EXPECT_TRUE(has_event(s, db::EventKind::state, "aborted: safe_state.resume_when_clear = false")) << event_dump(s);
  EXPECT_EQ(s.integrity, "ok");
}

TEST(RunEndToEnd, AnInfeasibleSamplingIntervalIsRefusedBeforeAnythingMoves) {
  test::TempDir dir("ats-e2e");
  const fs::path plan = write_plan(dir.path(), [](std::string& t) {
    t.replace(t.find("interval_s = 2"), std::string("interval_s = 2").size(), "interval_s = 0.5");
  });
  const fs::path db = dir / "ats.db";
  const int code = wait_exit(spawn_ats({"run", plan.string(), "--db", db.string()}, dir / "out.txt"));
  const std::string out = read_file(dir / "out.txt");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("interval_s"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(db)) << "a refused plan creates no store and no run record";
}

}  // namespace run_e2e
