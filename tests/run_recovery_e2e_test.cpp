// End-to-end recovery of `ats run` over real links (the rig's Modbus TCP and
// ptys): a rig killed and restarted mid-run, one owner per run and per
// instrument, resumes that append (time axis, chamber log, pause, summary,
// stored endpoint), and a scan with one loose cable. The station is always a
// child process; the rig is in this process (stepped time) or an `ats rig`
// child (scaled time) when it must be killed.
#include "ats/db/database.hpp"
#include "ats/db/leases.hpp"
#include "ats/station/rig/rig.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/run_store.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

namespace fs = std::filesystem;
using namespace ats;
using namespace std::chrono_literals;

namespace run_recovery_e2e {

// e2e-short.toml: 2 devices × 2 positions, sampled every 2 s.
constexpr std::int64_t kReadingsPerSample = 4;
constexpr double kInterval_s = 2.0;
constexpr auto kRunLimit = 240s;

/// The e2e plan in `dir` with [recovery] settings that keep the tests short
/// and a hold of `hold_s` (long: the run lasts while the test acts on it).
fs::path plan_in(const fs::path& dir, int hold_s = 3600) {
  return test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", [&](std::string& t) {
    test::replace_all(t, "duration_s = 60", "duration_s = " + std::to_string(hold_s));
    t += "\n[recovery]\nclear_for_s = 10\nreconnect_min_s = 1\nreconnect_max_s = 4\n";
  });
}

test::Child station(const std::vector<std::string>& args, const fs::path& out) {
  test::SpawnOptions o;
  o.stdout_path = out;
  o.merge_stderr = true;
  return test::Child::spawn_ats(args, o);
}

std::vector<std::string> run_args(const fs::path& plan, const fs::path& db, const std::string& chamber) {
  return {"run", plan.string(), "--db", db.string(), "--json", "--chamber", chamber};
}

std::vector<std::string> resume_args(const std::string& guid, const fs::path& db) {
  return {"run", "--resume", guid, "--db", db.string(), "--json"};
}

bool wait_samples(const fs::path& db, std::int64_t readings) {
  return test::wait_for_count(db, "SELECT count(*) FROM samples", readings, kRunLimit);
}

/// Wait until `out` holds a JSON line {"type":"state","state":STATE}.
bool wait_state_line(const fs::path& out, const std::string& state, std::chrono::milliseconds limit = kRunLimit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    for (const auto& j : test::json_lines_where(test::read_file(out), "type", "state"))
      if (j.value("state", "") == state) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

/// The e2e plan (plan_in), its rig in this process and `ats run` on it
/// (output in dir/out1.txt), once the run has stored `samples` samples.
struct LiveRun {
  fs::path plan;
  std::unique_ptr<station::VirtualRig> rig;
  fs::path db;
  std::optional<test::Child> first;
  bool ready = false;  ///< the rig started and the samples were stored in time
  std::string chamber() const { return rig->endpoints().chamber; }
};

LiveRun start_live(const test::TempDir& dir, std::int64_t samples) {
  LiveRun r;
  r.plan = plan_in(dir.path());
  r.rig = test::start_rig(r.plan);
  if (!r.rig) return r;
  r.db = dir / "ats.db";
  r.first.emplace(station(run_args(r.plan, r.db, r.chamber()), dir / "out1.txt"));
  r.ready = wait_samples(r.db, samples * kReadingsPerSample);
  if (!r.ready) ADD_FAILURE() << "no " << samples << " samples stored: " << test::read_file(dir / "out1.txt");
  return r;
}

std::string hostname() {
  char h[256] = {};
  ::gethostname(h, sizeof h - 1);
  return h;
}

TEST(RunRecovery, ARigKilledAndRestartedMidRunIsReconnectedAndTheRunCompletesOnItsOwnWithTheGapAsAnEvent) {
  test::TempDir dir("ats-recovery");
  const fs::path plan = plan_in(dir.path(), 60);
  // Scaled time: simulated time goes on while the rig is away, as it would.
  // ×120 keeps the whole run near 3 s of wall time. The state file brings the
  // restarted rig's chamber back as it was (setpoint, loop on, temperatures).
  const std::vector<std::string> rig_args{"--time-scale", "120", "--port", "0", "--state", (dir / "rig-state.json").string()};
  auto rig = test::spawn_rig(plan, rig_args);
  ASSERT_TRUE(rig);
  const fs::path db = dir / "ats.db";
  test::Child st = station(run_args(plan, db, rig->chamber()), dir / "out.txt");
  ASSERT_TRUE(wait_samples(db, 10 * kReadingsPerSample)) << test::read_file(dir / "out.txt");

  rig->child.signal(SIGKILL);  // chamber, scanner and positioner gone at once
  ASSERT_EQ(rig->child.wait(10s), -SIGKILL);
  // Its pty links go as an unplugged adapter's device node does: left in place, they
  // point at pseudo-terminal numbers the kernel hands to the next rig — another
  // test's, under ctest -j — and the healing station would open and lock that one.
  for (const char* link : {"scanner", "positioner"}) fs::remove(dir / link);
  std::this_thread::sleep_for(250ms);  // 30 s of simulated time: past outage_to_safe_s = 6 s
  std::vector<std::string> again = rig_args;
  again[3] = std::to_string(rig->port());  // the same endpoint
  auto back = test::spawn_rig(plan, again);
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->ready.value("restored", false)) << back->ready.dump();

  const int code = st.wait(kRunLimit);
  const test::StoredRun s = test::read_stored_run(db);
  ASSERT_EQ(code, 0) << s.event_dump();
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_EQ(s.integrity, "ok");
  for (const char* what : {"scanner link lost", "positioner link lost"})
    EXPECT_TRUE(s.has_event(db::EventKind::fault, what)) << what << "\n" << s.event_dump();
  for (const char* what : {"scanner link restored after", "positioner link restored after"})
    EXPECT_TRUE(s.has_event(db::EventKind::info, what)) << what << "\n" << s.event_dump();
  EXPECT_TRUE(s.has_event(db::EventKind::state, "suspended:")) << s.event_dump();
  const db::EventRecord* cleared = s.find_event(db::EventKind::state, "running: condition cleared after");
  ASSERT_NE(cleared, nullptr) << s.event_dump();
  EXPECT_NE(cleared->message.find("suspended at"), std::string::npos) << "the gap: when it began and how long";
  // Readings before and after the gap; none stored twice, all on the grid.
  const auto ticks = s.readings_per_tick(kReadingsPerSample);
  ASSERT_FALSE(ticks.empty());
  EXPECT_LT(ticks.begin()->first * kInterval_s, 40.0);
  EXPECT_GT(ticks.rbegin()->first * kInterval_s, cleared->time_s);
}

