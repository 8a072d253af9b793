// deadline.hpp — sampling at equal intervals on absolute deadlines.
//
// Model: the k-th sample is due at
//
//     t_k = t0_s + k · interval_s
//
// computed from k each time (never by adding interval_s to the previous
// deadline), so no drift accumulates: after a million samples the deadline is
// exactly where the formula puts it, whatever each wake-up's lateness was.
//
// A deadline is *missed* when the next one has already passed before the
// scheduler could wait for it (a scan took longer than one interval, the
// process was descheduled): the scheduler then skips to the latest deadline
// that has passed, so sample indices stay on the grid and the gap is visible
// in the data, and counts each skipped deadline.
#pragma once

#include "ats/thermal/clock.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace ats::station {

/// What request_realtime_sampling() obtained for the calling thread.
struct RealtimeGrant {
  bool fifo = false;        ///< the thread runs SCHED_FIFO at `priority`
  int priority = 0;         ///< SCHED_FIFO priority obtained (1…99), 0 when not
  bool timer_slack = false; ///< timer slack set to 1 ns (wake-ups not coalesced by up to 50 µs)
  std::string note;         ///< one line for the log: what was obtained, or why not
};

/// Asks the kernel to treat the CALLING thread as a real-time sampling
/// thread: SCHED_FIFO at `priority` (so a wake-up at a deadline preempts
/// every ordinary thread, e.g. a parallel build, instead of waiting for its
/// time slice) and a timer slack of 1 ns (prctl PR_SET_TIMERSLACK).
/// Permitted for root / CAP_SYS_NICE / a RLIMIT_RTPRIO >= priority; when not,
/// the thread stays as it was and `note` says so (never an error: sampling
/// works without it, only with more lateness on a loaded machine). The kernel's
/// RT throttling (sched_rt_runtime_us, 95 % by default) keeps a runaway FIFO
/// thread from starving the machine. `priority` is clamped to 1…99.
RealtimeGrant request_realtime_sampling(int priority = 10);

/// One deadline reached.
struct Tick {
  std::uint64_t index = 0;     ///< k: sample index (sequence number in the run)
  double deadline_s = 0.0;     ///< t_k on the scheduler's clock, s
  double woke_s = 0.0;         ///< clock time when wait_next returned, s (>= deadline_s)
  double lateness_s = 0.0;     ///< woke_s − deadline_s, s (>= 0)
  std::uint64_t skipped = 0;   ///< deadlines missed just before this one
};

class DeadlineScheduler {
 public:
  /// `clock` must outlive the scheduler. `interval_s` > 0 (else std::invalid_argument:
  /// a programmer error — plans are validated before). The first deadline is
  /// index `first_index` at t0_s + first_index · interval_s (resume continues a run's grid).
  DeadlineScheduler(thermal::Clock& clock, double t0_s, double interval_s,
                    std::uint64_t first_index = 0);

  /// Wait (through the clock) until the next due deadline and return it. When
  /// one or more deadlines have already passed, skips to the latest passed
  /// one without waiting and counts the skipped ones as missed.
  Tick wait_next();

  /// Same, but waits in slices of at most `slice_s` clock seconds and returns
  /// nullopt as soon as `interrupted()` is true between slices (operator
  /// request, signal), before the deadline is reached. The next call aims
  /// at the same deadline again, so nothing is skipped or counted twice.
  /// slice_s <= 0 means one wait for the whole remaining time.
  std::optional<Tick> wait_next(const std::function<bool()>& interrupted, double slice_s);

  /// t_k = t0_s + k · interval_s, s.
  double deadline_s(std::uint64_t k) const { return t0_s_ + static_cast<double>(k) * interval_s_; }
  /// Index of the deadline wait_next() will aim for.
  std::uint64_t next_index() const { return next_; }
  /// Deadlines skipped so far.
  std::uint64_t missed_count() const { return missed_; }
  /// Largest lateness seen so far, s.
  double max_lateness_s() const { return max_lateness_s_; }
  double t0_s() const { return t0_s_; }
  double interval_s() const { return interval_s_; }

 private:
  std::uint64_t due_index();  // skip passed deadlines, count them
  Tick finish(std::uint64_t k, std::uint64_t skipped);

  thermal::Clock& clock_;
  double t0_s_;
  double interval_s_;
  std::uint64_t next_;
  std::uint64_t missed_ = 0;
  std::uint64_t pending_skipped_ = 0;  // skipped before an interrupted wait
  double max_lateness_s_ = 0.0;
};

}  // namespace ats::station
