// cmd_plan.cpp — `ats plan validate PLAN [--json] [--register-map-dir DIR]`.
//
// Reads and checks the plan before anything moves. On success prints a
// one-line summary (or, with --json, {"ok": true, "plan": <normalised plan>})
// and exits 0. On failure prints one line per error on stderr,
//   fixtures/plans/broken/x.toml:12:3: devices[1].load_ohm: expected a number of ohms > 0, got -5
// then "N errors; nothing was run" (with --json: {"ok": false, "errors": [...]}
// on stdout) and exits 1.
#include "cmd_plan_group.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_json.hpp"
#include "ats/thermal/profile_runner.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

namespace {

struct ValidateArgs {
  std::string plan_path;
  std::string register_map_dir;
  bool json = false;
};

std::string summary(const ats::station::Plan& plan) {
  const std::size_t positions = plan.positioner ? plan.positioner->positions_deg.size() : 1;
  char timing[160];
  std::snprintf(timing, sizeof timing, "one sample takes %.3g s of the %.3g s interval", ats::station::scan_duration_s(plan),
                plan.interval_s);
  std::string line = plan.path.string() + ": ok — station " + plan.station_id + ", " +
                     std::to_string(plan.devices.size()) + " devices, " + std::to_string(plan.scanner.channels.size()) +
                     " channels, " + std::to_string(positions) + (positions == 1 ? " position, " : " positions, ") +
                     std::to_string(plan.profile.repeat_count) + " × " + std::to_string(plan.profile.segments.size()) +
                     " segments; " + timing;
  const bool soaks = std::any_of(plan.profile.segments.begin(), plan.profile.segments.end(),
                                 [](const auto& s) { return s.kind == ats::thermal::SegmentKind::soak; });
  if (soaks) {  // the soak criterion's rate window is not a plan key: say it
    char note[240];
    const double window_s = ats::thermal::RunnerConfig{}.soak_rate_window_s;
    std::snprintf(note, sizeof note,
                  "\nsoaks: the rate is the slope of the device temperature over the last %.0f s (rate window), so a soak "
                  "takes at least %.0f s + stable_for_s",
                  window_s, window_s);
    line += note;
  }
  return line;
}

int run_validate(const ValidateArgs& args) {
  ats::station::PlanLoadOptions options;
  if (!args.register_map_dir.empty()) options.register_map_dir = args.register_map_dir;
  const auto result = ats::station::load_plan(args.plan_path, options);
  if (result.ok()) {
    if (args.json) {
      std::cout << ats::app::json_text(nlohmann::json{{"ok", true}, {"plan", ats::station::plan_to_json(*result.plan)}}) << "\n";
    } else {
      std::cout << summary(*result.plan) << "\n";
    }
    return ats::app::kExitOk;
  }
  if (args.json) {
    std::cout << ats::app::json_text(nlohmann::json{{"ok", false}, {"errors", ats::station::plan_errors_to_json(result.errors)}})
              << "\n";
  } else {
    for (const auto& e : result.errors) std::cerr << ats::station::format_plan_error(e) << "\n";
    const std::size_t n = result.errors.size();
    std::cerr << n << (n == 1 ? " error" : " errors") << "; nothing was run\n";
  }
  return ats::app::kExitBadInput;
}

}  // namespace

ATS_REGISTER_COMMAND("plan", 10, [](CLI::App& app) {
  CLI::App* group = ats::app::plan_group(app);
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* sub = group->add_subcommand(
      "validate", "Check a plan file (types, units, ranges, unknown keys, limits, feasibility); nothing moves");
  sub->add_option("PLAN", args->plan_path, "Test-plan TOML file")->required();
  sub->add_flag("--json", args->json, "Print errors, or the normalised plan on success, as JSON on stdout");
  sub->add_option("--register-map-dir", args->register_map_dir,
                  "Where bare register-map names are looked up (default: ATS_REGISTER_MAP_DIR or "
                  "<source>/thermal/register-maps)");
  ats::app::set_run(sub, [args] { return run_validate(*args); });
});