TEST(RunRecovery, ASecondResumeOfARunALiveProcessDrivesIsRefusedNamingItAndTheLiveRunLosesNothing) {
  test::TempDir dir("ats-recovery");
  LiveRun live = start_live(dir, 20);
  ASSERT_TRUE(live.ready);
  const fs::path& db = live.db;
  test::Child& first = *live.first;
  const auto run_line = test::last_json_line_where(test::read_file(dir / "out1.txt"), "type", "run");
  ASSERT_TRUE(run_line) << "ats run --json says which run it drives first";
  const std::string guid = run_line->value("guid", "");
  EXPECT_EQ(run_line->value("pid", 0L), static_cast<long>(first.pid()));

  // What another process (ats serve) sees: the run is leased by `first`.
  {
    auto watch = db::Database::open(db, db::OpenOptions{.migrate = false, .read_only = true}).value();
    auto leases = db::active_leases(watch).value();
    ASSERT_EQ(leases.size(), 1u);
    EXPECT_EQ(leases[0].guid, guid);
    EXPECT_EQ(leases[0].holder.pid, static_cast<long>(first.pid()));
    EXPECT_FALSE(db::lease_is_stale(leases[0], db::unix_now_s()));
  }
  const test::Ran second = test::run_ats(resume_args(guid, db), {}, kRunLimit);
  EXPECT_EQ(second.code, 3) << second.out << second.err;
  EXPECT_NE(second.err.find("is held by pid " + std::to_string(first.pid()) + " on host " + hostname()),
            std::string::npos)
      << second.err;

  first.signal(SIGTERM);
  EXPECT_EQ(first.wait(kRunLimit), 3) << test::read_file(dir / "out1.txt");
  const test::StoredRun s = test::read_stored_run(db);
  EXPECT_EQ(s.run.status, db::RunStatus::interrupted);
  EXPECT_EQ(s.sessions.size(), 1u) << "the refused process opened no session";
  for (const auto& e : s.events)
    EXPECT_NE(e.kind, db::EventKind::fault) << "the live run lost nothing: " << e.message;
  for (const auto& [k, n] : s.readings_per_tick(kReadingsPerSample)) EXPECT_EQ(n, kReadingsPerSample) << "sample " << k;
}

