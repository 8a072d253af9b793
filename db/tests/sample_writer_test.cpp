// sample_writer_test.cpp — SampleWriter: round trip, errors, timing, readers.
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/db/statement.hpp"
#include "ats/test/temp_dir.hpp"
#include "writer_fixture.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace ats::db {
namespace {

using testing::RunFixture;
using testing::sample_for;
using test::TempDir;

void expect_same(const Sample& got, const Sample& want) {
  EXPECT_EQ(got.run_id, want.run_id);
  EXPECT_EQ(got.seq, want.seq);
  EXPECT_EQ(got.device_id, want.device_id);
  // Doubles are stored as 8-byte IEEE values: they come back bit-exact.
  EXPECT_EQ(got.time_s, want.time_s);
  EXPECT_EQ(got.cycle, want.cycle);
  EXPECT_EQ(got.segment, want.segment);
  EXPECT_EQ(got.setpoint_c, want.setpoint_c);
  EXPECT_EQ(got.air_temp_c, want.air_temp_c);
  EXPECT_EQ(got.fixture_temp_c, want.fixture_temp_c);
  EXPECT_EQ(got.dut_temp_c, want.dut_temp_c);
  EXPECT_EQ(got.position_deg, want.position_deg);
  EXPECT_EQ(got.raw_value, want.raw_value);
  EXPECT_EQ(got.raw_unit, want.raw_unit);
}

TEST(SampleWriter, EverythingPushedIsReadBackInSeqOrderAfterFlush) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 4);
  constexpr std::int64_t kCount = 1000;  // > one 64-row statement, not a multiple of 64
  auto w = SampleWriter::open(f.path);
  ASSERT_TRUE(w) << w.error().message;
  for (std::int64_t i = 0; i < kCount - 10; ++i) w.value()->push(sample_for(f, i));
  std::vector<Sample> tail;
  for (std::int64_t i = kCount - 10; i < kCount; ++i) tail.push_back(sample_for(f, i));
  w.value()->push(tail);
  ASSERT_TRUE(w.value()->flush());
  const WriterStats st = w.value()->stats();
  EXPECT_EQ(st.pushed_samples, static_cast<std::uint64_t>(kCount));
  EXPECT_EQ(st.committed_samples, static_cast<std::uint64_t>(kCount));
  EXPECT_EQ(st.dropped_samples, 0u);
  EXPECT_GE(st.commits, 1u);

  auto db = Database::open(f.path).value();
  auto all = read_samples(db, f.run_id).value();
  ASSERT_EQ(all.size(), static_cast<std::size_t>(kCount));
  for (std::int64_t i = 0; i < kCount; ++i) expect_same(all[i], sample_for(f, i));

  auto one = read_samples(db, f.run_id, f.device_ids[1]).value();
  ASSERT_EQ(one.size(), static_cast<std::size_t>(kCount / 4));
  for (std::size_t k = 0; k < one.size(); ++k) expect_same(one[k], sample_for(f, 1 + 4 * static_cast<std::int64_t>(k)));

  auto last = last_sample(db, f.run_id).value();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->seq, kCount - 1);
  EXPECT_EQ(last->time_s, sample_for(f, kCount - 1).time_s);
  EXPECT_EQ(count_samples(db, f.run_id).value(), kCount);
}

TEST(SampleWriter, AMissingChamberReadingReadsBackAsNaNNotZero) {
  // GIVEN a sample the station took without a chamber reading (NaN setpoint and air:
  // SQLite stores a NaN as NULL)
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 1);
  Sample s = sample_for(f, 0);
  s.setpoint_c = std::numeric_limits<double>::quiet_NaN();
  s.air_temp_c = std::numeric_limits<double>::quiet_NaN();
  auto w = SampleWriter::open(f.path);
  ASSERT_TRUE(w) << w.error().message;
  w.value()->push(s);
  ASSERT_TRUE(w.value()->flush());
  // WHEN it is read back
  auto db = Database::open(f.path).value();
  const auto all = read_samples(db, f.run_id).value();
  // THEN it says "no reading", not a chamber at 0 degC
  ASSERT_EQ(all.size(), 1u);
  EXPECT_TRUE(std::isnan(all[0].setpoint_c)) << all[0].setpoint_c;
  EXPECT_TRUE(std::isnan(all[0].air_temp_c)) << all[0].air_temp_c;
  EXPECT_EQ(all[0].raw_value, s.raw_value);
}

TEST(SampleWriter, EveryDeviceSeenIsRegisteredInTheRun) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 3);
  {
    auto w = SampleWriter::open(f.path).value();
    for (int i = 0; i < 30; ++i) w->push(sample_for(f, i));
    ASSERT_TRUE(w->close());
  }
  auto db = Database::open(f.path).value();
  EXPECT_EQ(list_run_devices(db, f.run_id).value().size(), 3u);
  EXPECT_EQ(list_runs_for_device(db, f.device_ids[2]).value().size(), 1u);
}

TEST(SampleWriter, ARunWithoutSamplesHasNoLastSample) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 1);
  auto db = Database::open(f.path).value();
  EXPECT_FALSE(last_sample(db, f.run_id).value().has_value());
  EXPECT_TRUE(read_samples(db, f.run_id).value().empty());
}

