// setpoint_guard.hpp — the one place where air setpoints are clipped.
//
// Every setpoint the station writes to a chamber goes through
// SetpointGuard::limit() and, once written, SetpointGuard::commit(). The
// cascade controller also asks limit() for its saturation (anti-windup), so
// the clipping rule exists once.
//
// Rule (limits from the plan, ThermalLimits), with w = last committed setpoint
// at time t_w and d = device temperature reading:
//
//   A = [min_air_temp_c, max_air_temp_c]                       always
//   S = [w − R·Δ/60, w + R·Δ/60]   R = max_rate_c_per_min, Δ = min(t − t_w, max_interval_s),
//                                  when something was committed (or seeded with
//                                  what the controller holds, see hold())
//   D = [d − max_air_dut_diff_c, d + max_air_dut_diff_c]      when d is finite
//   S also narrows to the band around every write attempted since w whose
//   outcome is unknown (a timeout after the request went out may or may not
//   have reached the controller, see attempted()): the controller then holds w
//   or one of them, and the next setpoint is rate limited from either.
//
//   F = A ∩ S ∩ D if that is not empty, else the point of A ∩ S nearest D
//   setpoint = clamp(request, F)
//
// Priority when the three cannot all hold (device reading jumped): air limits,
// then rate, then the air–device difference — the guard moves the setpoint
// towards the allowed difference at the maximum rate. A non-finite request is
// replaced by the last committed setpoint (or, before any, the middle of the
// DUT range) and flagged. Whatever the inputs (NaN, ±inf), the returned
// setpoint is finite and inside A.
#pragma once

#include "ats/thermal/error.hpp"
#include "ats/thermal/profile_spec.hpp"

#include <cmath>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace ats::thermal {

/// Checks the limits themselves: all finite, min < max for air and DUT, the
/// DUT range inside the air range, max_rate_c_per_min > 0,
/// max_air_dut_diff_c > 0. Fatal Error naming the field otherwise.
[[nodiscard]] Status validate_limits(const ThermalLimits& limits);

struct GuardDecision {
  double requested_c = 0.0;    ///< what the caller asked for (may be NaN)
  double setpoint_c = 0.0;     ///< what may be written: finite, inside the air limits
  bool request_invalid = false;
  bool clipped_air = false;    ///< air limits moved the request
  bool clipped_rate = false;   ///< rate limit moved it
  bool clipped_diff = false;   ///< air–device difference moved it
  bool diff_unreachable = false;  ///< A ∩ S ∩ D was empty
  bool clipped() const { return request_invalid || clipped_air || clipped_rate || clipped_diff; }
};

class SetpointGuard {
 public:
  /// Throws std::invalid_argument when validate_limits() fails (a plan is
  /// validated before a guard is built, so this is a programmer error).
  explicit SetpointGuard(const ThermalLimits& limits);

  /// Pure: what may be written at time t_s for `requested_c`, given the
  /// device reading (nullopt / NaN = unknown). Does not change state.
  GuardDecision limit(double t_s, double requested_c, std::optional<double> device_temp_c) const;

  /// Record a setpoint that was actually written at t_s (call after a
  /// successful write of a value returned by limit()): preferably the value
  /// the controller holds (read back).
  void commit(double t_s, double written_c);

  /// A write of `value_c` (a value returned by limit()) was attempted at t_s
  /// and failed: the controller may hold it or not. Until the next commit()
  /// the rate band also stays around it (at most kMaxAttempts are kept).
  void attempted(double t_s, double value_c);

  /// Seed the rate band with the setpoint the controller already holds at
  /// t_s (before the first write of a run), so the first write is rate
  /// limited from it. Same as commit().
  void hold(double t_s, double held_c) { commit(t_s, held_c); }

  /// Cap on the time the rate band grows by between two writes, s (> 0;
  /// default: none). After a long gap (link down, writes failing) the
  /// setpoint then moves on from where the controller holds it at the
  /// maximum rate instead of stepping.
  void set_max_interval_s(double max_interval_s);

  /// The controller may hold `setpoint_c`: it is within `tolerance_c` of the
  /// last committed setpoint or of a write attempted since (false before any).
  bool may_hold(double setpoint_c, double tolerance_c) const;

  std::optional<double> last_written_c() const { return last_c_; }
  std::optional<double> last_written_at_s() const { return last_t_s_; }
  /// Forget the committed history (next limit() has no rate band).
  void reset() { last_c_.reset(); last_t_s_.reset(); attempts_.clear(); }
  const ThermalLimits& limits() const { return limits_; }

 private:
  ThermalLimits limits_;
  static constexpr std::size_t kMaxAttempts = 8;
  double max_interval_s_ = INFINITY;
  std::vector<std::pair<double, double>> attempts_;  ///< (t_s, value_c) since the last commit
  std::optional<double> last_c_;
  std::optional<double> last_t_s_;
};

}  // namespace ats::thermal
