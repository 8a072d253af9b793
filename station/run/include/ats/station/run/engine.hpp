// engine.hpp — the run engine: one thermal run of one plan, from preparation
// to a verdict, owning the lifecycle (run_state.hpp) and the sampling grid.
//
// What run() does, by state (see run_state.hpp for what each means physically):
//   preparing        check the sampling interval is feasible (scan_duration_s)
//                    and build the timeline; refuse (aborted) before anything moves.
//   connecting       configure the scanner's scan list, read the chamber once,
//                    read the positioner's angle: links proven, no setpoint applied.
//   preconditioning  ProfileRunner brings the devices to the start temperature.
//   running          ProfileRunner follows the timeline, segment by segment.
//   paused           operator pause: the runner is not stepped (the chamber
//                    keeps its last setpoint), its clock is frozen; the chamber
//                    is read for the samples, which continue.
//   suspended        the runner is in its safe state (chamber link lost, reading
//                    out of band, an instrument link lost — LinkSupervisor: the
//                    runner is then given no device temperature, so the profile
//                    holds): the chamber goes to the plan's safe state; lost
//                    instrument links are reopened with bounded back-off; the
//                    runner resumes by itself once every condition has held
//                    clear for recovery.clear_for_s, and the engine returns to
//                    the state the run was in. With safe_state.resume_when_clear
//                    = false, or on a fatal chamber error, the engine aborts at
//                    once; it also aborts (SuspensionPolicy) on more than
//                    recovery.max_suspensions_per_hour suspensions within an
//                    hour and on one lasting longer than recovery.recover_within_s.
//   finishing        profile done: flush, verdict per device.
//   completed / aborted / interrupted: see run_state.hpp. On abort the
//                    chamber is sent to its safe state: go_to_safe_temp writes
//                    the controller's ramp rate (max_rate_c_per_min, when the
//                    map has one) and safe_temp_c; hold keeps the setpoint;
//                    safe_hold_s = 0 also stops the chamber. The chamber is then
//                    left to its own controller: the process ends.
//
// Sampling: sample k is due at t_k = epoch + k·interval_s on the run clock
// (DeadlineScheduler: no drift, missed deadlines counted). Each sample: lost
// links whose reconnect is due are tried, every positioner angle visited and
// scanned (Sampler, faulted channels retried; ChannelWatch tells each streak
// of a failing channel once), then one ProfileRunner control period with the
// fresh device temperature, then the sample (with the chamber reading of that
// period) goes to the RunRecorder at once.
//
// Every state change is an event whose detail is {"from":…,"to":…,
// "operator_pause":bool}: a resumed run reads the last one back to resume
// paused when an operator pause was in force (ResumePoint::paused).
//
// Device temperature for the cascade: the scanner's fixture channel when the
// plan has one, else the mean of the devices' internal sensors, else the
// chamber's product probe (the runner's default).
//
// Operator requests (request_pause/resume/abort/interrupt) only set lock-free
// atomics: they are safe from signal handlers and other threads, and are acted
// on between wait slices (at most wait_slice_s of run-clock time later).
// A request that does not apply in the current state (pause while finishing,
// resume when not paused) is logged as an operator event and ignored.
#pragma once

#include "ats/station/run/deadline.hpp"
#include "ats/station/run/link_supervisor.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/run/progress.hpp"
#include "ats/station/run/run_recorder.hpp"
#include "ats/station/run/run_sample.hpp"
#include "ats/station/run/run_state.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/run/verdict.hpp"
#include "ats/thermal/chamber.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/profile_runner.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ats::station {

/// Open links the engine drives (not owned). positioner null iff the plan has none.
struct EngineInstruments {
  thermal::Chamber* chamber = nullptr;
  Scanner* scanner = nullptr;
  Positioner* positioner = nullptr;
};

/// Where a resumed run continues (see run_resume.hpp for how it is found).
struct ResumePoint {
  std::uint64_t next_sample = 0;   ///< first k to take (the grid continues)
  int segment_index = 0;           ///< into the full timeline: segment in progress at the last sample
  double segment_elapsed_s = 0.0;  ///< time already spent in it, s (holds continue with the rest)
  std::uint64_t samples_before = 0;    ///< samples the run already took (one chamber_log row each)
  /// Grid samples that interruptions left out before this session (not
  /// expected of the devices: the station was not running).
  std::uint64_t gap_samples = 0;
  bool paused = false;                 ///< an operator pause was in force when the run stopped
  std::vector<DeviceData> prior;       ///< readings already stored, per device (for the verdict)
};