TEST(SampleWriter, ASampleForAnUnknownDeviceFailsTheBatchAndIsReportedByFlushAndClose) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 2);
  auto w = SampleWriter::open(f.path).value();
  w->push(sample_for(f, 0));
  Sample bad = sample_for(f, 1);
  bad.device_id = 424242;
  w->push(bad);
  Status s = w->flush();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::not_found);
  EXPECT_NE(s.error().message.find("seq 1"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find(f.path.string()), std::string::npos) << s.error().message;

  w->push(sample_for(f, 2));  // after an error every push is dropped, never half-written
  Status c = w->close();
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::not_found);
  const WriterStats st = w->stats();
  EXPECT_EQ(st.committed_samples, 0u);
  EXPECT_EQ(st.dropped_samples, 3u);
  auto db = Database::open(f.path).value();
  EXPECT_EQ(count_samples(db, f.run_id).value(), 0) << "the failing batch must be rolled back whole";
}

TEST(SampleWriter, ARepeatedSeqInARunIsAConstraintError) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 1);
  auto w = SampleWriter::open(f.path).value();
  w->push(sample_for(f, 7));
  w->push(sample_for(f, 7));
  Status s = w->close();
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::constraint);
}

TEST(SampleWriter, SamplesBecomeVisibleToOtherConnectionsWithinTheCommitIntervalWithoutFlush) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 1);
  WriterOptions o;
  o.commit_interval_s = 0.05;
  // A loaded 2-core CI machine can delay the writer thread's wake-up; 40 intervals
  // (2 s) is far above that and still fails quickly if commits never happen.
  constexpr double kVisibleWithin_s = 2.0;
  auto w = SampleWriter::open(f.path, o).value();
  auto reader = Database::open(f.path).value();
  const auto t0 = std::chrono::steady_clock::now();
  w->push(sample_for(f, 0));
  double waited_s = 0.0;
  while (count_samples(reader, f.run_id).value() == 0 && waited_s < kVisibleWithin_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  EXPECT_EQ(count_samples(reader, f.run_id).value(), 1);
  EXPECT_LT(waited_s, kVisibleWithin_s);
  EXPECT_EQ(w->stats().commits, 1u);
}

TEST(SampleWriter, ABatchReachingMaxBatchSamplesIsCommittedWithoutWaitingForTheInterval) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 2);
  WriterOptions o;
  o.commit_interval_s = 3600.0;  // would never fire during the test
  o.max_batch_samples = 100;
  auto w = SampleWriter::open(f.path, o).value();
  auto reader = Database::open(f.path).value();
  for (int i = 0; i < 100; ++i) w->push(sample_for(f, i));
  constexpr int kPolls = 400;  // 400 x 5 ms = 2 s upper bound on a loaded machine
  int polls = 0;
  while (count_samples(reader, f.run_id).value() < 100 && polls++ < kPolls) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(count_samples(reader, f.run_id).value(), 100);
  EXPECT_EQ(w->stats().max_batch_samples, 100u);
}

TEST(SampleWriter, ChamberLogEntriesAreStoredAndASecondEntryAtTheSameTimeIsRefusedNotARewrite) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 1);
  {
    auto w = SampleWriter::open(f.path).value();
    w->push(ChamberLogEntry{f.run_id, 10.0, 20.0, 19.5, std::nullopt});
    w->push(ChamberLogEntry{f.run_id, 0.0, 20.0, 20.1, 20.0});
    ASSERT_TRUE(w->flush());
    w->push(ChamberLogEntry{f.run_id, 10.0, 21.0, 19.8, 19.0});  // same time: a later session rewriting history
    const Status closed = w->close();
    ASSERT_FALSE(closed.has_value()) << "a duplicate chamber_log time must be an error";
    EXPECT_EQ(closed.error().code, ErrorCode::constraint) << closed.error().message;
    EXPECT_EQ(w->stats().committed_chamber, 2u);
  }
  auto db = Database::open(f.path).value();
  auto log = read_chamber_log(db, f.run_id).value();
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].time_s, 0.0);
  EXPECT_EQ(log[1].setpoint_c.value_or(0.0), 20.0) << "the stored row is kept as it was";
  EXPECT_FALSE(log[1].product_temp_c.has_value());
}

TEST(SampleWriter, PushesFromSeveralThreadsAreAllCommitted) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 4);
  constexpr int kThreads = 4;
  constexpr int kPerThread = 2000;
  auto w = SampleWriter::open(f.path).value();
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kPerThread; ++i) w->push(sample_for(f, static_cast<std::int64_t>(i) * kThreads + t));
    });
  }
  for (auto& th : threads) th.join();
  ASSERT_TRUE(w->close());
  auto db = Database::open(f.path).value();
  EXPECT_EQ(count_samples(db, f.run_id).value(), kThreads * kPerThread);
}

TEST(SampleWriter, FrequentCheckpointsKeepDataIntactAndAreCounted) {
  TempDir dir;
  const RunFixture f = testing::make_run(dir, 8);
  WriterOptions o;
  o.checkpoint_wal_pages = 16;  // checkpoint after almost every batch
  o.max_batch_samples = 2000;
  constexpr std::int64_t kCount = 40'000;
  auto w = SampleWriter::open(f.path, o).value();
  for (std::int64_t i = 0; i < kCount; ++i) w->push(sample_for(f, i));
  ASSERT_TRUE(w->close());
  EXPECT_GE(w->stats().checkpoints, 1u);
  auto db = Database::open(f.path).value();
  EXPECT_EQ(count_samples(db, f.run_id).value(), kCount);
  auto st = Statement::prepare(db, "PRAGMA integrity_check");
  ASSERT_TRUE(st.value().step_row());
  EXPECT_EQ(st.value().column_text(0), "ok");
}

TEST(SampleWriter, BadOptionsAreRefused) {
  TempDir dir;
  WriterOptions o;
  o.commit_interval_s = 0.0;
  auto w = SampleWriter::open(dir / "ats.db", o);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace ats::db
