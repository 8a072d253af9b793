// writer_crash_test.cpp — kill -9 a process that is writing through SampleWriter.
//
// GIVEN a child process (fork) pushing samples at a steady rate and reporting
// over a pipe, after every tick, how many samples it has pushed, how many the
// writer has committed, and the CLOCK_MONOTONIC time;
// WHEN the parent kills it with SIGKILL at a random (seeded) moment after its
// first report;
// THEN the file passes PRAGMA integrity_check, holds a gap-free prefix
// seq 0..n-1 with the exact values pushed, including every sample the writer
// had reported committed and every sample pushed more than one commit interval
// (plus scheduling slack) before the kill.
#include "ats/db/readers.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/db/statement.hpp"
#include "ats/test/temp_dir.hpp"
#include "writer_fixture.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

namespace ats::db {
namespace {

using testing::RunFixture;
using testing::sample_for;
using test::TempDir;
using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC: same clock in parent and child

constexpr double kCommitInterval_s = 1.0;   // the writer's default, the guarantee under test
// The writer thread may wake late on a loaded 2-core CI machine (other test
// binaries run in parallel); a batch of this test's size commits in ~10 ms.
constexpr double kSchedulingSlack_s = 0.25;
constexpr int kSamplesPerTick = 50;         // 50 samples every 2 ms: 25 k samples/s
constexpr auto kTick = std::chrono::milliseconds(2);
constexpr double kKillAfterMin_s = 1.4;     // > one commit interval, so some commits exist
constexpr double kKillAfterMax_s = 2.8;
constexpr unsigned kSeed = 20261213;        // fixed: the test is reproducible
constexpr int kStartupTimeout_s = 20;       // child must report once by then (else the test fails)

struct Progress {
  std::int64_t pushed = 0;     // samples 0..pushed-1 have been pushed
  std::int64_t committed = 0;  // writer stats: committed_samples
  std::int64_t t_ns = 0;       // steady_clock time of this report
  std::int64_t checkpoints = 0;  // writer stats: WAL checkpoints so far
};

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

[[noreturn]] void child_main(const std::filesystem::path& path, const RunFixture& f, int out_fd,
                             std::size_t checkpoint_pages) {
  WriterOptions o;
  o.commit_interval_s = kCommitInterval_s;
  o.checkpoint_wal_pages = checkpoint_pages;
  auto w = SampleWriter::open(path, o);
  if (!w) ::_exit(2);
  std::int64_t seq = 0;
  const auto give_up = Clock::now() + std::chrono::seconds(30);  // the parent always kills earlier
  while (Clock::now() < give_up) {
    for (int k = 0; k < kSamplesPerTick; ++k) w.value()->push(sample_for(f, seq++));
    const WriterStats st = w.value()->stats();
    if (!w.value()->status()) ::_exit(3);
    Progress p{seq, static_cast<std::int64_t>(st.committed_samples), now_ns(),
               static_cast<std::int64_t>(st.checkpoints)};
    if (::write(out_fd, &p, sizeof p) != static_cast<ssize_t>(sizeof p)) ::_exit(4);
    std::this_thread::sleep_for(kTick);
  }
  ::_exit(5);
}

struct Trial {
  std::vector<Progress> reports;  // only those stamped before the kill
  std::int64_t kill_ns = 0;
};

Trial run_and_kill(const std::filesystem::path& path, const RunFixture& f, double kill_after_s,
                   std::size_t checkpoint_pages) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    child_main(path, f, fds[1], checkpoint_pages);
  }
  ::close(fds[1]);
  Trial t;
  std::vector<Progress> all;
  auto read_some = [&](int timeout_ms) {
    pollfd pfd{fds[0], POLLIN, 0};
    if (::poll(&pfd, 1, timeout_ms) <= 0) return false;
    Progress p;
    const ssize_t n = ::read(fds[0], &p, sizeof p);
    if (n == static_cast<ssize_t>(sizeof p)) all.push_back(p);
    return n > 0;
  };
  // The kill time counts from the child's first report, not from fork():
  // opening the writer (and its buffer pool) on a loaded machine takes a
  // variable time that is not what this test is about.
  const std::int64_t first_report_deadline = now_ns() + kStartupTimeout_s * 1'000'000'000LL;
  while (all.empty() && now_ns() < first_report_deadline) read_some(20);
  const std::int64_t start = all.empty() ? now_ns() : all.front().t_ns;
  const std::int64_t kill_at = start + static_cast<std::int64_t>(kill_after_s * 1e9);
  while (now_ns() < kill_at) {
    const int left_ms = static_cast<int>((kill_at - now_ns()) / 1'000'000);
    read_some(std::max(0, std::min(left_ms, 20)));
  }
  ::kill(pid, SIGKILL);
  t.kill_ns = now_ns();
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "child ended on its own (status " << status << "): it failed before the kill";
  while (read_some(0)) {
  }
  ::close(fds[0]);
  for (const Progress& p : all)
    if (p.t_ns <= t.kill_ns) t.reports.push_back(p);
  return t;
}

