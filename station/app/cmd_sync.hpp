// cmd_sync.hpp — the body of `ats sync`, also run by `ats run --sync` after a run.
#pragma once

#include <string>

namespace ats::app {

struct SyncArgs {
  std::string to;              ///< --to URL ("" = the station config's [central] url)
  std::string db;              ///< --db FILE ("" = $ATS_DB, else out/ats.db)
  std::string station_config;  ///< --station-config FILE
  bool json = false;
  bool include_interrupted = false;
  bool insert_baseline = false;  ///< samples by multi-row INSERT instead of COPY (the baseline)
};

/// Runs the sync and prints what it did (text, or JSON lines "sync_run", "sync_refusal",
/// "sync_summary"). Returns the exit code: 0 synced (unfinished runs wait, that is not
/// an error); 1 something was refused, or bad input (no URL, a password in it, no store);
/// 3 the server or the store failed — what was committed stays, run it again.
int run_sync(const SyncArgs& args);

}  // namespace ats::app
