// profile_runner.hpp — drives a Chamber through a Timeline, one control
// period per step(), with the cascade (or air-following) law, the setpoint
// guard, link-loss handling, the controller's mode/alarm watch and the safe
// state. No threads, no I/O of its own: the caller calls step() /
// run_until_done(); events go to a callback.
//
// Each control period at time t (t_k = t_0 + k·control_period_s, absolute):
//   1. read the chamber (retryable errors retried retries_per_call times at
//      once — explicit policy, no hidden loop beyond it);
//   2. get the device temperature from the DeviceTempFn (empty function: the
//      chamber's product-temperature input, ChamberReading::product_temp_c);
//   3. classify: link down / bad reading (NaN, ±inf, missing, a value no
//      chamber can have (chamber_check.hpp), an air reading that jumped by
//      more than max_air_jump_c + kAirSlewCPerMin·Δt since the last good one,
//      or a setpoint reading that is not what the controller can hold after
//      ATS's writes: changed at the panel or by another master, or the
//      decoding changed (a word order switched mid-run makes the read-back of
//      a write match while the controller received garbage; the next
//      period's reading shows it)) / out of band (device outside
//      [min_dut, max_dut], air beyond the air limits by more than
//      air_reading_margin_c) / mode or alarm condition (ChamberWatch: loop not
//      running after one restore attempt, alarm word ≠ 0) / fatal error;
//   4. running: advance the segment logic, compute the setpoint
//      (CascadeController::update), pass it through SetpointGuard::limit and
//      write it with Chamber::apply_setpoint_c (read back; a controller that
//      does not hold what was written is a fatal error); commit what it holds;
//   5. wait until t_{k+1} on the Clock.
//
// Every setpoint goes through the guard, whose rate band starts from the
// setpoint the controller holds at the first period (SetpointGuard::hold) and
// grows by at most two control periods between writes: the first write of a
// run, the safe state, the exit hold and every resume are rate limited.
//
// Phases (what they mean physically):
//   not_started      nothing written yet.
//   preconditioning  chamber running, devices being brought to start_temp_c
//                    (reference ramps at precondition_rate_c_per_min; done
//                    when |T_dev − start| <= start_tolerance_c).
//   running          executing timeline segment `segment_index`.
//   safe_state       a fault was seen: SafeStateSpec.action is applied (hold the
//                    last good setpoint, or go to safe_temp_c through the
//                    guard); after safe_hold_s the chamber is stopped (the stop
//                    is tried every period from then on, link up or not, and
//                    sent as soon as a call succeeds). With resume_when_clear
//                    (and a non-fatal cause) the profile resumes when the link,
//                    readings, mode and alarms are good again for
//                    resume_after_clear_s: the current segment continues from
//                    the present device temperature.
//   exit_hold        the station is leaving (begin_exit_hold): the setpoint is
//                    brought to the hold target through the guard, then kept.
//   completed        every segment done; the last setpoint stays applied
//                    (the chamber is left running at the final target).
//   stopped          chamber stopped after safe_hold_s in safe state (terminal).
//
// Faults → safe state:
//   link (read or write) failing continuously for >= max_outage_s, measured
//   from the last period in which every call succeeded to the end of the
//   failing calls (so it is honoured within one control period),
//   device/air reading invalid for >= max_bad_reading_s (0: at once),
//   a reading out of band, a mode/alarm condition (at once), any fatal error
//   (no resume). Until the outage threshold the last written setpoint stays in force.
//
// Segment completion: hold after duration_s of running time; ramp when the
// reference reaches the target (the device follows within the lag); soak when
// the reference is at target and SoakDetector says stable (rate from the
// device temperature over soak_rate_window_s), or max_duration_s elapsed
// (event soak_timeout, go on). Time spent in safe state does not count
// towards a segment.
//
// ETA: remaining = rest of the current segment (hold: duration − elapsed;
// ramp: |target − r| / rate; soak: its nominal estimate − elapsed, at least the
// rest of stable_for_s, at most max_duration_s − elapsed) + the nominal
// durations of the segments after it; eta_s = now + remaining.
#pragma once

#include "ats/thermal/cascade.hpp"
#include "ats/thermal/chamber.hpp"
#include "ats/thermal/chamber_watch.hpp"
#include "ats/thermal/clip_report.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/profile_spec.hpp"
#include "ats/thermal/setpoint_guard.hpp"
#include "ats/thermal/soak.hpp"
#include "ats/thermal/thermal_event.hpp"
#include "ats/thermal/timeline.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>

