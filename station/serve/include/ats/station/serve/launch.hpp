// launch.hpp — starting a station process that outlives `ats serve`, and the record
// that lets a later `ats serve` find it again.
//
// A run is `ats run PLAN --db DB --json`, started by spawn_detached():
//   * in its own session (setsid): a Ctrl-C or hang-up on the terminal of `ats serve`
//     never reaches the run (SIGINT would abort it, SIGHUP interrupt it);
//   * stdin from /dev/null, stdout and stderr appended to files (mode 0600): the run
//     never writes into a pipe that breaks when the UI stops;
//   * no file descriptor of the server leaks into it (everything above 2 is closed).
// Pause, resume and abort are the run's signals (docs/run-engine.md): SIGUSR1,
// SIGUSR2, SIGINT.
//
// Each launch is recorded as <state dir>/launches/<id>.json (written atomically):
// which process, which files, which resources, and the run GUID once the run has
// reported it. A restarted `ats serve` reads them to re-attach (supervisor.hpp).
#pragma once

#include "ats/db/records.hpp"
#include "ats/station/serve/plan_catalog.hpp"
#include "ats/thermal/error.hpp"

#include <nlohmann/json.hpp>
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ats::station::serve {

struct LaunchRecord {
  std::string id;                     ///< "<UTC yyyymmddThhmmssZ>-<4 hex>", unique per state dir
  pid_t pid = 0;
  std::string host;                   ///< gethostname() of the machine that started it
  std::string plan_name;              ///< template file name in --plans
  std::filesystem::path plan_file;    ///< the plan as started (form applied)
  std::filesystem::path log_file;     ///< the run's stdout: JSON lines
  std::filesystem::path err_file;     ///< the run's stderr
  StationResources resources;
  std::string operator_name;
  std::string started_at_utc;
  std::string guid;                   ///< "" until the run reported it
  db::RowId run_id = 0;               ///< 0 until known
  bool ended = false;                 ///< the process is gone and the supervisor saw it end
};

nlohmann::json launch_to_json(const LaunchRecord& r);
/// Fails (fatal) naming the first missing or mistyped field.
[[nodiscard]] thermal::Result<LaunchRecord> launch_from_json(const nlohmann::json& j);

/// Write <dir>/<id>.json (temporary file + rename, mode 0600).
[[nodiscard]] thermal::Status save_launch(const std::filesystem::path& dir, const LaunchRecord& r);
/// Every readable record in `dir`, by id; one line per unreadable file in `problems`.
std::vector<LaunchRecord> load_launches(const std::filesystem::path& dir, std::vector<std::string>& problems);

/// A new launch id (UTC time and 16 random bits).
std::string new_launch_id();
/// gethostname(), "" when unknown.
std::string this_host();

struct SpawnSpec {
  std::filesystem::path program;     ///< the `ats` executable
  std::vector<std::string> args;     ///< argv[1..], e.g. {"run", PLAN, "--db", DB, "--json"}
  std::filesystem::path stdout_file, stderr_file;
};

/// Start the process as described in the file comment; returns its pid. Fails (fatal)
/// when the output files cannot be opened or fork fails; an exec failure shows as the
/// child's exit code 127 with the reason in stderr_file.
[[nodiscard]] thermal::Result<pid_t> spawn_detached(const SpawnSpec& spec);

/// True when process `pid` exists and is an `ats run` (argv[1] == "run" in
/// /proc/PID/cmdline): a pid reused by another program after the run ended is not.
bool is_station_process(pid_t pid);

/// The last non-empty line of a file (the reason a station process gave on stderr).
std::string last_line_of(const std::filesystem::path& file);

}  // namespace ats::station::serve