TEST(RunRecovery, ASecondRunOnAScannerAnotherRunHoldsIsRefusedNamingTheHolderBeforeAnyRunIsCreated) {
  test::TempDir dir("ats-recovery");
  LiveRun live = start_live(dir, 5);
  ASSERT_TRUE(live.ready);
  test::Child& first = *live.first;
  const test::Ran second = test::run_ats(run_args(live.plan, dir / "other.db", live.chamber()), {}, kRunLimit);
  EXPECT_EQ(second.code, 3) << second.out << second.err;
  EXPECT_NE(second.err.find("in use by pid " + std::to_string(first.pid())), std::string::npos) << second.err;
  if (fs::exists(dir / "other.db")) {
    auto other = db::Database::open(dir / "other.db").value();
    EXPECT_EQ(other.query_int("SELECT count(*) FROM runs").value(), 0) << "refused before a run record is made";
  }
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait(kRunLimit), 3);
}

TEST(RunRecovery, AKilledStationsLeaseIsTakenOverAndTheResumeAppendsOnOneTimeAxisWithoutRewritingAnyRow) {
  test::TempDir dir("ats-recovery");
  const fs::path plan = plan_in(dir.path(), 60);
  // On stepped time the station goes through 600 s of safe hold (the default
  // recover_within_s too) in about a second: far more, so that the first
  // session is still suspended, not aborted, when it is killed.
  std::string text = test::read_file(plan);
  test::replace_all(text, "safe_hold_s = 600", "safe_hold_s = 86400");
  test::write_file(plan, text);
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  const fs::path db = dir / "ats.db";
  // Every channel reads overload: no sample is stored, the run suspends
  // (no device temperature) and writes only its chamber log.
  for (int ch : {101, 102, 103, 104, 105}) rig->scanner_server().set_open_channel(ch, -1);
  test::Child first = station(run_args(plan, db, rig->endpoints().chamber), dir / "out1.txt");
  ASSERT_TRUE(test::wait_for_count(db, "SELECT count(*) FROM chamber_log", 30, kRunLimit)) << test::read_file(dir / "out1.txt");
  first.signal(SIGKILL);
  ASSERT_EQ(first.wait(kRunLimit), -SIGKILL);
  const test::StoredRun before = test::read_stored_run(db);
  ASSERT_TRUE(before.samples.empty());
  ASSERT_TRUE(before.has_event(db::EventKind::state, "suspended:")) << before.event_dump();
  double last_before_s = 0.0;
  for (const auto& c : before.chamber_log) last_before_s = std::max(last_before_s, c.time_s);
  for (const auto& e : before.events) last_before_s = std::max(last_before_s, e.time_s);

  for (int ch : {101, 102, 103, 104, 105}) rig->scanner_server().set_open_channel(ch, 0);  // cables fixed
  // No --chamber: the resume reuses the endpoint the run used (the rig's free port, not the plan's).
  const int code = station(resume_args(before.run.guid, db), dir / "out2.txt").wait(kRunLimit);
  const std::string out2 = test::read_file(dir / "out2.txt");
  ASSERT_EQ(code, 0) << out2;
  const test::StoredRun after = test::read_stored_run(db);
  EXPECT_EQ(after.run.status, db::RunStatus::completed);
  EXPECT_EQ(after.integrity, "ok");

  // One owner: the dead process's lease was taken over, with an event.
  ASSERT_EQ(after.sessions.size(), 2u);
  EXPECT_EQ(after.sessions[0].end_reason.rfind("taken over", 0), 0u) << after.sessions[0].end_reason;
  EXPECT_TRUE(after.has_event(db::EventKind::warning, "lease of pid " + std::to_string(first.pid())))
      << after.event_dump();
  EXPECT_EQ(after.sessions[1].end_reason, "completed");

  // No stored row rewritten: the first session's chamber log is as it was.
  ASSERT_GE(after.chamber_log.size(), before.chamber_log.size());
  for (std::size_t i = 0; i < before.chamber_log.size(); ++i) {
    ASSERT_EQ(after.chamber_log[i].time_s, before.chamber_log[i].time_s);
    ASSERT_EQ(after.chamber_log[i].setpoint_c, before.chamber_log[i].setpoint_c) << "row at " << before.chamber_log[i].time_s;
    ASSERT_EQ(after.chamber_log[i].air_temp_c, before.chamber_log[i].air_temp_c) << "row at " << before.chamber_log[i].time_s;
  }
  // The time axis goes on: the resume and every later row come after what was stored.
  const db::EventRecord* resumed = after.find_event(db::EventKind::info, "resumed");
  ASSERT_NE(resumed, nullptr) << after.event_dump();
  EXPECT_GT(resumed->time_s, 0.0) << "the resumed event carries the time it happened";
  EXPECT_GE(resumed->time_s, last_before_s);
  for (const auto& smp : after.samples) ASSERT_GT(smp.time_s, last_before_s);
  // The summary counts the whole run: every sample taken has its chamber_log row.
  const auto summary = test::last_json_line_where(out2, "type", "summary");
  ASSERT_TRUE(summary) << out2;
  EXPECT_EQ(summary->value("samples", 0UL), after.chamber_log.size());
  EXPECT_LT(summary->value("session_samples", 0UL), after.chamber_log.size());
}

