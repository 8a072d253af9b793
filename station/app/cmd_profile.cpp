// cmd_profile.cpp — `ats profile show PLAN [--json]`.
//
// Reads and validates the plan (the same checks as `ats plan validate`),
// unrolls its thermal profile into the timeline the controller will follow
// (thermal/timeline.hpp), and prints one row per segment with nominal
// durations, then the total time and the ETA if the run started now.
// Soak durations are estimates: a soak ends on its stability criterion.
// Exit 0 on success, 1 when the plan or its profile is invalid.
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/station/plan/plan.hpp"
#include "ats/thermal/timeline.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>

namespace {

struct ProfileArgs {
  std::string plan_path;
  bool json = false;
};

/// Wall-clock UTC time `seconds_from_now` ahead, "YYYY-MM-DD HH:MM UTC".
std::string utc_after_s(double seconds_from_now) {
  const auto now = std::chrono::system_clock::now();
  const auto at = now + std::chrono::seconds(static_cast<long long>(seconds_from_now));
  const std::time_t t = std::chrono::system_clock::to_time_t(at);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &tm);
  return text;
}

nlohmann::json timeline_to_json(const ats::thermal::Timeline& timeline) {
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& s : timeline.segments) {
    segments.push_back({{"cycle", s.cycle},
                        {"index_in_cycle", s.index_in_cycle},
                        {"kind", ats::thermal::segment_kind_name(s.spec.kind)},
                        {"label", s.spec.label},
                        {"from_temp_c", s.from_temp_c},
                        {"to_temp_c", s.to_temp_c},
                        {"rate_c_per_min", s.spec.rate_c_per_min},
                        {"start_s", s.start_s},
                        {"end_s", s.end_s},
                        {"nominal_duration_s", s.nominal_duration_s},
                        {"duration_is_estimate", s.duration_is_estimate}});
  }
  return {{"start_temp_c", timeline.start_temp_c},
          {"repeat_count", timeline.repeat_count},
          {"total_s", timeline.total_s},
          {"soak_settle_allowance_s", timeline.soak_settle_allowance_s},
          {"soak_rate_window_s", timeline.soak_rate_window_s},
          {"segments", segments}};
}

int run_show(const ProfileArgs& args) {
  const auto loaded = ats::station::load_plan(args.plan_path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::cerr << ats::station::format_plan_error(e) << "\n";
    std::cerr << loaded.errors.size() << (loaded.errors.size() == 1 ? " error" : " errors")
              << "; no timeline\n";
    return ats::app::kExitBadInput;
  }
  const auto& plan = *loaded.plan;
  const auto timeline = ats::thermal::build_timeline(plan.profile, plan.limits);
  if (!timeline) {
    std::cerr << args.plan_path << ": profile: " << timeline.error().message << "\n";
    return ats::app::kExitBadInput;
  }
  const double total_s = timeline.value().total_s;
  if (args.json) {
    auto j = timeline_to_json(timeline.value());
    j["plan"] = args.plan_path;
    j["eta_utc_if_started_now"] = utc_after_s(total_s);
    std::cout << ats::app::json_text(j) << "\n";
    return ats::app::kExitOk;
  }
  std::cout << "Profile of " << args.plan_path << " (" << plan.devices.size() << " devices, "
            << (plan.control_mode == ats::thermal::ControlMode::cascade ? "cascade on device temperature"
                                                                         : "air-following")
            << ")\n";
  std::cout << ats::thermal::format_timeline(timeline.value());
  std::cout << "ETA if started now: " << utc_after_s(total_s) << " ("
            << ats::thermal::format_duration_s(total_s) << ")\n";
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("profile", 20, [](CLI::App& app) {
  auto* group = app.add_subcommand("profile", "Show the thermal profile a plan will run");
  group->require_subcommand(1);
  auto args = std::make_shared<ProfileArgs>();
  auto* show = group->add_subcommand("show", "Print the timeline: segments, durations, total time and ETA");
  show->add_option("PLAN", args->plan_path, "Test plan (TOML, see docs/plan.md)")->required();
  show->add_flag("--json", args->json, "Print the timeline as JSON");
  ats::app::set_run(show, [args] { return run_show(*args); });
});
