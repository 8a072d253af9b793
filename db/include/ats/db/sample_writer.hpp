// sample_writer.hpp — non-blocking ingestion of samples into the store.
//
// The acquisition side calls push(); a background thread owns its OWN SQLite
// connection and writes everything pushed in batches, one statement per batch:
//
//   BEGIN IMMEDIATE;  INSERT INTO samples(...) SELECT ... FROM <queued chunks>;  COMMIT
//
// A batch is committed when the oldest pushed-but-uncommitted sample is about
// to become `commit_interval_s` old (the writer starts the commit early by the
// duration of the previous commit), when `max_batch_samples` are pending, or on
// flush()/close(). WAL + synchronous=NORMAL: a process crash (kill -9) keeps
// every committed batch and never corrupts the file, so at most the last
// commit_interval_s of samples is lost. (A power cut may lose the last commits
// too, never older checkpointed data.)
//
// push() never waits for I/O: it copies the sample (96 bytes, no allocation)
// into a chunk of a pre-allocated, pre-touched pool under a mutex that the
// writer thread holds only to take the filled chunks (O(chunks)). The buffer
// is bounded by `max_pending_samples`: past it push() refuses the sample, the
// writer is in error (the disk did not keep up; abort the run) and, as after
// any writer error, later pushes are refused too; all of them are counted in
// stats().overflow_samples. push() never blocks the caller.
//
// WAL checkpoints (copying the WAL back into the database file) run on a third
// thread with its own connection (PASSIVE mode, never blocking the writer)
// whenever the WAL exceeds `checkpoint_wal_pages`. close() ends with the
// connections closing, which checkpoints what is left in the WAL into the file
// (and fsyncs it): see stats() / the benchmark for how long that takes.
//
// Errors on the writer thread (disk full, unknown run/device, duplicate seq) are
// never silent: the failing batch is rolled back, the first error is kept, every
// later push is dropped (counted in stats().dropped_samples), and flush(),
// close() and status() return it. The caller should then abort the run.
//
// Integrity rules checked by the writer: (run_id, seq) and chamber_log's
// (run_id, time_s) must be unique (primary keys; nothing stored is replaced); the first sample of each (run_id, device_id) pair checks that both exist
// and registers the pair in run_devices (so list_runs_for_device() sees it).
#pragma once

#include "ats/db/error.hpp"
#include "ats/db/records.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>

namespace ats::db {

struct WriterOptions {
  /// Longest a pushed sample waits for its commit, s. Must be > 0.
  double commit_interval_s = 1.0;
  /// Commit as soon as this many samples are pending; also the most samples
  /// one transaction takes (whole chunks of 2048, at least one chunk), also
  /// when flush() or close() write a backlog.
  /// The writer pre-allocates and touches a pool of 2 x this many queued
  /// samples (96 bytes each) at open, so push() does not page-fault.
  std::size_t max_batch_samples = 65'536;
  /// Most samples waiting for the writer; past this push() drops (and the
  /// writer reports an error). Memory beyond the pool is allocated on demand.
  /// Must be >= max_batch_samples. Default: 2 Mi samples (~200 MB).
  std::size_t max_pending_samples = 2'097'152;
  /// Checkpoint the WAL from a helper thread once it holds this many pages
  /// (page_size each: 16 KiB for files created by this version, 4 KiB for
  /// older ones); 0 = leave SQLite's own auto-checkpoint on the writer thread.
  std::size_t checkpoint_wal_pages = 1'024;
  /// Page cache of the writer's connection, KiB. It only needs the right edge
  /// of the samples B-tree and one batch's dirty pages (larger caches measured
  /// slower: fresh pages cost a malloc and page faults).
  int cache_kib = 8 * 1024;
  /// Wait this long for another connection's write lock before failing, ms.
  int busy_timeout_ms = 5000;
};

struct WriterStats {
  std::uint64_t pushed_samples = 0;     ///< accepted by push()
  std::uint64_t committed_samples = 0;  ///< durable in the file
  std::uint64_t dropped_samples = 0;    ///< refused after an error or after close()
  std::uint64_t pushed_chamber = 0;     ///< chamber log entries accepted
  std::uint64_t committed_chamber = 0;
  std::uint64_t commits = 0;            ///< transactions committed
  std::size_t max_batch_samples = 0;    ///< largest batch in one transaction
  std::size_t max_pending_samples = 0;  ///< deepest the push buffer grew
  /// Refused because max_pending_samples were waiting: the first sample past
  /// the limit (which puts the writer in error) and every push after it.
  std::uint64_t overflow_samples = 0;
  std::size_t buffer_chunks = 0;        ///< chunks of 2048 samples allocated (pool + on demand)
  double max_commit_s = 0.0;            ///< longest BEGIN..COMMIT, s
  std::uint64_t checkpoints = 0;        ///< WAL checkpoints run by the helper thread
};

class SampleWriter {
 public:
  /// Open the store at `path` (creating/migrating it like Database::open) on a
  /// new connection owned by the writer thread, and start the threads.
  /// Fails like Database::open, or invalid_argument for bad options.
  [[nodiscard]] static Result<std::unique_ptr<SampleWriter>> open(const std::filesystem::path& path,
                                                                  const WriterOptions& options = {});

  SampleWriter(const SampleWriter&) = delete;  // owns threads and connections
  SampleWriter& operator=(const SampleWriter&) = delete;
  /// close(); an error still pending is lost here — call close() to see it.
  ~SampleWriter();

  /// Queue one reading. Never blocks on I/O. Thread-safe.
  void push(const Sample& sample);
  /// Queue several readings at once (one lock). Thread-safe.
  void push(std::span<const Sample> samples);
  /// Queue one chamber-log entry. (run_id, time_s) must be new: a second
  /// entry at the same time is a writer error (constraint), like a duplicate
  /// seq — a stored row is never rewritten. Thread-safe.
  void push(const ChamberLogEntry& entry);

  /// Wait until everything pushed before this call is committed (or dropped
  /// after an error). Returns the writer's first error, if any.
  [[nodiscard]] Status flush();
  /// flush(), stop the threads, close the connections. Idempotent; later pushes
  /// are dropped. Returns the writer's first error, if any.
  [[nodiscard]] Status close();
  /// The writer's first error so far, without waiting.
  [[nodiscard]] Status status() const;
  WriterStats stats() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  explicit SampleWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ats::db
