// sync.hpp — push a station's finished runs (and what was made from them) to the
// central store: `ats sync --to postgresql://…`, `ats run --sync`.
//
// What is carried: the tables of sync_spec.hpp. What is synced when:
//   1. stations, lots, devices the store names (shared rows: inserted when missing,
//      never updated);
//   2. every FINISHED run (completed or aborted; interrupted too with
//      include_interrupted, since an interrupted run may still be resumed) that the
//      central store does not have: the run row with its devices, samples (COPY),
//      chamber log and events, in one transaction — several small runs may share one
//      transaction, a run never spans two — so a sync cut at any moment (killed,
//      server stopped, network gone) leaves each run either wholly there or absent;
//   3. fits whose runs are all central (fit + fit_runs, one transaction each);
//   4. each central run's parameters (run_parameters), a run's set in one transaction;
//   5. exported coefficient sets whose fit is central;
//   6. every firmware load (firmware_loads, by its guid; one transaction).
// A run carries its instruments (run_instruments) with its events in step 2.
// Idempotent: a run is recognised by its GUID, a fit by (device, created_at, model), an
// export by (fit, device, format, exported_at); a second sync writes nothing.
// Refusals (never an overwrite): a run whose GUID is central with other content (any
// carried column, or its sample / chamber-log / event / device counts), a device whose
// serial is central with another model or lot, a fit or export whose key is central with
// other content, a run of another station when the login is a station's. Each refusal
// names the item, the field, the station's and the central value; the rest still syncs.
// One exception, by design: when the station has refitted a device (its parameters of a
// run now come from another fit), the central run's parameters of that device follow
// the station (the earlier fit itself stays in `fits`).
//
// Errors that stop the whole sync (what is committed stays): connection lost
// (ErrorCode::connection — run it again), auth (this login may not write), schema (the
// central store is not at kCentralSchemaVersion), local_store.
#pragma once

#include "ats/db/central/connection.hpp"
#include "ats/db/central/error.hpp"
#include "ats/db/database.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ats::db::central {

/// How samples reach the server: COPY (the product) or the baseline it is measured
/// against in the same run — plain multi-row INSERT statements.
enum class SampleLoader { copy, insert };

/// A run made central (or found there) — what `ats sync --json` prints per run.
struct RunSynced {
  std::string guid;
  std::string station;
  std::int64_t central_id = 0;
  std::int64_t samples = 0;  ///< sample rows written (0 when it was already central)
  bool already = false;      ///< it was central before this sync
};

struct SyncOptions {
  SampleLoader loader = SampleLoader::copy;
  bool include_interrupted = false;
  /// Rows of the multi-row INSERT baseline per statement (16 columns each: 500 rows are
  /// 8000 parameters, well under the protocol's 65535).
  int insert_rows_per_statement = 500;
  /// Small runs share a transaction until it holds this many rows (a run never spans two):
  /// a commit per ~10 000 rows costs nothing measurable, and a cut sync redoes at most that.
  std::int64_t rows_per_transaction = 10000;
  /// Called after each commit, for every run it made central (progress, --json lines).
  std::function<void(const RunSynced&)> on_run;
};

/// One refused item.
struct Refusal {
  std::string what;    ///< "run", "device", "fit", "export", "parameters"
  std::string key;     ///< GUID, serial, "fit 12 of QA-1", …
  std::string reason;  ///< one line: field, station value, central value
};

struct SyncReport {
  std::string local;        ///< the station store's file
  std::string central;      ///< the server (user@host:port/db)
  std::string login_station;  ///< the station this login writes for ("" = not a station login)
  int runs_new = 0, runs_present = 0, runs_unfinished = 0, runs_refused = 0;
  int fits_new = 0, fits_present = 0, fits_waiting = 0;
  int parameter_runs_new = 0, parameter_runs_replaced = 0;
  int exports_new = 0, exports_present = 0;
  int loads_new = 0, loads_present = 0;  ///< firmware_loads
  int devices_new = 0;
  std::int64_t rows = 0;          ///< every row written
  std::int64_t sample_rows = 0;   ///< of which samples
  double sample_seconds = 0.0;    ///< wall time spent sending samples (COPY or INSERT)
  double seconds = 0.0;           ///< whole sync
  std::vector<Refusal> refusals;
};

/// Sync `local` (a station store, opened by the caller; read inside one read
/// transaction, so a run being written meanwhile is seen as it was at the start) into
/// `central` (migrated to kCentralSchemaVersion). See the file comment. On an error
/// that stops the sync, the partial report is lost but everything committed stays and
/// a rerun continues from there.
[[nodiscard]] Result<SyncReport> sync_store(db::Database& local, Connection& central, const SyncOptions& options = {});

}  // namespace ats::db::central
