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

struct Stored {
  db::RunRecord run;
  std::vector<db::Sample> samples;
  std::vector<db::EventRecord> events;
  std::string integrity;
};

Stored read_store(const fs::path& db_path) {
  Stored s;
  auto d = db::Database::open(db_path);
  EXPECT_TRUE(d.has_value());
  if (!d) return s;
  auto runs = db::Statement::prepare(d.value(), "SELECT id FROM runs");
  std::vector<db::RowId> ids;
  while (runs.value().step_row()) ids.push_back(runs.value().column_int(0));
  EXPECT_EQ(ids.size(), 1u) << "one run in the store, resumed or not";
  if (ids.empty()) return s;
  s.run = db::find_run(d.value(), ids[0]).value();
  s.samples = db::read_samples(d.value(), ids[0]).value();
  s.events = db::events_for_run(d.value(), ids[0]).value();
  auto ic = db::Statement::prepare(d.value(), "PRAGMA integrity_check");
  if (ic.value().step_row()) s.integrity = ic.value().column_text(0);
  return s;
}

/// Sample indices k = seq / R with their reading counts.
std::map<std::int64_t, int> readings_per_tick(const std::vector<db::Sample>& samples) {
  std::map<std::int64_t, int> ticks;
  for (const auto& s : samples) ++ticks[s.seq / kReadingsPerSample];
  return ticks;
}

bool has_event(const Stored& s, db::EventKind kind, const std::string& prefix) {
  for (const auto& e : s.events)
    if (e.kind == kind && e.message.rfind(prefix, 0) == 0) return true;
  return false;
}

std::string event_dump(const Stored& s) {
  std::string out;
  for (const auto& e : s.events) out += std::to_string(e.time_s) + " " + std::string(db::to_string(e.kind)) + " " + e.message + "\n";
  return out;
}

/// Every sample index from 0 to the last is present with all its readings.
void expect_complete_grid(const Stored& s) {
  const auto ticks = readings_per_tick(s.samples);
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

TEST(RunEndToEnd, AKilledRunResumesWithTheSameGuidAndNeitherDuplicatesNorLosesSamples) {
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
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(kRunTimeout_s);
  std::int64_t committed = 0;
  while (committed < kKillAfterReadings && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!fs::exists(db)) continue;
    auto watch = db::Database::open(db, db::OpenOptions{.migrate = false, .read_only = true});
    if (!watch) continue;
    auto n = db::count_samples(watch.value(), 1);
    if (n) committed = n.value();
  }
  ASSERT_GE(committed, kKillAfterReadings) << read_file(dir / "out1.txt");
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
  expect_complete_grid(after);  // the grid continues right after the last stored sample
  EXPECT_GT(after.samples.back().seq / kReadingsPerSample, last_k_before);
  EXPECT_TRUE(has_event(after, db::EventKind::info, "resumed")) << event_dump(after);
  // The hold went on with what remained of it (restarting it would add the
  // time already held, ~the kill time, on top).
  constexpr double kLongProfile_s = 150.0 + 3600.0;
  EXPECT_GE(after.samples.back().time_s, kLongProfile_s);
  EXPECT_LE(after.samples.back().time_s, kLongProfile_s + kProfileSlack_s);
  // The samples stored before the kill are unchanged.
  for (std::size_t i = 0; i < before.samples.size(); ++i) {
    ASSERT_EQ(after.samples[i].seq, before.samples[i].seq);
    ASSERT_EQ(after.samples[i].raw_value, before.samples[i].raw_value);
  }
}

/// Drop every controller reply from sim time from_s until to_s (the control block still answers).
std::thread inject_outage(station::VirtualRig& rig, double from_s, double to_s, std::atomic<bool>& stop) {
  return std::thread([&rig, from_s, to_s, &stop] {
    while (!stop && rig.sim_time_s() < from_s) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    rig.chamber_server().set_drop_reply_percent(100);
    while (!stop && rig.sim_time_s() < to_s) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    rig.chamber_server().set_drop_reply_percent(0);
  });
}

TEST(RunEndToEnd, AChamberLinkOutageSuspendsTheRunAndItResumesWhenTheLinkIsBack) {
  test::TempDir dir("ats-e2e");
  const fs::path plan = write_plan(dir.path());
  auto rig = start_rig(plan);
  ASSERT_TRUE(rig);
  std::atomic<bool> stop{false};
  // 30 s of outage, well past outage_to_safe_s = 6 s.
  std::thread fault = inject_outage(*rig, 60.0, 90.0, stop);
  const fs::path db = dir / "ats.db";
  const int code = wait_exit(spawn_ats(run_args(plan, db, *rig), dir / "out.txt"));
  stop = true;
  fault.join();
  ASSERT_EQ(code, 0) << read_file(dir / "out.txt");
  const Stored s = read_store(db);
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_TRUE(has_event(s, db::EventKind::state, "suspended: chamber link lost")) << event_dump(s);
  EXPECT_TRUE(has_event(s, db::EventKind::state, "running: condition cleared")) << event_dump(s);
  EXPECT_TRUE(has_event(s, db::EventKind::fault, "safe state")) << event_dump(s);
  expect_complete_grid(s);  // sampling went on through the suspension
}

TEST(RunEndToEnd, AChamberLinkOutageAbortsCleanlyWhenThePlanSaysNotToResume) {
  test::TempDir dir("ats-e2e");
  const fs::path plan = write_plan(dir.path(), [](std::string& t) {
    t.replace(t.find("resume_when_clear = true"), std::string("resume_when_clear = true").size(),
              "resume_when_clear = false");
  });
  auto rig = start_rig(plan);
  ASSERT_TRUE(rig);
  std::atomic<bool> stop{false};
  std::thread fault = inject_outage(*rig, 60.0, 1e9, stop);
  const fs::path db = dir / "ats.db";
  const int code = wait_exit(spawn_ats(run_args(plan, db, *rig), dir / "out.txt"));
  stop = true;
  fault.join();
  EXPECT_EQ(code, 3) << read_file(dir / "out.txt");
  const Stored s = read_store(db);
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
