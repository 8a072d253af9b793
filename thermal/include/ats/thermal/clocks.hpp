// clocks.hpp — the three implementations of ats::thermal::Clock.
//
// All three keep absolute deadlines: wait_until_s(t) targets the instant t
// of the clock's own epoch, so repeated waits never accumulate drift.
//
//   RealClock    wall time (std::chrono::steady_clock), epoch = construction.
//   ScaledClock  now_s = scale · (steady elapsed); wait sleeps until the wall
//                instant epoch + deadline/scale (e.g. scale 600: 10 min of
//                simulated time per wall second).
//   SteppedClock time moves only in wait_until_s, which jumps to the deadline
//                and calls an optional advance callback with the step dt_s so
//                a simulator (in-process or remote) advances by the same amount.
#pragma once

#include "ats/thermal/clock.hpp"

#include <chrono>
#include <functional>

namespace ats::thermal {

class RealClock final : public Clock {
 public:
  RealClock();
  double now_s() const override;
  /// Sleeps until the absolute instant; returns at once if it has passed.
  void wait_until_s(double deadline_s) override;

 private:
  std::chrono::steady_clock::time_point epoch_;
};

class ScaledClock final : public Clock {
 public:
  /// scale > 0 (simulated seconds per wall second); throws std::invalid_argument
  /// otherwise (programmer error).
  explicit ScaledClock(double scale);
  double now_s() const override;
  void wait_until_s(double deadline_s) override;
  double scale() const { return scale_; }

 private:
  double scale_;
  std::chrono::steady_clock::time_point epoch_;
};

class SteppedClock final : public Clock {
 public:
  /// Called with dt_s > 0 each time wait_until_s moves time forward.
  using AdvanceFn = std::function<void(double dt_s)>;

  explicit SteppedClock(double start_s = 0.0, AdvanceFn on_advance = {});
  double now_s() const override { return now_s_; }
  /// now_s() := deadline_s when it is in the future, then on_advance(dt_s).
  /// A deadline in the past (or NaN) leaves time unchanged and calls nothing.
  void wait_until_s(double deadline_s) override;
  void set_on_advance(AdvanceFn on_advance) { on_advance_ = std::move(on_advance); }

 private:
  double now_s_;
  AdvanceFn on_advance_;
};

}  // namespace ats::thermal
