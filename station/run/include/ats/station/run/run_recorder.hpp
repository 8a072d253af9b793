// run_recorder.hpp — where the engine puts what it takes: samples, events,
// run status. The engine never talks SQL; DbRunRecorder (run_db.hpp) writes
// through ats::db (SampleWriter: non-blocking, commits at least every second),
// tests use an in-memory recorder.
#pragma once

#include "ats/db/records.hpp"
#include "ats/station/run/run_sample.hpp"
#include "ats/station/run/run_state.hpp"
#include "ats/thermal/error.hpp"

#include <string>
#include <string_view>

namespace ats::station {

/// db status a RunState is stored as: completed → completed, aborted →
/// aborted, interrupted → interrupted, every other state → running (the run
/// is in progress; a crash leaves it running until mark_interrupted_runs).
db::RunStatus run_status_for(RunState state);

class RunRecorder {
 public:
  virtual ~RunRecorder() = default;
  /// Hand over one sample as soon as it is taken. Must not block on disk.
  virtual void record_sample(const RunSample& sample) = 0;
  /// One event at run time `time_s`; `detail_json` empty or a JSON object.
  virtual void record_event(double time_s, db::EventKind kind, std::string_view message,
                            std::string_view detail_json = {}) = 0;
  /// Store the run's status (run_status_for(state)). Fails when the store does.
  [[nodiscard]] virtual thermal::Status record_status(RunState state, std::string_view reason) = 0;
  /// Make everything handed over so far durable (blocks). Fails when the store does.
  [[nodiscard]] virtual thermal::Status flush() = 0;
};

}  // namespace ats::station
