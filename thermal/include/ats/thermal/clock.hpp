// clock.hpp — the one clock interface (DESIGN.md "Time").
//
// Production uses real time. The virtual rig uses a time-scaled clock (e.g.
// 600× faster than wall time) or a stepped clock that only moves when the
// station advances it — deterministic and as fast as the protocols allow.
// Deadlines are absolute: callers compute t_k = t0 + k·interval_s and wait
// until it, so no drift accumulates from repeated sleeps.
#pragma once

namespace ats::thermal {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Seconds since this clock's epoch (start of the run or of the simulation).
  virtual double now_s() const = 0;
  /// Block (or, in stepped mode, advance) until now_s() >= deadline_s.
  virtual void wait_until_s(double deadline_s) = 0;
};

}  // namespace ats::thermal