namespace ats::thermal {

using DeviceTempFn = std::function<std::optional<double>()>;

/// No climatic chamber's air moves faster than this, °C/min (allowance of the air-jump check).
inline constexpr double kAirSlewCPerMin = 30.0;

struct RunnerConfig {
  CascadeParams control;                  ///< mode (cascade / air_following) and gains
  double control_period_s = 5.0;          ///< one read-compute-write cycle, s (> 0)
  int retries_per_call = 2;               ///< immediate retries of a retryable chamber call
  double max_outage_s = 30.0;             ///< link failing this long → safe state, s
  double max_bad_reading_s = 0.0;         ///< invalid readings this long → safe state, s
  double air_reading_margin_c = 2.0;      ///< air reading beyond the air limits by more → safe state
  /// An air reading that moved by more than this (+ kAirSlewCPerMin × the time
  /// since the last good one) is not a physical change but a decoding one, °C.
  double max_air_jump_c = 5.0;
  double soak_rate_window_s = 120.0;      ///< slope window for the soak criterion, s
  double start_tolerance_c = 1.0;         ///< preconditioning done within this of start_temp_c
  double precondition_rate_c_per_min = 0.0;  ///< 0: limits.max_rate_c_per_min
  double precondition_max_s = 4 * 3600.0;    ///< give up waiting (event) and start the profile
  double resume_after_clear_s = 0.0;      ///< conditions must stay clear this long before resuming
  double clip_event_min_interval_s = 300.0;  ///< at most one limit_clip event (and summary) per this interval, s
  SafeStateSpec safe;
};

enum class RunPhase { not_started, preconditioning, running, safe_state, exit_hold, completed, stopped };
const char* run_phase_name(RunPhase phase);

struct RunnerState {
  RunPhase phase = RunPhase::not_started;
  double time_s = 0.0;
  int segment_index = -1;         ///< into Timeline::segments, -1 before the first
  int cycle = 0;                  ///< 1-based, 0 before the first
  double segment_elapsed_s = 0.0; ///< running time in the current segment, s
  double reference_c = NAN;       ///< device-temperature reference r, °C
  double air_setpoint_c = NAN;    ///< last setpoint written, as the controller holds it (read back), °C
  /// The setpoint the controller holds as read in this period (the read-back
  /// of this period's write, else the period's reading), °C; NaN when nothing
  /// could be read this period.
  double held_setpoint_c = NAN;
  bool reading_fresh = false;     ///< the chamber answered this period (air_temp_c is this period's)
  double device_temp_c = NAN;     ///< last device reading, °C (NaN when invalid)
  double air_temp_c = NAN;        ///< last air reading, °C
  double remaining_s = NAN;       ///< estimated time to completion, s
  double eta_s = NAN;             ///< time_s + remaining_s
  std::string safe_reason;        ///< why the safe state was entered (last time)
  bool last_clipped = false;      ///< the guard changed the last setpoint
  std::uint64_t periods = 0, writes = 0, failed_calls = 0, safe_entries = 0, resumes = 0;
  std::uint64_t clipped_writes = 0;  ///< setpoints the guard changed
  std::uint64_t significant_clips = 0;  ///< ... by more than the encoding's resolution
  double loop_off_s = 0.0;        ///< time the controller's loop was seen not running while expected, s
  double alarm_s = 0.0;           ///< time the controller's alarm word was seen set, s
};

class ProfileRunner {
 public:
  /// Chamber and clock must outlive the runner. Throws std::invalid_argument
  /// on invalid limits or config (control_period_s <= 0, retries < 0,
  /// safe_temp_c outside the DUT limits) or an empty timeline — plans are
  /// validated (build_timeline) before this, so these are programmer errors.
  ProfileRunner(Chamber& chamber, Clock& clock, Timeline timeline, const ThermalLimits& limits,
                const RunnerConfig& config, DeviceTempFn device_temp = {}, EventFn on_event = {});
  ProfileRunner(const ProfileRunner&) = delete;             // drives one chamber link
  ProfileRunner& operator=(const ProfileRunner&) = delete;

  /// One control period at the current clock time, then wait (Clock) until the
  /// next absolute deadline. Returns false once completed or stopped.
  bool step();
  /// step() until completed/stopped or the clock passes max_time_s. Returns the phase.
  RunPhase run_until_done(double max_time_s = std::numeric_limits<double>::infinity());

  /// The station is leaving (stop, abort, end of run): from the next step()
  /// on, bring the setpoint to `target_c` (clamped into the air limits)
  /// through the guard at most at max_rate_c_per_min, then keep it there
  /// (phase exit_hold; no resume, no chamber stop). `reason` goes into the
  /// exit_hold event. When nothing was ever written (not_started) or the
  /// chamber was stopped, there is nothing to hold: exit_hold_reached() at once.
  void begin_exit_hold(double target_c, const std::string& reason);
  /// The controller holds the exit target (within the encoding's resolution),
  /// or there is nothing to hold, or the controller refused a write (fatal:
  /// nothing more can be done; event exit_hold_failed).
  bool exit_hold_reached() const;
  /// Report what is still pending (the clip summary), e.g. when the station leaves.
  void flush_reports();

