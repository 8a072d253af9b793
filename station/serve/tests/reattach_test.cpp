// reattach_test.cpp — the supervisor finds runs by their lease in the database: a
// lease whose holder lives becomes a live run it watches, whoever started it; a
// lease whose holder is gone is an interrupted run, not a running one.
//
// The holder here is a child process that only sleeps (the lease row is what `ats
// run` would write for itself): what is tested is the supervisor's reading of the
// lease, not the station. serve_http_test.cpp and test_serve_reattach.py do it with
// real runs.
#include "ats/db/leases.hpp"
#include "ats/db/repository.hpp"
#include "ats/station/serve/run_leases.hpp"
#include "ats/station/serve/supervisor.hpp"
#include "ats/test/child.hpp"
#include "ats/test/temp_dir.hpp"
#include "stored_run.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <functional>
#include <thread>

namespace ats::station::serve {
namespace reattach_test {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

/// How long the watcher may take to notice a change: a few of its 250 ms waits and
/// 100 ms database polls on a loaded 2-core machine.
constexpr auto kNotice = 10s;

bool eventually(const std::function<bool()>& what) {
  for (auto end = std::chrono::steady_clock::now() + kNotice; std::chrono::steady_clock::now() < end;) {
    if (what()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return what();
}

bool has_line(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(), [&](const auto& l) { return l.find(text) != std::string::npos; });
}

struct Store {
  test::TempDir dir{"ats-reattach"};
  fs::path db_path = dir.path() / "ats.db";
  stored_run::Run run = stored_run::write_run(db_path, stored_run::demo_plan(), 3);
  db::Database db = db::Database::open(db_path).value();
  std::string guid = db::find_run(db, run.id).value().guid;

  void lease_for(const db::ProcessIdentity& holder) {
    db::NewSession n;
    n.run_id = run.id;
    n.holder = holder;
    n.axis.clock = "real";
    auto got = db::acquire_run_lease(db, n);
    ASSERT_TRUE(got) << got.error().message;
  }
  std::unique_ptr<Supervisor> supervisor() {
    SupervisorOptions o;
    o.db_path = db_path;
    o.state_dir = dir.path() / "serve";
    o.ats_program = "/nonexistent/ats";  // these tests start nothing
    o.db_poll = 100ms;
    auto s = Supervisor::open(o);
    EXPECT_TRUE(s) << s.error().message;
    return std::move(s).value();
  }
  json stored_snapshot() {
    auto snap = snapshot_of_stored_run(db, run.id);
    EXPECT_TRUE(snap) << snap.error().message;
    return snap ? snap.value() : json();
  }
};

/// The identity of a process that has exited, as its lease row keeps it.
db::ProcessIdentity gone_process() {
  test::Child c = test::Child::spawn("/bin/true", {});
  db::ProcessIdentity who = db::process_identity(c.pid());
  EXPECT_EQ(c.wait(), 0);
  if (who.process_start.empty()) who.process_start = "boot/1";  // it may have exited before /proc was read
  return who;
}

TEST(Reattach, ALeaseHeldByALiveProcessIsALiveRunThatFollowsTheStoreAndHoldsItsChamber) {
  Store s;
  test::Child holder = test::Child::spawn("/bin/sleep", {"60"});
  s.lease_for(db::process_identity(holder.pid()));
  auto sup = s.supervisor();

  const auto lines = sup->reattach();
  EXPECT_TRUE(has_line(lines, "re-attached to run " + s.guid + " (pid " + std::to_string(holder.pid()) +
                                  ", started outside this ats serve)"))
      << ::testing::PrintToString(lines);
  ASSERT_TRUE(eventually([&] { return sup->is_live(s.run.id); }));
  const json live = sup->live_runs();
  ASSERT_EQ(live.size(), 1u);
  EXPECT_EQ(live[0]["guid"], s.guid);
  EXPECT_EQ(live[0]["pid"], holder.pid());
  EXPECT_EQ(live[0]["status"], "running");
  // Its chamber is taken: the plan stored with the run says which.
  EXPECT_NE(sup->busy_with(resources_of(s.run.plan)).find("is in use by run " + std::to_string(s.run.id)), std::string::npos)
      << sup->busy_with(resources_of(s.run.plan));

  // What the run writes to the store reaches the live view.
  stored_run::add_event(s.db_path, s.run.id, 40.0, db::EventKind::state, "segment 2 ramp to 60 C");
  EXPECT_TRUE(eventually([&] {
    const auto snap = sup->live_snapshot(s.run.id);
    return snap && (*snap)["events"].dump().find("segment 2 ramp to 60 C") != std::string::npos;
  }));
  // A second scan does not watch it twice.
  EXPECT_FALSE(has_line(sup->reattach(), "re-attached to run " + s.guid));
  EXPECT_EQ(sup->live_runs().size(), 1u);

  // WHEN its holder dies without ending the run THEN it leaves the live set as interrupted.
  holder.signal(SIGKILL);
  (void)holder.wait();
  ASSERT_TRUE(eventually([&] { return !sup->is_live(s.run.id); }));
  const json snap = s.stored_snapshot();
  EXPECT_EQ(snap["run"]["status"], "interrupted");
  EXPECT_EQ(snap["state"], "interrupted");
  EXPECT_EQ(snap["note"], "interrupted — resume with `ats run --resume " + s.guid + "`");
  EXPECT_TRUE(snap["ended"].get<bool>());
}

TEST(Reattach, AStaleLeaseAtStartUpIsAnInterruptedRunToResumeNotARunningOne) {
  Store s;
  s.lease_for(gone_process());
  auto sup = s.supervisor();
  const auto lines = sup->reattach();
  EXPECT_TRUE(has_line(lines, "run " + s.guid + " interrupted — resume with `ats run --resume " + s.guid + "`"))
      << ::testing::PrintToString(lines);
  EXPECT_FALSE(has_line(lines, "re-attached"));
  std::this_thread::sleep_for(2 * kLeaseScan);  // the watcher's own scans adopt nothing either
  EXPECT_FALSE(sup->is_live(s.run.id));
  EXPECT_TRUE(sup->live_runs().empty());
  EXPECT_TRUE(sup->busy_with(resources_of(s.run.plan)).empty()) << "a dead run holds no chamber";

  auto leased = leased_runs(s.db, db::unix_now_s());
  ASSERT_TRUE(leased);
  EXPECT_TRUE(leased.value().live.empty());
  ASSERT_EQ(leased.value().stale.size(), 1u);
  const json card = interrupted_json(s.db, leased.value().stale[0], db::unix_now_s());
  EXPECT_EQ(card["run_id"], s.run.id);
  EXPECT_EQ(card["status"], "running") << "the store still says running; the page says interrupted";
  EXPECT_EQ(card["note"], interrupted_note(s.guid));

  const json snap = s.stored_snapshot();
  EXPECT_EQ(snap["run"]["status"], "interrupted");
  EXPECT_EQ(snap["ended_why"], interrupted_note(s.guid));
}

TEST(Reattach, AStaleLeaseOfACompletedRunIsNeitherLiveNorInterrupted) {
  Store s;
  s.lease_for(gone_process());
  stored_run::set_status(s.db_path, s.run.id, db::RunStatus::completed);
  auto leased = leased_runs(s.db, db::unix_now_s());
  ASSERT_TRUE(leased);
  EXPECT_TRUE(leased.value().live.empty());
  EXPECT_TRUE(leased.value().stale.empty());
  EXPECT_EQ(s.stored_snapshot()["run"]["status"], "completed");
}

}  // namespace reattach_test
}  // namespace ats::station::serve