struct EngineOptions {
  std::string run_id;            ///< GUID, shown in progress (JSON "guid") and messages
  std::int64_t run_row_id = 0;   ///< runs.id, shown in progress (JSON "run_id")
  /// Run time 0 on the engine's clock: t_k = epoch_s + k · interval_s.
  double epoch_s = 0.0;
  std::optional<ResumePoint> resume;
  /// Longest single wait before operator requests are looked at, run-clock s.
  /// 0: min(interval_s, 0.2 s) on real time; stepped clocks wait whole intervals.
  double wait_slice_s = 0.0;
  /// Called after every sample (and at every state change) with the progress.
  std::function<void(const ProgressSnapshot&)> on_progress;
  /// One line for the operator at every state change and fault.
  std::function<void(const std::string&)> on_message;
  /// Every state change (after it is recorded): for supervisors (`ats run --json`).
  std::function<void(const Transition&)> on_state;
  /// Called after every sample with the run time, s (tests inject faults here).
  std::function<void(double run_time_s, std::uint64_t k)> after_sample;
  /// A lost link came back (after its event): `ats run` reads the identity again
  /// (run_instruments.hpp) and records an instrument that changed.
  std::function<void(const LinkChange&)> on_link_restored;
};

struct RunSummary {
  RunState final_state = RunState::idle;
  std::string reason;                 ///< of the last transition
  std::uint64_t samples = 0;          ///< taken over the whole run (every session)
  std::uint64_t session_samples = 0;  ///< taken by this process
  std::uint64_t missed_deadlines = 0;
  std::uint64_t suspensions = 0;
  double run_time_s = 0.0;            ///< run clock at the end, s
  std::vector<DeviceVerdict> verdicts;  ///< completed runs only
};

/// RunnerConfig for a plan: mode, control period = interval_s (the runner is
/// stepped once per sample), outage threshold from chamber.outage_to_safe_s,
/// safe state as planned, clear-for time from recovery.clear_for_s.
thermal::RunnerConfig runner_config_for(const Plan& plan);

/// The plan's profile as the timeline of a resumed run: the segment in
/// progress (a hold shortened by what was done) and everything after it, all
/// cycles flattened into one, starting at `start_temp_c` (the devices' present
/// temperature, so no preconditioning is needed). `origin` receives, for each
/// new segment, the index of the segment of the full timeline it stands for.
[[nodiscard]] thermal::Result<thermal::Timeline> remaining_timeline(const Plan& plan, int segment_index, double segment_elapsed_s,
                                                                    double start_temp_c, std::vector<int>& origin);

class RunEngine {
 public:
  /// Everything passed must outlive the engine. No I/O until run().
  RunEngine(const Plan& plan, EngineInstruments instruments, thermal::Clock& clock, RunRecorder& recorder,
            EngineOptions options);
  RunEngine(const RunEngine&) = delete;             // drives the station's links
  RunEngine& operator=(const RunEngine&) = delete;

  /// Run to a terminal state (completed, aborted, interrupted) and return the
  /// summary. Never throws for instrument or store failures (they become events
  /// and, when fatal, an abort); throws std::logic_error when called twice.
  RunSummary run();

  // Operator API: async-signal-safe, callable from any thread.
  void request_pause() noexcept { pause_.store(true); }
  void request_resume() noexcept { resume_.store(true); }
  void request_abort() noexcept { abort_.store(true); }
  void request_interrupt() noexcept { interrupt_.store(true); }

  /// Current state (safe from any thread).
  RunState state() const noexcept { return state_.load(); }
  /// Transitions so far (only from the thread that called run(), or after it).
  const RunStateMachine& machine() const { return machine_; }

 private:
  struct Impl;
  const Plan& plan_;
  EngineInstruments io_;
  thermal::Clock& clock_;
  RunRecorder& recorder_;
  EngineOptions options_;
  RunStateMachine machine_;
  std::atomic<RunState> state_{RunState::idle};
  std::atomic<bool> pause_{false}, resume_{false}, abort_{false}, interrupt_{false};
  bool ran_ = false;
  static_assert(std::atomic<bool>::is_always_lock_free, "operator requests come from signal handlers");
};

}  // namespace ats::station
