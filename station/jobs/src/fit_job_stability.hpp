// fit_job_stability.hpp — internal to the fit job: per-run parameters, in-run Allan
// bias instability on a soak, across-run stability (see ats/station/jobs/fit_job.hpp).
#pragma once

#include "ats/db/records.hpp"
#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ats::station::detail {

/// Allan bias instability of one run on its longest soak.
struct SoakInstability {
  bool valid = false;
  std::string reason;        ///< why not valid
  double value_ug = 0.0;     ///< min ADEV / 0.664, µg
  std::optional<double> sigma_ug;  ///< ≈ value / √(2(K − 1)), K = clusters at the minimum
  double tau_at_min_s = 0.0;
  int points = 0;            ///< sample times in the soak
  double soak_begin_s = 0.0, soak_end_s = 0.0;
};

/// e(t) = mean over the readings at time t of output/K1(T) − K0(T) − a_i (fit's model
/// temperature: device sensor, else case lagged by the fit's τ), on the longest run of
/// sample times with |dT/dt| ≤ rate_deadband_c_per_min (central difference over
/// ±rate_window_s); needs ≥ min_points equally spaced times.
SoakInstability soak_bias_instability(const fit::FitResult& fit, const std::vector<fit::FitSample>& run_samples,
                                      const fit::FitOptions& options, int min_points);

/// run_parameters rows of one run from that run's fit (estimated terms only).
std::vector<db::RunParameter> run_parameters_from(const fit::FitResult& run_fit, db::RowId run_id,
                                                  db::RowId device_id, const SoakInstability& soak);

/// Per-run value of bias / SF at T_ref for the across-run figures.
struct RunPoint {
  int run_index = 0;
  double days = 0.0;  ///< since the first run started, days
  double value = 0.0, sigma = 0.0;
};

/// {"values": [...], "run_to_run": {...}, "drift_per_run": {...}, "drift_per_day": {...},
///  "training": {...}} for one parameter; settle_limit in the parameter's unit.
nlohmann::json across_runs_json(const std::vector<RunPoint>& points, int last_n, double settle_limit,
                                const std::string& unit);

/// Days between two UTC ISO-8601 stamps "YYYY-MM-DDThh:mm:ss(.sss)Z" (b − a); 0 if unparsable.
double days_between(const std::string& a_utc, const std::string& b_utc);

}  // namespace ats::station::detail
