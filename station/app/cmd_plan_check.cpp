// cmd_plan_check.cpp — `ats plan check PLAN [--model FILE] [--chamber FILE] [--noise-ug N]
// [--temp-noise-c N] [--bias-order N] [--sf-order N] [--compare PLAN2] [--json]`.
//
// Covariance analysis of a plan before the chamber moves (docs/plan-check.md): predicted σ
// of every fit coefficient, undetermined terms with reasons, correlated pairs, predicted
// compensation residual and the verdict against the plan's [check] residual_limit_ug.
// Exit: 0 good enough (or no limit and everything determined), 1 not good enough for the
// spec / invalid plan, 2 usage, 3 a model file or the simulation failed. With --compare
// the exit code follows PLAN (the first).
#include "cmd_plan_group.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/station/plan/plan.hpp"
#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/jobs/plan_check_format.hpp"

#include <iostream>
#include <memory>
#include <optional>

namespace {

struct CheckArgs {
  std::string plan_path, compare_path, model_file, chamber_file;
  std::optional<double> noise_ug, temp_noise_c;
  std::optional<int> bias_order, sf_order;
  bool json = false;
};

// Load and check one plan; prints errors and returns the exit code on failure.
std::optional<ats::station::PlanCheckReport> check_one(const std::string& path, const CheckArgs& a, int& code) {
  const auto loaded = ats::station::load_plan(path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::cerr << ats::station::format_plan_error(e) << "\n";
    std::cerr << loaded.errors.size() << (loaded.errors.size() == 1 ? " error" : " errors")
              << " in the plan; nothing was checked\n";
    code = ats::app::kExitBadInput;
    return std::nullopt;
  }
  ats::station::PlanCheckOptions o;
  o.device_model_file = a.model_file;
  o.chamber_file = a.chamber_file;
  o.noise_ug = a.noise_ug;
  o.temp_noise_c = a.temp_noise_c;
  o.bias_order = a.bias_order;
  o.sf_order = a.sf_order;
  auto r = ats::station::check_plan_covariance(*loaded.plan, o);
  if (!r) {
    std::cerr << "ats plan check: " << r.error().message << "\n";
    code = ats::app::kExitRuntime;
    return std::nullopt;
  }
  return r.value();
}

int run_check(const CheckArgs& a) {
  int code = ats::app::kExitOk;
  const auto first = check_one(a.plan_path, a, code);
  if (!first) return code;
  std::optional<ats::station::PlanCheckReport> second;
  if (!a.compare_path.empty()) {
    second = check_one(a.compare_path, a, code);
    if (!second) return code;
  }
  if (a.json) {
    nlohmann::json out = ats::station::plan_check_to_json(*first);
    if (second) out = {{"plan", out}, {"compare", ats::station::plan_check_to_json(*second)}};
    std::cout << ats::app::json_text(out) << "\n";
  } else if (second) {
    std::cout << ats::station::format_plan_comparison(*first, *second);
  } else {
    std::cout << ats::station::format_plan_check(*first);
  }
  return first->good_enough ? ats::app::kExitOk : ats::app::kExitBadInput;
}

}  // namespace

ATS_REGISTER_COMMAND("plan-check", 11, [](CLI::App& app) {
  CLI::App* group = ats::app::plan_group(app);
  auto a = std::make_shared<CheckArgs>();
  CLI::App* sub = group->add_subcommand(
      "check", "Predict each fit coefficient's σ, undetermined terms and the compensation residual of a plan "
               "before it runs (covariance analysis, docs/plan-check.md)");
  sub->add_option("PLAN", a->plan_path, "Test-plan TOML file")->required();
  sub->add_option("--model", a->model_file,
                  "Device-model file: nominal coefficients and noise (default <source>/fixtures/rig/devices.toml)");
  sub->add_option("--chamber", a->chamber_file,
                  "Chamber-model file for the timeline (default <source>/fixtures/rig/chamber.toml)");
  sub->add_option("--noise-ug", a->noise_ug, "Output noise per reading, µg rms (overrides plan [check] and --model)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--temp-noise-c", a->temp_noise_c,
                  "Temperature-sensor noise per reading, °C rms (overrides plan [check] and --model)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--bias-order", a->bias_order, "Bias polynomial order to analyse (default plan [fit] max_bias_order)")
      ->check(CLI::Range(0, 5));
  sub->add_option("--sf-order", a->sf_order, "Scale-factor order to analyse (default plan [fit] max_sf_order)")
      ->check(CLI::Range(0, 5));
  sub->add_option("--compare", a->compare_path, "Second plan, printed side by side with PLAN");
  sub->add_flag("--json", a->json, "Print the report as JSON (docs/plan-check.md)");
  ats::app::set_run(sub, [a] { return run_check(*a); });
});
