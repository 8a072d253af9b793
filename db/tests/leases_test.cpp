// leases_test.cpp — one owner per run: sessions, the lease, stale takeover.
#include "ats/db/leases.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/test/child.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace ats::db {
namespace leases_test {

struct Store {
  test::TempDir dir{"ats-lease"};
  Database db = Database::open(dir / "ats.db").value();
  RowId run(const std::string& station = "ST-LEASE") {
    NewRun nr;
    nr.station = station;
    return create_run(db, nr).value().id;
  }
};

NewSession session_of(RowId run, const ProcessIdentity& who) {
  NewSession n;
  n.run_id = run;
  n.holder = who;
  n.axis.chamber_endpoint = "tcp://127.0.0.1:15020 unit 1";
  n.axis.clock = "real";
  n.axis.first_time_s = 0.0;
  return n;
}

/// The identity of a process that has exited (its pid is free, or reused later).
ProcessIdentity gone_process() {
  test::Child c = test::Child::spawn("/bin/true", {});
  const long pid = c.pid();
  EXPECT_EQ(c.wait(), 0);
  ProcessIdentity p = this_process();
  p.pid = pid;
  p.process_start = "no-such-boot/0";
  return p;
}

TEST(RunLease, TheFirstSessionHoldsTheLeaseAndASecondProcessIsRefusedWithItsPidAndHost) {
  Store s;
  const RowId run = s.run();
  auto first = acquire_run_lease(s.db, session_of(run, this_process()));
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first.value().session, 1);
  EXPECT_FALSE(first.value().taken_over);

  ProcessIdentity other = this_process();  // alive: it is us
  auto second = acquire_run_lease(s.db, session_of(run, other));
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().code, ErrorCode::held);
  const std::string& m = second.error().message;
  EXPECT_NE(m.find("pid " + std::to_string(this_process().pid)), std::string::npos) << m;
  EXPECT_NE(m.find("host " + this_process().host), std::string::npos) << m;
  auto leases = active_leases(s.db).value();
  ASSERT_EQ(leases.size(), 1u);
  EXPECT_EQ(leases[0].session, 1);
  EXPECT_EQ(s.db.query_int("SELECT count(*) FROM run_sessions WHERE ended_at IS NULL").value(), 1);
}

TEST(RunLease, ALeaseWhoseProcessIsGoneIsTakenOverAndTheOldSessionSaysSo) {
  Store s;
  const RowId run = s.run();
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(run, gone_process())));
  auto next = acquire_run_lease(s.db, session_of(run, this_process()));
  ASSERT_TRUE(next) << next.error().message;
  EXPECT_EQ(next.value().session, 2);
  ASSERT_TRUE(next.value().taken_over);
  EXPECT_EQ(next.value().taken_over->session, 1);
  auto all = run_sessions(s.db, run).value();
  ASSERT_EQ(all.size(), 2u);
  ASSERT_TRUE(all[0].ended_at_utc);
  EXPECT_EQ(all[0].end_reason.rfind("taken over", 0), 0u) << all[0].end_reason;
  EXPECT_FALSE(all[1].ended_at_utc);
}

TEST(RunLease, ALivePidWithAnotherStartIdentityIsAReusedPidAndTheLeaseIsStale) {
  Store s;
  const RowId run = s.run();
  ProcessIdentity reused = this_process();
  ASSERT_FALSE(reused.process_start.empty()) << "Linux /proc gives the start identity";
  reused.process_start = "another-boot/1";
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(run, reused)));
  auto next = acquire_run_lease(s.db, session_of(run, this_process()));
  ASSERT_TRUE(next) << next.error().message;
  EXPECT_TRUE(next.value().taken_over);
}

TEST(RunLease, AHolderThatDiedButIsNotYetReapedIsGone) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) ::_exit(0);
  // Wait until it has exited (a zombie: its parent, this test, has not reaped it yet).
  for (int i = 0; i < 500; ++i) {
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT | WNOHANG) == 0 && info.si_pid == pid) break;
    ::usleep(2000);
  }
  RunSession s;
  s.holder = this_process();
  s.holder.pid = pid;
  s.holder.process_start.clear();
  s.heartbeat_at_utc = utc_now_iso8601();
  EXPECT_TRUE(lease_is_stale(s, unix_now_s())) << "a zombie cannot drive a run";
  ::waitpid(pid, nullptr, 0);
}

