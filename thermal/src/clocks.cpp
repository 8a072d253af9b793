#include "ats/thermal/clocks.hpp"

#include <time.h>

#include <cerrno>
#include <stdexcept>

namespace ats::thermal {

namespace {
using Seconds = std::chrono::duration<double>;

double elapsed_s(std::chrono::steady_clock::time_point epoch) {
  return Seconds(std::chrono::steady_clock::now() - epoch).count();
}

// One absolute sleep on CLOCK_MONOTONIC (the clock std::chrono::steady_clock
// reads on Linux): the kernel wakes the thread at the instant itself, so
// neither the time between computing "how long" and sleeping nor a signal
// interrupting the sleep moves the wake-up (std::this_thread::sleep_until in
// libstdc++ 12 converts to a relative nanosleep).
void sleep_until_wall(std::chrono::steady_clock::time_point epoch, double wall_s) {
  const auto target = epoch + std::chrono::duration_cast<std::chrono::steady_clock::duration>(Seconds(wall_s));
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(target.time_since_epoch()).count();
  if (ns <= 0) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}
}  // namespace

RealClock::RealClock() : epoch_(std::chrono::steady_clock::now()) {}

double RealClock::now_s() const { return elapsed_s(epoch_); }

void RealClock::wait_until_s(double deadline_s) {
  if (!(deadline_s > now_s())) return;  // past or NaN
  sleep_until_wall(epoch_, deadline_s);
}

ScaledClock::ScaledClock(double scale) : scale_(scale), epoch_(std::chrono::steady_clock::now()) {
  if (!(scale > 0.0)) throw std::invalid_argument("ScaledClock: scale must be > 0");
}

double ScaledClock::now_s() const { return elapsed_s(epoch_) * scale_; }

void ScaledClock::wait_until_s(double deadline_s) {
  if (!(deadline_s > now_s())) return;
  sleep_until_wall(epoch_, deadline_s / scale_);
}

SteppedClock::SteppedClock(double start_s, AdvanceFn on_advance)
    : now_s_(start_s), on_advance_(std::move(on_advance)) {}

void SteppedClock::wait_until_s(double deadline_s) {
  if (!(deadline_s > now_s_)) return;
  const double dt_s = deadline_s - now_s_;
  now_s_ = deadline_s;
  if (on_advance_) on_advance_(dt_s);
}

}  // namespace ats::thermal
