// shared_stepped_clock.hpp — stepped time that one thread moves while a
// simulator server's thread reads it (the scanner, positioner and accelerometer
// bank servers answer from their own thread, at the time of this clock).
//
// Like thermal::SteppedClock, time moves only in wait_until_s, which jumps to the
// deadline; unlike it, now_s() may be read from any thread at any time (the time
// is one std::atomic<double>), and nothing is called back on a step.
#pragma once

#include "ats/thermal/clock.hpp"

#include <atomic>

namespace ats::station {

class SharedSteppedClock final : public thermal::Clock {
 public:
  /// Simulated seconds since the clock's epoch (0 at construction).
  double now_s() const override { return t_s_.load(); }
  /// now_s() := deadline_s when it is in the future; a deadline in the past
  /// (or NaN) leaves time where it is. Never blocks.
  void wait_until_s(double deadline_s) override {
    if (deadline_s > t_s_.load()) t_s_.store(deadline_s);
  }

 private:
  std::atomic<double> t_s_{0.0};
};

}  // namespace ats::station
