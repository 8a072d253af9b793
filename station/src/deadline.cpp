#include "ats/station/deadline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ats::station {

DeadlineScheduler::DeadlineScheduler(thermal::Clock& clock, double t0_s, double interval_s,
                                     std::uint64_t first_index)
    : clock_(clock), t0_s_(t0_s), interval_s_(interval_s), next_(first_index) {
  if (!(interval_s > 0.0) || !std::isfinite(interval_s))
    throw std::invalid_argument("DeadlineScheduler: interval_s must be > 0");
}

Tick DeadlineScheduler::wait_next() {
  Tick tick;
  const double now_s = clock_.now_s();
  std::uint64_t k = next_;
  if (now_s >= deadline_s(k + 1)) {
    // Latest deadline that has passed: largest j with deadline_s(j) <= now_s.
    double j_real = std::floor((now_s - t0_s_) / interval_s_);
    auto j = static_cast<std::uint64_t>(std::max(j_real, static_cast<double>(k)));
    while (deadline_s(j + 1) <= now_s) ++j;
    while (j > k && deadline_s(j) > now_s) --j;
    tick.skipped = j - k;
    missed_ += tick.skipped;
    k = j;
  }
  const double deadline = deadline_s(k);
  if (clock_.now_s() < deadline) clock_.wait_until_s(deadline);
  tick.index = k;
  tick.deadline_s = deadline;
  tick.woke_s = clock_.now_s();
  tick.lateness_s = std::max(0.0, tick.woke_s - deadline);
  max_lateness_s_ = std::max(max_lateness_s_, tick.lateness_s);
  next_ = k + 1;
  return tick;
}

}  // namespace ats::station
