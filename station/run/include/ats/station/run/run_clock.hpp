// run_clock.hpp — the clocks the run engine uses besides thermal::RealClock.
//
//   ProfileClock     the ProfileRunner's view of time: the run clock minus the
//                    time spent paused (so a pause neither counts towards a
//                    segment nor makes a ramp reference jump), and a
//                    wait_until_s that does nothing — the engine owns waiting
//                    (DeadlineScheduler), the runner is stepped once per sample.
//   RigSteppedClock  stepped time shared with the virtual rig: now_s() is the
//                    rig's simulated time; wait_until_s(t) asks the rig to
//                    advance by t − now through the simulator control block
//                    (sim_control.hpp, register kAdvanceMs) over its own Modbus
//                    TCP connection, so the chamber model, the instruments and
//                    the station all see the same simulated time.
//   RigScaledClock   the rig runs its own time at `scale` × wall time; this
//                    clock runs at the same scale from the rig's simulated time
//                    read at connect, so both share an epoch.
//
// The rig is told apart from hardware only by its control block answering
// (probe_rig_time): a real controller answers ILLEGAL DATA ADDRESS there.
#pragma once

#include "ats/thermal/clock.hpp"
#include "ats/thermal/link_config.hpp"
#include "ats/thermal/modbus_link.hpp"
#include "ats/thermal/error.hpp"

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace ats::station {

class ProfileClock final : public thermal::Clock {
 public:
  /// `base` must outlive this clock.
  explicit ProfileClock(const thermal::Clock& base) : base_(base) {}
  /// base.now_s() − epoch − paused time, s.
  double now_s() const override { return base_.now_s() - offset_s_; }
  /// Does nothing: the engine waits on the base clock.
  void wait_until_s(double) override {}
  /// Shift the view back by dt_s (time spent paused, or the run epoch).
  void add_offset_s(double dt_s) { offset_s_ += dt_s; }

 private:
  const thermal::Clock& base_;
  double offset_s_ = 0.0;
};

/// What the rig's control block says about its time.
struct RigTime {
  bool stepped = true;      ///< false: scaled
  double time_scale = 1.0;  ///< scaled mode: sim s per wall s
  double sim_time_s = 0.0;
};

/// Read mode, scale and sim time from the control block at `link`. nullopt
/// when the block does not answer with a version >= 1 (real hardware, or no rig).
std::optional<RigTime> probe_rig_time(thermal::ModbusLink& link);

class RigSteppedClock final : public thermal::Clock {
 public:
  /// Opens its own connection to `endpoint` (TCP). `link` timeouts as in the plan.
  RigSteppedClock(const thermal::ModbusEndpoint& endpoint, const thermal::LinkConfig& link);
  RigSteppedClock(const RigSteppedClock&) = delete;             // owns a Modbus connection
  RigSteppedClock& operator=(const RigSteppedClock&) = delete;  // owns a Modbus connection

  /// Connect and read the rig's sim time (and check it is in stepped mode).
  /// Fatal when the control block does not answer or the rig is scaled.
  [[nodiscard]] thermal::Status connect();

  double now_s() const override { return now_s_; }
  /// Advance the rig to deadline_s (whole ms on the wire, carried exactly).
  /// When the write fails (rig silent: fault injection), time does not move:
  /// the call sleeps the retry back-off in wall time and returns early; the
  /// failure count and last error say why.
  void wait_until_s(double deadline_s) override;

  std::uint64_t failed_advances() const { return failed_; }
  const std::string& last_error() const { return last_error_; }

 private:
  thermal::ModbusLink link_;
  double now_s_ = 0.0;
  std::uint64_t sim_ms_ = 0;  ///< rig time as last confirmed, ms
  std::uint64_t failed_ = 0;
  std::string last_error_;
};

class RigScaledClock final : public thermal::Clock {
 public:
  /// now_s = start_sim_s + scale · (wall elapsed since construction).
  RigScaledClock(double start_sim_s, double scale);
  double now_s() const override;
  void wait_until_s(double deadline_s) override;

 private:
  double start_s_;
  double scale_;
  std::chrono::steady_clock::time_point epoch_;
};

}  // namespace ats::station
