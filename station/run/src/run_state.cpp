#include "ats/station/run/run_state.hpp"

#include "ats/input/enum_names.hpp"

#include <stdexcept>

namespace ats::station {

namespace {
constexpr input::EnumNames<RunState, 11> kNames{{
    {RunState::idle, "idle"},
    {RunState::preparing, "preparing"},
    {RunState::connecting, "connecting"},
    {RunState::preconditioning, "preconditioning"},
    {RunState::running, "running"},
    {RunState::paused, "paused"},
    {RunState::suspended, "suspended"},
    {RunState::finishing, "finishing"},
    {RunState::completed, "completed"},
    {RunState::aborted, "aborted"},
    {RunState::interrupted, "interrupted"},
}};
}  // namespace

std::string_view to_string(RunState state) { return input::name_of(kNames, state, "unknown"); }

std::optional<RunState> run_state_from_string(std::string_view name) { return input::value_named(kNames, name); }

bool is_terminal(RunState s) {
  return s == RunState::completed || s == RunState::aborted || s == RunState::interrupted;
}

bool is_active(RunState s) { return s == RunState::preconditioning || s == RunState::running; }

bool allowed_transition(RunState from, RunState to) {
  using S = RunState;
  if (from == to || is_terminal(from)) return false;
  // Abort is possible from every non-terminal state; so is an interruption once
  // a run record exists (preparing onwards).
  if (to == S::aborted) return true;
  if (to == S::interrupted) return from != S::idle;
  switch (from) {
    case S::idle: return to == S::preparing;
    case S::preparing: return to == S::connecting;
    // connecting -> running: a resumed run whose data ended inside the profile.
    case S::connecting: return to == S::preconditioning || to == S::running;
    case S::preconditioning:
      return to == S::running || to == S::paused || to == S::suspended;
    case S::running:
      return to == S::paused || to == S::suspended || to == S::finishing;
    case S::paused:
      return to == S::preconditioning || to == S::running || to == S::suspended;
    case S::suspended:
      return to == S::preconditioning || to == S::running || to == S::paused;
    case S::finishing: return to == S::completed;
    default: return false;
  }
}

void RunStateMachine::transition(RunState to, std::string reason, double time_s) {
  if (!allowed_transition(state_, to))
    throw std::logic_error("RunStateMachine: transition " + std::string(to_string(state_)) + " -> " +
                           std::string(to_string(to)) + " is not allowed");
  const bool leaving_hold = state_ == RunState::paused || state_ == RunState::suspended;
  if (leaving_hold && is_active(to) && return_state_ != to)
    throw std::logic_error("RunStateMachine: " + std::string(to_string(state_)) +
                           " may only return to " +
                           std::string(return_state_ ? to_string(*return_state_) : "nothing"));
  if (is_active(to)) return_state_ = to;
  Transition t{state_, to, std::move(reason), time_s};
  state_ = to;
  history_.push_back(t);
  if (listener_) listener_(history_.back());
}

void RunStateMachine::resume(std::string reason, double time_s) {
  if (state_ != RunState::paused && state_ != RunState::suspended)
    throw std::logic_error("RunStateMachine::resume in state " + std::string(to_string(state_)));
  if (!return_state_) throw std::logic_error("RunStateMachine::resume: no active state to return to");
  transition(*return_state_, std::move(reason), time_s);
}

}  // namespace ats::station