void check_file_after_kill(const std::filesystem::path& path, const RunFixture& f, const Trial& t) {
  ASSERT_FALSE(t.reports.empty()) << "the child never reported progress";
  auto db = Database::open(path);
  ASSERT_TRUE(db) << db.error().message;
  auto ic = Statement::prepare(db.value(), "PRAGMA integrity_check");
  ASSERT_TRUE(ic);
  ASSERT_TRUE(ic.value().step_row());
  EXPECT_EQ(ic.value().column_text(0), "ok");

  auto samples = read_samples(db.value(), f.run_id);
  ASSERT_TRUE(samples) << samples.error().message;
  const auto& got = samples.value();
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].seq, static_cast<std::int64_t>(i)) << "gap or disorder at position " << i;
    ASSERT_EQ(got[i].raw_value, sample_for(f, got[i].seq).raw_value) << "seq " << i;
    ASSERT_EQ(got[i].device_id, sample_for(f, got[i].seq).device_id) << "seq " << i;
  }
  const auto present = static_cast<std::int64_t>(got.size());

  std::int64_t committed_reported = 0;
  std::int64_t pushed_before_deadline = 0;
  const auto deadline_ns = t.kill_ns - static_cast<std::int64_t>((kCommitInterval_s + kSchedulingSlack_s) * 1e9);
  for (const Progress& p : t.reports) {
    committed_reported = std::max(committed_reported, p.committed);
    if (p.t_ns <= deadline_ns) pushed_before_deadline = std::max(pushed_before_deadline, p.pushed);
  }
  EXPECT_GE(present, committed_reported) << "a sample the writer reported committed is missing";
  EXPECT_GE(present, pushed_before_deadline)
      << "a sample pushed more than " << kCommitInterval_s + kSchedulingSlack_s << " s before the kill is missing";
  EXPECT_LE(present, t.reports.back().pushed + kSamplesPerTick) << "more samples than were ever pushed";
  EXPECT_GT(pushed_before_deadline, 0) << "kill came too early to test the time bound";
}

TEST(WriterCrash, AWriterKilledWithSigkillLosesAtMostTheLastCommitIntervalAndNeverCorruptsTheFile) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> kill_after(kKillAfterMin_s, kKillAfterMax_s);
  // Trial 0: default checkpointing (the WAL only grows in a 3 s run); trial 1:
  // checkpoint after every commit, so the file as killed has had WAL frames
  // copied back into the main database file (and the kill may land mid-copy).
  const std::size_t checkpoint_pages[] = {WriterOptions{}.checkpoint_wal_pages, 8};
  for (int trial = 0; trial < 2; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    TempDir dir;
    const auto path = dir / "ats.db";
    const RunFixture f = testing::make_run(path, 8);
    const double after_s = kill_after(rng);
    const Trial t = run_and_kill(path, f, after_s, checkpoint_pages[trial]);
    check_file_after_kill(path, f, t);
    if (trial == 1) {
      ASSERT_FALSE(t.reports.empty());
      EXPECT_GE(t.reports.back().checkpoints, 1) << "trial 1 must exercise a checkpointed file";
    }
  }
}

}  // namespace
}  // namespace ats::db
