// sample_writer_buffer_test.cpp — SampleWriter's bounded push buffer and the
// error it names when one row of a many-chunk batch fails.
#include "ats/db/readers.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/test/temp_dir.hpp"
#include "writer_fixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace ats::db {
namespace {

using ::testing::HasSubstr;
using testing::RunFixture;
using testing::sample_for;
using test::TempDir;
using Clock = std::chrono::steady_clock;

TEST(SampleWriterBuffer, WhenTheDiskIsStuckPushDropsPastMaxPendingSamplesWithoutBlockingAndReportsIt) {
  // GIVEN a writer whose BEGIN IMMEDIATE waits (busy timeout 20 s) because
  // another connection holds the write lock, so nothing it takes can commit;
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 2);
  WriterOptions o;
  o.commit_interval_s = 3600.0;  // only the batch size triggers commits
  o.max_batch_samples = 1000;
  o.max_pending_samples = 3000;
  o.busy_timeout_ms = 20'000;
  auto blocker = Database::open(f.path).value();
  ASSERT_TRUE(blocker.exec("BEGIN IMMEDIATE"));
  auto w = SampleWriter::open(f.path, o).value();

  // WHEN the producer pushes 5 x max_pending_samples;
  constexpr std::int64_t kAttempts = 15'000;
  const auto t0 = Clock::now();
  for (std::int64_t i = 0; i < kAttempts; ++i) w->push(sample_for(f, i));
  const double push_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const WriterStats during = w->stats();
  ASSERT_TRUE(blocker.exec("COMMIT"));

  // THEN the pushes returned at once although the writer was stuck: 15 000
  // copies take ~1 ms; the bound leaves room for a loaded 2-core machine and
  // is far below the 20 s the writer could wait for the lock.
  constexpr double kNonBlockingBound_s = 2.0;
  EXPECT_LT(push_s, kNonBlockingBound_s);
  // At most max_pending_samples wait in the buffer plus one batch (<= max_pending)
  // taken by the stuck writer, so at least kAttempts - 2 x 3000 were refused
  // (the first refusal puts the writer in error; later pushes are refused too).
  EXPECT_GE(during.overflow_samples, static_cast<std::uint64_t>(kAttempts - 2 * 3000));
  EXPECT_EQ(during.pushed_samples + during.overflow_samples, static_cast<std::uint64_t>(kAttempts));
  EXPECT_LE(during.max_pending_samples, o.max_pending_samples);

  // AND the writer reports it as its error; nothing is half-written.
  const Status s = w->close();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::io);
  EXPECT_THAT(s.error().message, HasSubstr("fell behind"));
  EXPECT_THAT(s.error().message, HasSubstr(f.path.string()));
  const WriterStats after = w->stats();
  EXPECT_EQ(after.committed_samples + after.dropped_samples, static_cast<std::uint64_t>(kAttempts))
      << "every push is either committed or counted as dropped";
  auto db = Database::open(f.path).value();
  EXPECT_EQ(count_samples(db, f.run_id).value(), static_cast<std::int64_t>(after.committed_samples));
}

TEST(SampleWriterBuffer, ADuplicateSeqDeepInAManyChunkBatchIsNamedAndTheWholeBatchRolledBack) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 3);
  WriterOptions o;
  o.commit_interval_s = 3600.0;  // one batch, committed by close()
  auto w = SampleWriter::open(f.path, o).value();
  constexpr std::int64_t kCount = 5000;  // three 2048-sample chunks
  constexpr std::int64_t kRepeated = 4321;
  for (std::int64_t i = 0; i < kCount; ++i) w->push(sample_for(f, i));
  w->push(sample_for(f, kRepeated));
  const Status s = w->close();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::constraint);
  EXPECT_THAT(s.error().message, HasSubstr("sample seq " + std::to_string(kRepeated) + " of run"));
  EXPECT_EQ(w->stats().committed_samples, 0u);
  auto db = Database::open(f.path).value();
  EXPECT_EQ(count_samples(db, f.run_id).value(), 0);
}

TEST(SampleWriterBuffer, AWriterThatFellBehindCatchesUpInTransactionsOfAtMostMaxBatchSamples) {
  // GIVEN a writer stuck on another connection's write lock while 10 batches pile up;
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 4);
  WriterOptions o;
  o.commit_interval_s = 0.2;
  o.max_batch_samples = 4096;  // two whole chunks of 2048
  o.busy_timeout_ms = 20'000;
  auto blocker = Database::open(f.path).value();
  ASSERT_TRUE(blocker.exec("BEGIN IMMEDIATE"));
  auto w = SampleWriter::open(f.path, o).value();
  constexpr std::int64_t kCount = 10 * 4096;
  for (std::int64_t i = 0; i < kCount; ++i) w->push(sample_for(f, i));
  // WHEN the lock is released and the writer catches up on its own (no flush);
  ASSERT_TRUE(blocker.exec("COMMIT"));
  constexpr int kPolls = 1000;  // 1000 x 10 ms = 10 s upper bound on a loaded machine
  for (int i = 0; i < kPolls && w->stats().committed_samples < static_cast<std::uint64_t>(kCount); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // THEN every sample is committed and no transaction took more than one batch.
  const WriterStats st = w->stats();
  EXPECT_EQ(st.committed_samples, static_cast<std::uint64_t>(kCount));
  EXPECT_LE(st.max_batch_samples, o.max_batch_samples);
  EXPECT_GE(st.commits, 10u);
  ASSERT_TRUE(w->close());
}

TEST(SampleWriterBuffer, MaxPendingSamplesBelowTheBatchSizeIsRefused) {
  TempDir dir;
  WriterOptions o;
  o.max_batch_samples = 1000;
  o.max_pending_samples = 999;
  auto w = SampleWriter::open(dir / "ats.db", o);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace ats::db
