// sample_writer.cpp — chunk queue + writer thread + checkpoint thread
// (contract in ats/db/sample_writer.hpp).
#include "ats/db/sample_writer.hpp"

#include "ats/db/database.hpp"
#include "batch_inserter.hpp"

#include <pthread.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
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
  detail::ChunkList full;                    // filled chunks, in push order
  std::unique_ptr<detail::SampleChunk> current;  // being filled by push()
  detail::ChunkList free_chunks;             // recycled, pages resident
  std::size_t pending_samples = 0;           // in full + current
  std::vector<std::string> units;            // raw_unit table (append-only)
  std::uint16_t last_unit = 0;
  std::vector<ChamberLogEntry> pending_chamber;
  Clock::time_point oldest_pending{};
  std::uint64_t flush_requested = 0;
  std::uint64_t flush_done = 0;
  std::uint64_t flush_samples_target = 0;  // pushed_samples when the latest flush() was called
  std::uint64_t settled_samples = 0;       // taken by the writer and committed or dropped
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

  bool overflowed = false;  // the buffer was full once: later pushes count as overflow too

  // A push refused because of an earlier error (or close).
  void count_refused_locked(std::size_t n) {
    stats.dropped_samples += n;
    if (overflowed) stats.overflow_samples += n;
  }

  bool empty_locked() const { return pending_samples == 0 && pending_chamber.empty(); }

  // Room for one more sample in `current` (a recycled chunk, else a new one
  // while under max_pending_samples). False = buffer full. Called with mu held.
  bool make_room_locked() {
    if (pending_samples >= options.max_pending_samples) return false;
    if (current && current->size < detail::SampleChunk::kCapacity) return true;
    if (current) full.push_back(std::move(current));
    if (!free_chunks.empty()) {
      current = std::move(free_chunks.back());
      free_chunks.pop_back();
    } else {
      // Beyond the pool: allocated once, then kept (bounded by max_pending_samples).
      // Touched here in one go: one slow push (~0.1 ms) instead of a page fault
      // every 42 pushes while it fills.
      current = detail::new_touched_chunk();
      stats.buffer_chunks += 1;
    }
    return true;
  }

  // Index of `unit` in the unit table (the last one used is checked first).
  std::optional<std::uint16_t> unit_index_locked(const std::string& unit) {
    if (last_unit < units.size() && units[last_unit] == unit) return last_unit;
    for (std::size_t i = 0; i < units.size(); ++i) {
      if (units[i] == unit) return last_unit = static_cast<std::uint16_t>(i);
    }
    if (units.size() >= 65'535) return std::nullopt;
    units.push_back(unit);
    return last_unit = static_cast<std::uint16_t>(units.size() - 1);
  }

  // Queue one sample; false (and the error set) when it had to be dropped.
  bool enqueue_locked(const Sample& s) {
    if (!make_room_locked()) {
      overflowed = true;
      stats.overflow_samples += 1;
      stats.dropped_samples += 1;
      if (error.has_value()) {
        error = std::unexpected(Error{ErrorCode::io, db.path().string() + ": sample writer fell behind: " +
                                                         std::to_string(options.max_pending_samples) +
                                                         " samples waiting (max_pending_samples), sample seq " +
                                                         std::to_string(s.seq) + " and later dropped"});
      }
      return false;
    }
    const auto unit = unit_index_locked(s.raw_unit);
    if (!unit) {
      stats.dropped_samples += 1;
      if (error.has_value()) {
        error = std::unexpected(Error{ErrorCode::invalid_argument,
                                      db.path().string() + ": more than 65535 distinct raw_unit values"});
      }
      return false;
    }
    detail::QueuedSample& q = current->rows[current->size++];
    q.run_id = s.run_id;
    q.device_id = s.device_id;
    q.seq = s.seq;
    q.time_s = s.time_s;
    q.setpoint_c = s.setpoint_c;
    q.air_temp_c = s.air_temp_c;
    q.has_fixture_temp = s.fixture_temp_c.has_value();
    q.fixture_temp_c = s.fixture_temp_c.value_or(0.0);
    q.has_dut_temp = s.dut_temp_c.has_value();
    q.dut_temp_c = s.dut_temp_c.value_or(0.0);
    q.position_deg = s.position_deg;
    q.raw_value = s.raw_value;
    q.cycle = s.cycle;
    q.segment = s.segment;
    q.unit = *unit;
    pending_samples += 1;
    stats.pushed_samples += 1;
    return true;
  }

  // Called with mu held, before appending.
  bool note_first_locked() {
    if (!empty_locked()) return false;
    oldest_pending = Clock::now();
    return true;
  }

  // Move whole chunks, oldest first, into `batch`: up to max_batch_samples (at
  // least one chunk), so a transaction stays bounded when the writer fell
  // behind (flush() and close() then take several). The partly filled
  // `current` goes only when everything before it does (push() then starts a
  // fresh chunk). Returns the samples taken.
  std::size_t take_batch_locked(detail::ChunkList& batch) {
    const std::size_t limit = options.max_batch_samples;
    std::size_t taken = 0;
    std::size_t n = 0;
    while (n < full.size() && (n == 0 || taken + full[n]->size <= limit)) {
      taken += full[n]->size;
      ++n;
    }
    for (std::size_t i = 0; i < n; ++i) batch.push_back(std::move(full[i]));
    full.erase(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    if (full.empty() && current && current->size > 0 &&
        (taken == 0 || taken + current->size <= limit)) {
      taken += current->size;
      batch.push_back(std::move(current));
    }
    pending_samples -= taken;
    return taken;
  }

  void writer_loop();
  void checkpoint_loop();
  static int wal_hook(void* self, sqlite3* db, const char* name, int pages);
};

void SampleWriter::Impl::writer_loop() {
  detail::ChunkList batch;
  std::vector<std::string> batch_units;  // the writer's copy of the unit table
  std::vector<ChamberLogEntry> batch_chamber;
  const auto interval = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options.commit_interval_s));
  std::unique_lock lk(mu);
  while (true) {
    // Wait for a reason to commit: stop, flush, a full batch, or the oldest
    // pending sample reaching its deadline (started early by the last commit's
    // duration so that it is durable within commit_interval_s).
    while (!(stopping || flush_requested > flush_done || pending_samples >= options.max_batch_samples)) {
      if (empty_locked()) {
        wake.wait(lk);
        continue;
      }
      const auto deadline = oldest_pending + interval - std::min(last_commit, interval / 2);
      if (Clock::now() >= deadline) break;
      wake.wait_until(lk, deadline);
    }
    const std::uint64_t flush_target = flush_requested;
    const std::uint64_t flush_samples = flush_samples_target;
    const bool stop_after = stopping;
    const std::size_t batch_samples = take_batch_locked(batch);
    for (std::size_t i = batch_units.size(); i < units.size(); ++i) batch_units.push_back(units[i]);
    batch_chamber.swap(pending_chamber);
    const bool failed = !error.has_value();
    lk.unlock();

    Status s;
    const auto t0 = Clock::now();
    if (!failed) s = inserter->write(batch, batch_units, batch_chamber);
    const auto took = Clock::now() - t0;

    lk.lock();
    if (failed || !s) {
      if (error.has_value()) error = s;
      stats.dropped_samples += batch_samples;
    } else if (batch_samples > 0 || !batch_chamber.empty()) {
      stats.committed_samples += batch_samples;
      stats.committed_chamber += batch_chamber.size();
      stats.commits += 1;
      stats.max_batch_samples = std::max(stats.max_batch_samples, batch_samples);
      stats.max_commit_s = std::max(stats.max_commit_s, std::chrono::duration<double>(took).count());
      last_commit = took;
    }
    settled_samples += batch_samples;
    // Samples are taken in push order: the flush is done once all that were
    // pushed before it are settled (possibly over several bounded batches).
    if (settled_samples >= flush_samples) flush_done = flush_target;
    flushed.notify_all();
    for (auto& c : batch) {
      c->size = 0;
      free_chunks.push_back(std::move(c));
    }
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
    if (!ckpt_requested) break;  // stopping; a request still pending is served first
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
    return std::unexpected(Error{ErrorCode::invalid_argument, "SampleWriter: commit_interval_s must be > 0"});
  }
  if (options.max_batch_samples == 0) {
    return std::unexpected(Error{ErrorCode::invalid_argument, "SampleWriter: max_batch_samples must be > 0"});
  }
  if (options.max_pending_samples < options.max_batch_samples) {
    return std::unexpected(Error{ErrorCode::invalid_argument,
                                 "SampleWriter: max_pending_samples must be >= max_batch_samples"});
  }
  if (options.cache_kib <= 0) {
    return std::unexpected(Error{ErrorCode::invalid_argument, "SampleWriter: cache_kib must be > 0"});
  }
  OpenOptions open_options;
  open_options.busy_timeout_ms = options.busy_timeout_ms;
  open_options.cache_kib = options.cache_kib;
  auto db = Database::open(path, open_options);
  if (!db) return std::unexpected(db.error());
  std::optional<Database> ckpt;
  if (options.checkpoint_wal_pages > 0) {
    OpenOptions small;
    small.cache_kib = 2048;
    small.busy_timeout_ms = options.busy_timeout_ms;
    auto c = Database::open(path, small);
    if (!c) return std::unexpected(c.error());
    ckpt.emplace(std::move(c.value()));
  }
  auto impl = std::make_unique<Impl>(std::move(db.value()), std::move(ckpt), options);
  // A pool of two full batches, allocated and zeroed (touched) here, so push()
  // is a copy into resident memory even while the writer is one batch behind.
  constexpr std::size_t kCap = detail::SampleChunk::kCapacity;
  const std::size_t pool_chunks = std::min(
      std::max<std::size_t>(2, (2 * options.max_batch_samples + kCap - 1) / kCap),
      (options.max_pending_samples + kCap - 1) / kCap + 1);
  for (std::size_t i = 0; i < pool_chunks; ++i) impl->free_chunks.push_back(detail::new_touched_chunk());
  impl->stats.buffer_chunks = pool_chunks;
  auto inserter = detail::BatchInserter::create(impl->db);
  if (!inserter) return std::unexpected(inserter.error());
  impl->inserter.emplace(std::move(inserter.value()));
  if (impl->ckpt_db) {
    // Replaces SQLite's auto-checkpoint on the writer connection.
    sqlite3_wal_hook(impl->db.handle(), &Impl::wal_hook, impl.get());
    impl->checkpointer = std::thread([p = impl.get()] {
      ::pthread_setname_np(::pthread_self(), "ats-db-ckpt");  // shown by top -H, perf, gdb
      p->checkpoint_loop();
    });
  }
  impl->writer = std::thread([p = impl.get()] {
    ::pthread_setname_np(::pthread_self(), "ats-db-writer");
    p->writer_loop();
  });
  return std::unique_ptr<SampleWriter>(new SampleWriter(std::move(impl)));
}

