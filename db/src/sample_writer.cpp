// sample_writer.cpp — buffer swap + writer thread + checkpoint thread
// (contract in ats/db/sample_writer.hpp).
#include "ats/db/sample_writer.hpp"

#include "ats/db/database.hpp"
#include "batch_inserter.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace ats::db {

using Clock = std::chrono::steady_clock;

struct SampleWriter::Impl {
  Impl(Database writer_db, std::optional<Database> checkpoint_db, const WriterOptions& o)
      : options(o), db(std::move(writer_db)), ckpt_db(std::move(checkpoint_db)) {}

  const WriterOptions options;
  Database db;                      // used only by the writer thread after start
  std::optional<Database> ckpt_db;  // used only by the checkpoint thread
  std::optional<detail::BatchInserter> inserter;

  // ---- shared state, guarded by mu -----------------------------------------
  mutable std::mutex mu;
  std::condition_variable wake;     // writer waits here
  std::condition_variable flushed;  // flush() waits here
  std::vector<Sample> pending;
  std::vector<ChamberLogEntry> pending_chamber;
  Clock::time_point oldest_pending{};
  std::uint64_t flush_requested = 0;
  std::uint64_t flush_done = 0;
  bool stopping = false;
  bool closed = false;
  bool writer_exited = false;
  Status error;
  WriterStats stats;
  Clock::duration last_commit{};

  // ---- checkpoint thread ----------------------------------------------------
  std::mutex ckpt_mu;
  std::condition_variable ckpt_wake;
  bool ckpt_requested = false;
  bool ckpt_stop = false;

  std::thread writer;
  std::thread checkpointer;

  bool empty_locked() const { return pending.empty() && pending_chamber.empty(); }

  // Called with mu held, before appending.
  bool note_first_locked() {
    if (!empty_locked()) return false;
    oldest_pending = Clock::now();
    return true;
  }

  void writer_loop();
  void checkpoint_loop();
  static int wal_hook(void* self, sqlite3* db, const char* name, int pages);
};

void SampleWriter::Impl::writer_loop() {
  std::vector<Sample> batch;
  batch.reserve(2 * options.max_batch_samples);
  std::vector<ChamberLogEntry> batch_chamber;
  const auto interval = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options.commit_interval_s));
  std::unique_lock lk(mu);
  while (true) {
    // Wait for a reason to commit: stop, flush, a full batch, or the oldest
    // pending sample reaching its deadline (started early by the last commit's
    // duration so that it is durable within commit_interval_s).
    while (!(stopping || flush_requested > flush_done || pending.size() >= options.max_batch_samples)) {
      if (empty_locked()) {
        wake.wait(lk);
        continue;
      }
      const auto deadline = oldest_pending + interval - std::min(last_commit, interval / 2);
      if (Clock::now() >= deadline) break;
      wake.wait_until(lk, deadline);
    }
    const std::uint64_t flush_target = flush_requested;
    const bool stop_after = stopping;
    batch.swap(pending);
    batch_chamber.swap(pending_chamber);
    const bool failed = !error.is_ok();
    lk.unlock();

    Status s;
    const auto t0 = Clock::now();
    if (!failed) s = inserter->write(batch, batch_chamber);
    const auto took = Clock::now() - t0;

    lk.lock();
    if (failed || !s) {
      if (error.is_ok()) error = s;
      stats.dropped_samples += batch.size();
    } else if (!batch.empty() || !batch_chamber.empty()) {
      stats.committed_samples += batch.size();
      stats.committed_chamber += batch_chamber.size();
      stats.commits += 1;
      stats.max_batch_samples = std::max(stats.max_batch_samples, batch.size());
      stats.max_commit_s = std::max(stats.max_commit_s, std::chrono::duration<double>(took).count());
      last_commit = took;
    }
    flush_done = flush_target;
    flushed.notify_all();
    batch.clear();
    batch_chamber.clear();
    if (stop_after && empty_locked()) break;
  }
  writer_exited = true;
  flushed.notify_all();
}

int SampleWriter::Impl::wal_hook(void* self, sqlite3*, const char*, int pages) {
  auto* impl = static_cast<Impl*>(self);
  if (static_cast<std::size_t>(pages) >= impl->options.checkpoint_wal_pages) {
    std::lock_guard g(impl->ckpt_mu);
    if (!impl->ckpt_requested) {
      impl->ckpt_requested = true;
      impl->ckpt_wake.notify_one();
    }
  }
  return SQLITE_OK;
}

void SampleWriter::Impl::checkpoint_loop() {
  std::unique_lock lk(ckpt_mu);
  while (true) {
    ckpt_wake.wait(lk, [&] { return ckpt_requested || ckpt_stop; });
    if (ckpt_stop) break;
    lk.unlock();
    // PASSIVE: copies what it can without waiting for (or blocking) the writer.
    // A failure here is harmless (the WAL just stays longer) and is retried at
    // the next request; the data is already durable in the WAL.
    int log_frames = 0, done_frames = 0;
    const int rc = sqlite3_wal_checkpoint_v2(ckpt_db->handle(), nullptr, SQLITE_CHECKPOINT_PASSIVE,
                                             &log_frames, &done_frames);
    {
      std::lock_guard g(mu);
      if (rc == SQLITE_OK) stats.checkpoints += 1;
    }
    lk.lock();
    ckpt_requested = false;
  }
}

