#include "ats/station/run/deadline.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ats::station {

RealtimeGrant request_realtime_sampling(int priority) {
  RealtimeGrant g;
  const int p = std::clamp(priority, 1, 99);
  g.timer_slack = ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0;
  sched_param sp{};
  sp.sched_priority = p;
  const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) {
    g.fifo = true;
    g.priority = p;
    g.note = "sampling thread: SCHED_FIFO priority " + std::to_string(p);
  } else {
    g.note = std::string("sampling thread: no real-time priority (SCHED_FIFO ") + std::to_string(p) +
             ": " + std::strerror(rc) + "; needs root, CAP_SYS_NICE or ulimit -r >= " + std::to_string(p) + ")";
  }
  g.note += g.timer_slack ? ", timer slack 1 ns" : ", default timer slack";
  return g;
}

DeadlineScheduler::DeadlineScheduler(thermal::Clock& clock, double t0_s, double interval_s,
                                     std::uint64_t first_index)
    : clock_(clock), t0_s_(t0_s), interval_s_(interval_s), next_(first_index) {
  if (!(interval_s > 0.0) || !std::isfinite(interval_s))
    throw std::invalid_argument("DeadlineScheduler: interval_s must be > 0");
}

std::uint64_t DeadlineScheduler::due_index() {
  const double now_s = clock_.now_s();
  const std::uint64_t k = next_;
  if (now_s < deadline_s(k + 1)) return k;
  // Latest deadline that has passed: largest j with deadline_s(j) <= now_s.
  const double j_real = std::floor((now_s - t0_s_) / interval_s_);
  auto j = static_cast<std::uint64_t>(std::max(j_real, static_cast<double>(k)));
  while (deadline_s(j + 1) <= now_s) ++j;
  while (j > k && deadline_s(j) > now_s) --j;
  missed_ += j - k;
  pending_skipped_ += j - k;
  next_ = j;
  return j;
}

Tick DeadlineScheduler::finish(std::uint64_t k, std::uint64_t skipped) {
  Tick tick;
  tick.index = k;
  tick.deadline_s = deadline_s(k);
  tick.woke_s = clock_.now_s();
  tick.lateness_s = std::max(0.0, tick.woke_s - tick.deadline_s);
  tick.skipped = skipped;
  max_lateness_s_ = std::max(max_lateness_s_, tick.lateness_s);
  next_ = k + 1;
  pending_skipped_ = 0;
  return tick;
}

Tick DeadlineScheduler::wait_next() {
  const std::uint64_t k = due_index();
  const double deadline = deadline_s(k);
  // A clock may return early (a signal interrupted a sleep): wait again.
  while (clock_.now_s() < deadline) clock_.wait_until_s(deadline);
  return finish(k, pending_skipped_);
}

std::optional<Tick> DeadlineScheduler::wait_next(const std::function<bool()>& interrupted, double slice_s) {
  const std::uint64_t k = due_index();
  const double deadline = deadline_s(k);
  while (clock_.now_s() < deadline) {
    if (interrupted && interrupted()) return std::nullopt;
    const double target = slice_s > 0.0 ? std::min(deadline, clock_.now_s() + slice_s) : deadline;
    clock_.wait_until_s(target);
    // A clock that could not move (stepped rig silent) must give the caller
    // control back rather than spin here.
    if (clock_.now_s() < target && interrupted && interrupted()) return std::nullopt;
  }
  return finish(k, pending_skipped_);
}

}  // namespace ats::station