SampleWriter::SampleWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SampleWriter::~SampleWriter() { (void)close(); }

void SampleWriter::push(const Sample& sample) {
  Impl& m = *impl_;
  bool notify = false;
  {
    std::lock_guard g(m.mu);
    if (m.closed || !m.error.has_value()) {
      m.count_refused_locked(1);
      return;
    }
    notify = m.note_first_locked();
    if (!m.enqueue_locked(sample)) return;
    m.stats.max_pending_samples = std::max(m.stats.max_pending_samples, m.pending_samples);
    if (m.pending_samples == m.options.max_batch_samples) notify = true;
  }
  if (notify) m.wake.notify_one();
}

void SampleWriter::push(std::span<const Sample> samples) {
  Impl& m = *impl_;
  bool notify = false;
  {
    std::lock_guard g(m.mu);
    if (m.closed || !m.error.has_value()) {
      m.count_refused_locked(samples.size());
      return;
    }
    if (!samples.empty()) notify = m.note_first_locked();
    const std::size_t before = m.pending_samples;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!m.enqueue_locked(samples[i])) {
        m.count_refused_locked(samples.size() - i - 1);
        break;
      }
    }
    m.stats.max_pending_samples = std::max(m.stats.max_pending_samples, m.pending_samples);
    if (m.pending_samples >= m.options.max_batch_samples && before < m.options.max_batch_samples) {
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
    if (m.closed || !m.error.has_value()) return;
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
  m.flush_samples_target = m.stats.pushed_samples;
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
