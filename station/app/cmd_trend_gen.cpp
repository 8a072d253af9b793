// cmd_trend_gen.cpp — `ats trend-gen`: a synthetic store of many runs for the trend
// queries, the SPC checks and demos (model in db/include/ats/db/trend_gen.hpp).
//
//   ats trend-gen --db FILE [--devices N] [--runs N] [--lots N] [--stations N]
//                 [--seed S] [--step-fraction F] [--step-sigmas K] [--step-run-min A]
//                 [--step-run-max B] [--station-bias-step-ug U] [--json]
//
// Writes into a new or empty store (refuses one that has runs). Prints the number
// of runs and the injected bias steps (serial, run index, size). Exit codes: 0 ok;
// 1 bad option or the store already has runs; 3 database failure.
#include "command_registry.hpp"
#include "json_output.hpp"

#include "ats/db/trend_gen.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

struct GenOptions {
  std::string db;
  ats::db::TrendGenOptions gen;
  bool as_json = false;
};

int run_gen(const GenOptions& o) {
  auto db = ats::db::Database::open(o.db);
  if (!db) {
    std::cerr << "ats trend-gen: " << db.error().message << "\n";
    return ats::app::kExitRuntime;
  }
  auto s = ats::db::generate_trend_store(db.value(), o.gen);
  if (!s) {
    std::cerr << "ats trend-gen: " << s.error().message << "\n";
    return s.error().code == ats::db::ErrorCode::invalid_argument ? ats::app::kExitBadInput
                                                                  : ats::app::kExitRuntime;
  }
  const auto& r = s.value();
  if (o.as_json) {
    nlohmann::json j = {{"database", o.db},
                        {"devices", r.devices},
                        {"runs", r.runs},
                        {"parameter_rows", r.parameter_rows},
                        {"seconds", r.seconds},
                        {"seed", o.gen.seed},
                        {"bias_r2r_sigma_g", o.gen.bias_r2r_sigma_g},
                        {"station_bias_step_g", o.gen.station_bias_step_g}};
    j["steps"] = nlohmann::json::array();
    for (const auto& st : r.steps)
      j["steps"].push_back({{"serial", st.serial}, {"run_index", st.run_index}, {"step_g", st.step_g}});
    std::cout << ats::app::json_text(j) << "\n";
    return ats::app::kExitOk;
  }
  std::printf("%s: %d devices, %d runs, %d parameter rows in %.2f s (seed %llu)\n", o.db.c_str(), r.devices,
              r.runs, r.parameter_rows, r.seconds, static_cast<unsigned long long>(o.gen.seed));
  std::printf("injected bias steps (%zu):\n", r.steps.size());
  for (const auto& st : r.steps)
    std::printf("  %s from run %d: %+.1f µg\n", st.serial.c_str(), st.run_index, st.step_g * 1e6);
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("trend-gen", 61, [](CLI::App& app) {
  auto o = std::make_shared<GenOptions>();
  auto* sub = app.add_subcommand("trend-gen", "Generate a store of simulated runs with known parameters and "
                                              "injected bias steps (docs/spc.md)");
  sub->add_option("--db", o->db, "database file to create / fill (must hold no runs)")->required();
  sub->add_option("--devices", o->gen.devices, "devices (default 200)")->check(CLI::Range(1, 100000));
  sub->add_option("--runs", o->gen.runs_per_device, "runs per device (default 50)")->check(CLI::Range(2, 100000));
  sub->add_option("--lots", o->gen.lots, "lots (default 10)")->check(CLI::Range(1, 10000));
  sub->add_option("--stations", o->gen.stations, "stations (default 3)")->check(CLI::Range(1, 1000));
  sub->add_option("--seed", o->gen.seed, "random seed (default 20261213)");
  sub->add_option("--step-fraction", o->gen.step_fraction, "share of devices with a bias step (default 0.1)");
  sub->add_option("--step-sigmas", o->gen.step_sigmas, "step size in run-to-run sigmas (default 6)");
  sub->add_option("--step-run-min", o->gen.step_run_min, "earliest run of a step (default: half of --runs, 25 of 50)")
      ->check(CLI::Range(2, 100000));
  sub->add_option("--step-run-max", o->gen.step_run_max, "latest run of a step (default: 4/5 of --runs, 40 of 50)")
      ->check(CLI::Range(2, 100000));
  auto station_step_ug = std::make_shared<double>(0.0);
  sub->add_option("--station-bias-step-ug", *station_step_ug,
                  "bias offset added per station: station k (0-based) reads k times this, µg (default 0)");
  sub->add_flag("--json", o->as_json, "print the summary and the steps as JSON");
  ats::app::set_run(sub, [o, station_step_ug] {
    o->gen.station_bias_step_g = *station_step_ug * 1e-6;
    return run_gen(*o);
  });
});
