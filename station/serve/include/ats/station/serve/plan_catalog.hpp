// plan_catalog.hpp — the plans an operator may start (`ats serve --plans DIR`) and
// what the start page shows about one: slots, timeline, plan-check verdict.
//
// The catalog is every regular file DIR/*.toml (not sub-folders: DIR/broken/ and the
// like stay out), sorted by name. A plan is named by its file name; a name with a
// '/', a leading '.', or without ".toml" is refused, so a request can never read a
// file outside DIR.
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/thermal/error.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace ats::station::serve {

struct PlanEntry {
  std::string name;             ///< file name, e.g. "demo.toml"
  std::filesystem::path path;   ///< DIR / name
  std::string title;            ///< the first comment line of the file, without "# "
  bool ok = false;              ///< validates as a plan
  std::size_t error_count = 0;
};

/// Every plan of `dir` (see the file comment). Fails (fatal) when `dir` is not a
/// readable folder, naming it.
[[nodiscard]] thermal::Result<std::vector<PlanEntry>> list_plans(const std::filesystem::path& dir);

/// DIR / name for a valid plan name that exists; fails (fatal) "no plan NAME in DIR"
/// or "NAME: not a plan file name".
[[nodiscard]] thermal::Result<std::filesystem::path> plan_path_in(const std::filesystem::path& dir, std::string_view name);

/// What a run of this plan holds while it goes: one chamber, one scanner and the
/// positioner. Two runs that share any of them cannot run at once.
struct StationResources {
  std::string chamber;     ///< "tcp://HOST:PORT unit N" or "rtu:DEVICE unit N"
  std::string scanner;     ///< scanner serial device
  std::string positioner;  ///< positioner serial device, "" without one
};
StationResources resources_of(const Plan& plan);
/// The first resource `a` and `b` share, as "chamber tcp://…", "scanner /dev/…"; "" when none.
std::string shared_resource(const StationResources& a, const StationResources& b);

/// Predicted plan-check verdicts, computed once per plan text (the covariance analysis
/// simulates the whole profile: ~0.1–1 s) and kept. Thread-safe.
class PlanCheckCache {
 public:
  /// {"good_enough", "verdict", "residual_max_ug", "residual_rms_ug", "residual_limit_ug",
  ///  "duration_s"} or {"error": "…"} when the check cannot run.
  nlohmann::json verdict(const Plan& plan);

 private:
  std::mutex mutex_;
  std::map<std::size_t, nlohmann::json> by_text_hash_;
};

/// The start page's view of a plan file: {"name", "title", "ok", "errors": [...]
/// (file, line, column, key, message)}, and when it validates also "station",
/// "operator", "resources", "slots" [{slot, serial, model, lot, output_channel,
/// temp_channel, load_ohm, positions_deg}], "timeline" {start_temp_c, total_s,
/// segments [{cycle, kind, label, from_c, to_c, start_s, end_s, estimate}]} and
/// "check" (PlanCheckCache::verdict).
nlohmann::json plan_details_json(const PlanEntry& entry, PlanCheckCache& checks);

/// The timeline part of plan_details_json for a validated plan.
nlohmann::json timeline_json(const Plan& plan);

}  // namespace ats::station::serve