TEST(RunLease, AHolderOnAnotherHostIsStaleOnlyOnceItsHeartbeatIsOld) {
  Store s;
  const RowId run = s.run();
  ProcessIdentity remote{1, "another-host.invalid", ""};
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(run, remote)));
  auto refused = acquire_run_lease(s.db, session_of(run, this_process()));
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::held);
  // Age the heartbeat beyond the limit (the holder stopped renewing).
  ASSERT_TRUE(s.db.exec("UPDATE run_sessions SET heartbeat_at = '2000-01-01T00:00:00.000Z'"));
  auto taken = acquire_run_lease(s.db, session_of(run, this_process()));
  ASSERT_TRUE(taken) << taken.error().message;
  EXPECT_TRUE(taken.value().taken_over);
}

TEST(RunLease, ARenewAfterATakeoverTellsTheOldHolderItNoLongerHoldsTheRun) {
  Store s;
  const RowId run = s.run();
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(run, gone_process())));
  ASSERT_TRUE(renew_run_lease(s.db, run, 1, 12.0));
  EXPECT_DOUBLE_EQ(run_sessions(s.db, run).value()[0].heartbeat_time_s.value_or(0.0), 12.0);
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(run, this_process())));
  auto late = renew_run_lease(s.db, run, 1, 14.0);
  ASSERT_FALSE(late);
  EXPECT_EQ(late.error().code, ErrorCode::held);
  ASSERT_TRUE(end_run_lease(s.db, run, 2, "completed"));
  EXPECT_TRUE(active_leases(s.db).value().empty());
  EXPECT_EQ(run_sessions(s.db, run).value()[1].end_reason, "completed");
}

TEST(RunLease, MarkingInterruptedRunsLeavesARunALiveProcessHolds) {
  Store s;
  const RowId live = s.run();
  const RowId dead = s.run();
  const RowId unleased = s.run();
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(live, this_process())));
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(dead, gone_process())));
  EXPECT_EQ(mark_interrupted_runs(s.db, "ST-LEASE").value(), 2);
  EXPECT_EQ(find_run(s.db, live).value().status, RunStatus::running);
  EXPECT_EQ(find_run(s.db, dead).value().status, RunStatus::interrupted);
  EXPECT_EQ(find_run(s.db, unleased).value().status, RunStatus::interrupted);
}

TEST(RunLease, TheActiveLeaseOfOneRunIsItsOpenSessionAndTellsALiveChildFromADeadOne) {
  Store s;
  const RowId leased = s.run();
  const RowId ended = s.run();
  const RowId never = s.run();
  test::Child child = test::Child::spawn("/bin/sleep", {"30"});
  const ProcessIdentity who = process_identity(child.pid());
  EXPECT_EQ(who.pid, child.pid());
  EXPECT_FALSE(who.process_start.empty()) << "a live process has a start identity";
  EXPECT_NE(who.process_start, this_process().process_start);
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(leased, who)));
  ASSERT_TRUE(acquire_run_lease(s.db, session_of(ended, this_process())));
  ASSERT_TRUE(end_run_lease(s.db, ended, 1, "completed"));

  auto held = active_lease(s.db, leased);
  ASSERT_TRUE(held) << held.error().message;
  ASSERT_TRUE(held.value());
  EXPECT_EQ(held.value()->holder.pid, child.pid());
  EXPECT_EQ(held.value()->guid, find_run(s.db, leased).value().guid);
  EXPECT_FALSE(lease_is_stale(*held.value(), unix_now_s())) << "its holder is alive";
  EXPECT_FALSE(active_lease(s.db, ended).value()) << "an ended session holds nothing";
  EXPECT_FALSE(active_lease(s.db, never).value());

  child.signal(SIGKILL);
  (void)child.wait();
  EXPECT_TRUE(lease_is_stale(*active_lease(s.db, leased).value(), unix_now_s())) << "its holder was killed";
}

TEST(RunLease, UtcTimestampsWrittenByTheStoreParseBackToTheSameInstant) {
  const double now = unix_now_s();
  const auto parsed = parse_utc_iso8601(utc_now_iso8601());
  ASSERT_TRUE(parsed);
  // Resolution of the text form is 1 ms; the two clock reads are microseconds apart.
  constexpr double kTextResolution_s = 0.002;
  EXPECT_NEAR(*parsed, now, kTextResolution_s);
  EXPECT_FALSE(parse_utc_iso8601("yesterday"));
}

}  // namespace leases_test
}  // namespace ats::db