  const RunnerState& state() const { return state_; }
  const Timeline& timeline() const { return timeline_; }
  const SetpointGuard& guard() const { return guard_; }
  bool done() const { return state_.phase == RunPhase::completed || state_.phase == RunPhase::stopped; }

 private:
  /// One period's readings, classified.
  struct Sample {
    bool link_ok = false;
    ChamberReading reading;
    std::optional<std::string> fatal;
    std::optional<double> device_c;  ///< set only when finite
    bool device_bad = false;
    bool air_bad = false;
    std::string air_bad_why;
    std::string out_of_band;  ///< non-empty: why the readings are out of band
    std::string condition;    ///< non-empty: mode / alarm condition (ChamberWatch)
    bool clear() const {
      return link_ok && !fatal && !device_bad && !air_bad && out_of_band.empty() && condition.empty() && device_c;
    }
  };
  void control_period(double t_s);
  Sample sample(double t_s);
  /// After a link loss, a setpoint other than the last write: check_chamber_at_connect(), then
  /// the guard anchored at what the controller holds (true); false (and s.fatal on a fatal check) otherwise.
  bool reanchor_after_link_loss(double t_s, Sample& s);
  void watch(double t_s, Sample& s);
  void exit_period(double t_s, const Sample& s);
  void try_stop(double t_s);
  void normal_period(double t_s, const Sample& s);
  void run_control(double t_s, const Sample& s);
  void advance_segments(double t_s, double device_c, double dt_s);
  void enter_segment(double t_s, int index);
  void enter_safe(double t_s, const std::string& reason, bool fatal);
  void safe_period(double t_s, const Sample& s);
  void resume(double t_s, const Sample& s);
  bool write_setpoint(double t_s, double requested_c, std::optional<double> device_c);
  void note_link_error(double t_s, const Error& e);
  void update_estimates(double t_s);
  void emit(double t_s, const std::string& kind, const std::string& message);
  template <class F>
  auto with_retries(F&& call);

  Chamber& chamber_;
  Clock& clock_;
  Timeline timeline_;
  ThermalLimits limits_;
  RunnerConfig config_;
  DeviceTempFn device_temp_;
  EventFn on_event_;
  SetpointGuard guard_;
  CascadeController controller_;
  std::unique_ptr<SoakDetector> soak_;
  ChamberWatch watch_;
  ClipReport clips_;
  RunnerState state_;
  std::optional<double> exit_target_c_;  ///< set by begin_exit_hold
  bool exit_written_ = false;            ///< the exit target itself was written and read back
  bool exit_fatal_ = false;              ///< the controller refused a write while leaving
  bool stop_refused_ = false;            ///< stop_failed already reported

  std::optional<double> t0_s_;
  std::uint64_t k_ = 0;
  std::optional<double> last_run_t_s_;   ///< last period that ran the control law
  double last_good_link_s_ = 0.0;        ///< last period in which every chamber call succeeded
  bool period_failed_ = false;
  bool outage_active_ = false;
  std::string last_link_error_;
  std::optional<double> bad_since_s_;
  std::optional<std::pair<double, double>> last_good_air_;  ///< (t_s, air_c) of the last good reading
  /// The link was lost since the last good reading: a controller that comes back (restarted,
  /// power-cycled) may hold another setpoint than ATS last wrote; re-checked as at connect.
  bool link_lost_since_good_ = false;
  std::optional<double> clear_since_s_;
  double safe_since_s_ = 0.0;
  bool safe_resumable_ = false;
  RunPhase phase_before_safe_ = RunPhase::running;
  bool controller_ready_ = false;
  bool started_ = false;
  double precondition_elapsed_s_ = 0.0;
  std::optional<double> last_clip_event_s_;
  double segment_target_c_ = 0.0;   ///< target of the current segment / preconditioning
  double segment_rate_c_per_min_ = 0.0;
};

// Explicit retry policy: a retryable failure is repeated at most
// retries_per_call times at once; every failed call is counted.
template <class F>
auto ProfileRunner::with_retries(F&& call) {
  auto r = call();
  for (int i = 0; !r.has_value() && kind_of(r) == OutcomeKind::retryable && i < config_.retries_per_call; ++i) {
    ++state_.failed_calls;
    r = call();
  }
  if (!r.has_value()) ++state_.failed_calls;
  return r;
}


}  // namespace ats::thermal
