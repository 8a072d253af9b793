// progress.hpp — what the operator (or another program) sees while a run goes.
//
// One snapshot of the run, formatted two ways:
//   * a one-line status for a terminal, rewritten in place with '\r' when
//     stdout is a tty (plain lines, throttled, otherwise);
//   * one JSON object per line (`ats run --json`), for other programs:
//       {"type":"progress","run_id":12,"guid":"…","state":"running","segment":3,
//        "segment_count":7,"segment_label":"ramp to 70","cycle":1,"cycle_count":2,
//        "air_temp_c":45.2,"dut_temp_c":43.1,"rate_c_per_min":1.0,"samples":1234,
//        "missed_deadlines":0,"time_s":4321.0,"eta_s":8000.0}
//     run_id is the integer runs.id and guid the run's GUID, as in every ATS JSON.
//     Unknown temperatures are JSON null. Keys are stable.
// Pure formatting: no I/O except through the std::ostream handed in.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

namespace ats::station {

struct ProgressSnapshot {
  std::int64_t run_id = 0;               ///< runs.id
  std::string run_guid;                  ///< run GUID
  std::string state;                     ///< RunState name
  int segment = 0;                       ///< 1-based segment within the cycle, 0 = before the profile
  int segment_count = 0;                 ///< segments per cycle
  std::string segment_label;             ///< e.g. "ramp to +70 °C"
  int cycle = 0;                         ///< 1-based cycle, 0 = before the profile
  int cycle_count = 0;
  std::optional<double> air_temp_c;      ///< chamber air, °C (nullopt: no reading)
  std::optional<double> dut_temp_c;      ///< device / fixture temperature, °C
  std::optional<double> rate_c_per_min;  ///< device temperature rate, °C/min
  std::uint64_t samples = 0;             ///< samples taken in this run so far
  std::uint64_t missed_deadlines = 0;
  double time_s = 0.0;                   ///< run clock time since t0, s
  std::optional<double> eta_s;           ///< run-clock time to the end of the profile, s
};

/// "1h02m03s", "4m05s", "12s"; negative values print as "0s".
std::string format_duration(double seconds);

/// One human line, no newline, no '\r', e.g.
/// "running | seg 3/7 ramp to +70.0 °C | cycle 1/2 | air +45.2 °C DUT +43.1 °C +1.00 °C/min | samples 1234 missed 0 | ETA 2h13m00s"
std::string format_status_line(const ProgressSnapshot& p);

/// One JSON object on one line (no newline), keys as in the file comment.
std::string format_progress_json(const ProgressSnapshot& p);

enum class ProgressMode {
  tty_line,     ///< one line rewritten with '\r'
  plain_lines,  ///< one line per update, throttled
  json_lines,   ///< one JSON object per update, throttled
  quiet,        ///< nothing
};

/// json → json_lines; else a tty → tty_line; else plain_lines.
ProgressMode choose_progress_mode(bool json, bool stdout_is_tty);

/// Writes snapshots to an ostream in one mode, at most once per min_period_s
/// of wall time (unless forced). Messages (events for the operator) are put
/// on their own line without garbling the tty status line.
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream& out, ProgressMode mode, double min_period_s);

  /// Print `p` if at least min_period_s passed since the last print (wall_s is
  /// any monotonic wall time, s) or `force`.
  void update(const ProgressSnapshot& p, double wall_s, bool force = false);
  /// A line for the operator ("suspended: chamber link lost"). In json mode it is
  /// {"type":"message","text":"…"}.
  void message(const std::string& text);
  /// End the tty line with a newline (call once at the end).
  void finish();

 private:
  void clear_tty_line();
  std::ostream& out_;
  ProgressMode mode_;
  double min_period_s_;
  std::optional<double> last_wall_s_;
  std::size_t last_len_ = 0;
  bool line_open_ = false;
};

}  // namespace ats::station
