// sample_writer.hpp — non-blocking ingestion of samples into the store.
//
// The acquisition side calls push(); a background thread owns its OWN SQLite
// connection and writes everything pushed in batches:
//
//   BEGIN IMMEDIATE;  multi-row prepared INSERTs (64 rows per statement);  COMMIT
//
// A batch is committed when the oldest pushed-but-uncommitted sample is about
// to become `commit_interval_s` old (the writer starts the commit early by the
// duration of the previous commit), when `max_batch_samples` are pending, or on
// flush()/close(). WAL + synchronous=NORMAL: a process crash (kill -9) keeps
// every committed batch and never corrupts the file, so at most the last
// commit_interval_s of samples is lost. (A power cut may lose the last commits
// too, never older checkpointed data.)
//
// push() never waits for I/O: it appends to an in-memory buffer under a mutex
// that the writer thread holds only to swap buffers (O(1)). The buffer is not
// bounded; stats().max_pending_samples shows how far the writer fell behind.
//
// WAL checkpoints (copying the WAL back into the database file) run on a third
// thread with its own connection (PASSIVE mode, never blocking the writer)
// whenever the WAL exceeds `checkpoint_wal_pages`.
//
// Errors on the writer thread (disk full, unknown run/device, duplicate seq) are
// never silent: the failing batch is rolled back, the first error is kept, every
// later push is dropped (counted in stats().dropped_samples), and flush(),
// close() and status() return it. The caller should then abort the run.
//
// Integrity rules checked by the writer: (run_id, seq) must be unique (primary
// key); the first sample of each (run_id, device_id) pair checks that both exist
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
  /// Commit as soon as this many samples are pending (bounds transaction size).
  /// The writer reserves two push buffers of 2 x this many samples each.
  std::size_t max_batch_samples = 65'536;
  /// Checkpoint the WAL from a helper thread once it holds this many pages
  /// (4 KiB each); 0 = leave SQLite's own auto-checkpoint on the writer thread.
  std::size_t checkpoint_wal_pages = 16'384;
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
  double max_commit_s = 0.0;            ///< longest BEGIN..COMMIT, s
  std::uint64_t checkpoints = 0;        ///< WAL checkpoints run by the helper thread
};

class SampleWriter {
 public:
  /// Open the store at `path` (creating/migrating it like Database::open) on a
  /// new connection owned by the writer thread, and start the threads.
  /// Fails like Database::open, or invalid_argument for bad options.
  static Result<std::unique_ptr<SampleWriter>> open(const std::filesystem::path& path,
                                                    const WriterOptions& options = {});

  SampleWriter(const SampleWriter&) = delete;  // owns threads and connections
  SampleWriter& operator=(const SampleWriter&) = delete;
  /// close(); an error still pending is lost here — call close() to see it.
  ~SampleWriter();

  /// Queue one reading. Never blocks on I/O. Thread-safe.
  void push(const Sample& sample);
  /// Queue several readings at once (one lock). Thread-safe.
  void push(std::span<const Sample> samples);
  /// Queue one chamber-log entry (a later entry with the same run and time_s
  /// replaces the earlier one). Thread-safe.
  void push(const ChamberLogEntry& entry);

  /// Wait until everything pushed before this call is committed (or dropped
  /// after an error). Returns the writer's first error, if any.
  Status flush();
  /// flush(), stop the threads, close the connections. Idempotent; later pushes
  /// are dropped. Returns the writer's first error, if any.
  Status close();
  /// The writer's first error so far, without waiting.
  Status status() const;
  WriterStats stats() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  explicit SampleWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ats::db
