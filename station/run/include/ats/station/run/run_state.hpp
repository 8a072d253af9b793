// run_state.hpp — the run engine's lifecycle: states, allowed transitions, reasons.
//
// The engine owns this state machine (STYLE.md, ros2_control): drivers never
// change it, they report; the engine decides and records every transition as
// an event. What each state means physically:
//
//   idle            nothing touched: no link open, no run record.
//   preparing       plan validated and sampling feasibility checked; the run
//                   record exists (status running); no link is open yet.
//   connecting      links to chamber, scanner and positioner are being opened
//                   and identified; chamber connected but no setpoint applied.
//   preconditioning chamber running, setpoint = the profile's start
//                   temperature; waiting for the devices to reach it. Samples
//                   are taken (equal intervals start here), profile clock at 0.
//   running         profile segments in progress: setpoints follow the
//                   timeline (cascade or air-following), samples taken.
//   paused          operator pause: the profile clock is frozen, the chamber
//                   holds the setpoint it had when paused, sampling continues.
//   suspended       a condition holds (chamber link lost, temperature out of
//                   band): the profile clock is frozen, the chamber is sent to
//                   its safe state when the link allows, sampling continues
//                   with whatever instruments answer. Leaves by itself when the
//                   condition clears (back to where it came from) or, when the
//                   plan says not to resume / the safe hold expires, to aborted.
//   finishing       profile complete: chamber to its end (safe) temperature,
//                   last samples flushed, verdict computed.
//   completed       terminal: run record completed, chamber left at safe state.
//   aborted         terminal: operator abort or fatal fault; chamber sent to its
//                   safe state (stopped if configured), run record aborted.
//   interrupted     terminal: the process was asked to stop without ending the
//                   run (SIGTERM / SIGHUP); chamber left holding its last
//                   setpoint, run record interrupted, resumable with --resume.
//
// Transitions not in allowed_transition() are programmer errors (the engine
// asks can_transition() first for asynchronous operator requests).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station {

enum class RunState {
  idle,
  preparing,
  connecting,
  preconditioning,
  running,
  paused,
  suspended,
  finishing,
  completed,
  aborted,
  interrupted,
};

/// Lower-case name ("preconditioning"); stable: used in events and JSON.
std::string_view to_string(RunState state);
/// Inverse of to_string; nullopt for an unknown name.
std::optional<RunState> run_state_from_string(std::string_view name);

/// completed, aborted or interrupted.
bool is_terminal(RunState state);
/// preconditioning or running: the profile clock advances.
bool is_active(RunState state);

/// The transition table (see the file comment). from == to is never allowed.
bool allowed_transition(RunState from, RunState to);

/// One recorded transition.
struct Transition {
  RunState from = RunState::idle;
  RunState to = RunState::idle;
  std::string reason;  ///< one line, e.g. "operator pause (SIGUSR1)", "chamber link lost: timeout"
  double time_s = 0.0; ///< clock time of the transition, s
};

class RunStateMachine {
 public:
  using Listener = std::function<void(const Transition&)>;

  RunStateMachine() = default;

  RunState state() const { return state_; }
  /// The active state (preconditioning or running) that paused / suspended
  /// return to; nullopt before the first active state.
  std::optional<RunState> return_state() const { return return_state_; }

  bool can_transition(RunState to) const { return allowed_transition(state_, to); }

  /// Move to `to`, recording `reason` at `time_s` and calling the listener.
  /// Throws std::logic_error when the transition is not allowed (programmer error).
  void transition(RunState to, std::string reason, double time_s);

  /// Leave paused / suspended for the state recorded in return_state().
  /// Throws std::logic_error when not paused/suspended or nothing to return to.
  void resume(std::string reason, double time_s);

  /// Called after every transition (e.g. to write an event).
  void set_listener(Listener listener) { listener_ = std::move(listener); }

  const std::vector<Transition>& history() const { return history_; }

 private:
  RunState state_ = RunState::idle;
  std::optional<RunState> return_state_;
  std::vector<Transition> history_;
  Listener listener_;
};

}  // namespace ats::station