TEST(RunRecovery, APausedRunStoppedWithSigtermResumesPaused) {
  test::TempDir dir("ats-recovery");
  LiveRun live = start_live(dir, 5);
  ASSERT_TRUE(live.ready);
  const fs::path& db = live.db;
  test::Child& first = *live.first;
  first.signal(SIGUSR1);
  ASSERT_TRUE(wait_state_line(dir / "out1.txt", "paused")) << test::read_file(dir / "out1.txt");
  first.signal(SIGTERM);
  ASSERT_EQ(first.wait(kRunLimit), 3);
  const std::string guid = test::last_json_line_where(test::read_file(dir / "out1.txt"), "type", "run")->value("guid", "");

  test::Child second = station(resume_args(guid, db), dir / "out2.txt");
  ASSERT_TRUE(wait_state_line(dir / "out2.txt", "paused")) << test::read_file(dir / "out2.txt");
  second.signal(SIGTERM);
  EXPECT_EQ(second.wait(kRunLimit), 3);
  const test::StoredRun s = test::read_stored_run(db);
  EXPECT_TRUE(s.has_event(db::EventKind::state, "paused: operator pause in force when the run stopped")) << s.event_dump();
  EXPECT_FALSE(s.has_event(db::EventKind::state, "running: operator resume")) << "nobody resumed it";
}

TEST(RunRecovery, AResumeWhoseStoredChamberDoesNotAnswerSaysWhereTheEndpointCameFromAndHowToChangeIt) {
  test::TempDir dir("ats-recovery");
  LiveRun live = start_live(dir, 5);
  ASSERT_TRUE(live.ready);
  const std::string chamber = live.chamber();
  const fs::path& db = live.db;
  live.first->signal(SIGTERM);
  ASSERT_EQ(live.first->wait(kRunLimit), 3);
  live.rig.reset();  // the rig is gone: nothing answers at the stored endpoint
  const std::string guid = test::read_stored_run(db).run.guid;
  const test::Ran again = test::run_ats(resume_args(guid, db), {}, kRunLimit);
  EXPECT_EQ(again.code, 3) << again.out << again.err;
  EXPECT_NE(again.err.find(chamber), std::string::npos) << "names the endpoint it tried: " << again.err;
  EXPECT_NE(again.err.find("(the endpoint the run used, stored with it; --chamber ENDPOINT overrides it)"),
            std::string::npos)
      << again.err;
  const test::StoredRun s = test::read_stored_run(db);
  ASSERT_EQ(s.sessions.size(), 2u);
  EXPECT_EQ(s.sessions[1].end_reason.rfind("links not opened", 0), 0u) << "the failed resume gave its lease back";
  EXPECT_EQ(s.run.status, db::RunStatus::interrupted);
}

TEST(RunRecovery, OneLooseCableLosesOnlyItsDevicesReadingsWhichIsInconclusiveAndTheRunCompletes) {
  test::TempDir dir("ats-recovery");
  const fs::path plan = test::place_plan(dir.path(), "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e");
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  rig->scanner_server().set_open_channel(103, -1);  // E2E-0002's output
  const fs::path db = dir / "ats.db";
  const int code = station(run_args(plan, db, rig->endpoints().chamber), dir / "out.txt").wait(kRunLimit);
  const std::string out = test::read_file(dir / "out.txt");
  ASSERT_EQ(code, 0) << "inconclusive is not a failed device\n" << out;
  const test::StoredRun s = test::read_stored_run(db);
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  const auto ticks = s.readings_per_tick(kReadingsPerSample);
  ASSERT_FALSE(ticks.empty());
  for (const auto& [k, n] : ticks) EXPECT_EQ(n, 2) << "sample " << k << ": E2E-0001 at both positions, E2E-0002 missing";
  EXPECT_TRUE(s.has_event(db::EventKind::fault, "channel 103 (E2E-0002 output) faulted at sample 0")) << s.event_dump();
  std::map<std::string, std::string> verdicts;
  for (const auto& v : test::json_lines_where(out, "type", "verdict")) verdicts[v.value("serial", "")] = v.value("verdict", "");
  EXPECT_EQ(verdicts["E2E-0001"], "pass") << out;
  EXPECT_EQ(verdicts["E2E-0002"], "inconclusive") << out;
}

}  // namespace run_recovery_e2e
