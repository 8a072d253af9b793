// run_db.hpp — the engine's RunRecorder on the ATS store, and what a resumed
// run reads back from it.
//
// Sample rows: one db::Sample per device reading. Within sample k the
// readings are numbered j = 0 … R−1 (positions in plan order, devices in plan
// order; R = Σ over devices of their positions), and
//     seq = k · R + j
// so seq is strictly increasing in the order readings were taken, a crash
// loses a suffix, and seq / R gives k back on resume. A reading without a
// value (failed scan) writes no row: its seq stays unused. raw_value is the
// voltage across the load resistor (raw_unit "V"); dut_temp_c is the device's
// internal sensor (NULL without one); cycle and segment are 0-based; time_s is
// the run time t_k = k · interval_s. Every sample also writes a chamber_log row.
//
// Events and status go through the caller's Database (this thread), samples
// through the SampleWriter (its own thread, commits at least every second).
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/leases.hpp"
#include "ats/db/records.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/run/engine.hpp"
#include "ats/station/run/run_recorder.hpp"
#include "ats/station/run/time_axis.hpp"

#include <optional>
#include <vector>

namespace ats::station {

/// R: readings per sample (Σ over devices of their positions).
std::size_t readings_per_sample(const Plan& plan);

class DbRunRecorder final : public RunRecorder {
 public:
  /// `device_ids[i]` is the devices.id of plan.devices[i]. All references must outlive this.
  DbRunRecorder(const Plan& plan, db::Database& db, db::SampleWriter& writer, db::RowId run_id,
                std::vector<db::RowId> device_ids);
  DbRunRecorder(const DbRunRecorder&) = delete;             // shares a writer thread
  DbRunRecorder& operator=(const DbRunRecorder&) = delete;

  void record_sample(const RunSample& sample) override;
  void record_event(double time_s, db::EventKind kind, std::string_view message,
                    std::string_view detail_json = {}) override;
  [[nodiscard]] thermal::Status record_status(RunState state, std::string_view reason) override;
  [[nodiscard]] thermal::Status flush() override;

  /// First store error seen on this thread (events, status), if any.
  const std::optional<std::string>& first_error() const { return first_error_; }

 private:
  const Plan& plan_;
  db::Database& db_;
  db::SampleWriter& writer_;
  db::RowId run_id_;
  std::vector<db::RowId> device_ids_;
  std::size_t per_sample_;
  std::optional<db::RunStatus> last_status_;
  std::optional<std::string> first_error_;
  std::vector<db::Sample> batch_;
};

/// Register the plan's devices (upsert by serial, add to the run with channel
/// and load). Returns their ids in plan order.
[[nodiscard]] db::Result<std::vector<db::RowId>> register_run_devices(db::Database& db, db::RowId run_id, const Plan& plan);

/// Where the stored data of `run_id` ends, for RunEngine's ResumePoint:
/// next_sample = 1 + the last grid index stored, in samples (last seq / R) or
/// in chamber_log (time_s / interval_s: a sample whose scan failed stored no
/// readings but its chamber_log row); the segment in progress is the last
/// sample row's (cycle, segment); its elapsed time is that row's time_s minus
/// the first row of that segment; samples_before = samples taken (chamber_log
/// rows); gap_samples = what the sessions' interruptions left out; paused =
/// the operator_pause of the last state event; prior readings per device for
/// the verdict. A run without samples resumes at sample 0, segment 0. Fails
/// when the store does.
[[nodiscard]] db::Result<ResumePoint> load_resume_point(db::Database& db, db::RowId run_id, const Plan& plan,
                                                        const std::vector<db::RowId>& device_ids);

/// The chamber endpoint the run's last session stored ("" when none did, e.g.
/// a run started before sessions existed). `ats run --resume` reuses it.
[[nodiscard]] db::Result<std::string> stored_chamber_endpoint(db::Database& db, db::RowId run_id);

/// What a resumed session continues with: the ResumePoint with next_sample
/// and gap_samples set from the time axis (time_axis.hpp: the clock and epoch
/// of the session before `this_session`, what is stored, this session's clock now).
struct ResumePlan {
  ResumePoint point;
  TimeAxisContinuation axis;
  std::optional<db::RunSession> last_session;  ///< the session before this one; none for runs without sessions
};
[[nodiscard]] db::Result<ResumePlan> plan_resume(db::Database& db, db::RowId run_id, const Plan& plan,
                                                 const std::vector<db::RowId>& device_ids, int this_session,
                                                 const std::string& clock, double clock_now_s, double unix_now_s);

}  // namespace ats::station