Result<std::unique_ptr<SampleWriter>> SampleWriter::open(const std::filesystem::path& path,
                                                         const WriterOptions& options) {
  if (!(options.commit_interval_s > 0.0)) {
    return Error{ErrorCode::invalid_argument, "SampleWriter: commit_interval_s must be > 0"};
  }
  if (options.max_batch_samples == 0) {
    return Error{ErrorCode::invalid_argument, "SampleWriter: max_batch_samples must be > 0"};
  }
  OpenOptions open_options;
  open_options.busy_timeout_ms = options.busy_timeout_ms;
  auto db = Database::open(path, open_options);
  if (!db) return db.error();
  std::optional<Database> ckpt;
  if (options.checkpoint_wal_pages > 0) {
    OpenOptions small;
    small.cache_kib = 2048;
    small.busy_timeout_ms = options.busy_timeout_ms;
    auto c = Database::open(path, small);
    if (!c) return c.error();
    ckpt.emplace(std::move(c.value()));
  }
  auto impl = std::make_unique<Impl>(std::move(db.value()), std::move(ckpt), options);
  // Both swap buffers hold two full batches without reallocating (address
  // space only: pages are touched as samples arrive), so push() stays a copy
  // into reserved memory even when the writer is one batch behind.
  impl->pending.reserve(2 * options.max_batch_samples);
  auto inserter = detail::BatchInserter::create(impl->db);
  if (!inserter) return inserter.error();
  impl->inserter.emplace(std::move(inserter.value()));
  if (impl->ckpt_db) {
    // Replaces SQLite's auto-checkpoint on the writer connection.
    sqlite3_wal_hook(impl->db.handle(), &Impl::wal_hook, impl.get());
    impl->checkpointer = std::thread([p = impl.get()] { p->checkpoint_loop(); });
  }
  impl->writer = std::thread([p = impl.get()] { p->writer_loop(); });
  return std::unique_ptr<SampleWriter>(new SampleWriter(std::move(impl)));
}

SampleWriter::SampleWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SampleWriter::~SampleWriter() { (void)close(); }

void SampleWriter::push(const Sample& sample) {
  Impl& m = *impl_;
  bool notify = false;
  {
    std::lock_guard g(m.mu);
    if (m.closed || !m.error.is_ok()) {
      m.stats.dropped_samples += 1;
      return;
    }
    notify = m.note_first_locked();
    m.pending.push_back(sample);
    m.stats.pushed_samples += 1;
    if (m.pending.size() > m.stats.max_pending_samples) m.stats.max_pending_samples = m.pending.size();
    if (m.pending.size() == m.options.max_batch_samples) notify = true;
  }
  if (notify) m.wake.notify_one();
}

void SampleWriter::push(std::span<const Sample> samples) {
  Impl& m = *impl_;
  bool notify = false;
  {
    std::lock_guard g(m.mu);
    if (m.closed || !m.error.is_ok()) {
      m.stats.dropped_samples += samples.size();
      return;
    }
    notify = m.note_first_locked();
    m.pending.insert(m.pending.end(), samples.begin(), samples.end());
    m.stats.pushed_samples += samples.size();
    m.stats.max_pending_samples = std::max(m.stats.max_pending_samples, m.pending.size());
    if (m.pending.size() >= m.options.max_batch_samples &&
        m.pending.size() - samples.size() < m.options.max_batch_samples) {
      notify = true;
    }
  }
  if (notify) m.wake.notify_one();
}

void SampleWriter::push(const ChamberLogEntry& entry) {
  Impl& m = *impl_;
  bool notify = false;
  {
    std::lock_guard g(m.mu);
    if (m.closed || !m.error.is_ok()) return;
    notify = m.note_first_locked();
    m.pending_chamber.push_back(entry);
    m.stats.pushed_chamber += 1;
  }
  if (notify) m.wake.notify_one();
}

Status SampleWriter::flush() {
  Impl& m = *impl_;
  std::unique_lock lk(m.mu);
  if (m.writer_exited) return m.error;
  const std::uint64_t ticket = ++m.flush_requested;
  m.wake.notify_one();
  m.flushed.wait(lk, [&] { return m.flush_done >= ticket || m.writer_exited; });
  return m.error;
}

Status SampleWriter::close() {
  Impl& m = *impl_;
  {
    std::lock_guard g(m.mu);
    if (m.closed) return m.error;
    m.closed = true;  // later pushes are dropped; what is pending is still written
    m.stopping = true;
  }
  m.wake.notify_one();
  if (m.writer.joinable()) m.writer.join();
  if (m.checkpointer.joinable()) {
    {
      std::lock_guard g(m.ckpt_mu);
      m.ckpt_stop = true;
    }
    m.ckpt_wake.notify_one();
    m.checkpointer.join();
  }
  std::lock_guard g(m.mu);
  return m.error;
}

Status SampleWriter::status() const {
  std::lock_guard g(impl_->mu);
  return impl_->error;
}

WriterStats SampleWriter::stats() const {
  std::lock_guard g(impl_->mu);
  return impl_->stats;
}

const std::filesystem::path& SampleWriter::path() const { return impl_->db.path(); }

}  // namespace ats::db
