// stability.hpp — run-to-run stability of a parameter (e.g. b0 or K1_ref at T_ref per run).
#pragma once

#include <vector>

namespace ats::fit {

struct RunToRun {
  int n = 0;
  double mean = 0.0;
  double std_dev = 0.0;        ///< sample standard deviation over runs (n−1), repeatability
  double mean_sigma = 0.0;     ///< mean of the per-run σ (0 when none given)
};

/// Repeatability over runs. sigmas may be empty or the same size as values
/// (else ignored). n < 2 gives std_dev = 0.
RunToRun run_to_run(const std::vector<double>& values, const std::vector<double>& sigmas = {});

struct Drift {
  bool valid = false;     ///< needs ≥ 3 points with distinct x
  double slope = 0.0;     ///< value unit per x unit (per run, per day, ...)
  double slope_sigma = 0.0;  ///< 1σ from the residual scatter (ordinary LS)
  double intercept = 0.0;
};

/// Straight line value = intercept + slope·x by ordinary least squares;
/// x is run number or time in days. Sizes must match (else invalid).
Drift drift(const std::vector<double>& x, const std::vector<double>& values);

struct TrainingSettled {
  bool settled = false;  ///< spread of the last N runs ≤ limit
  int n_used = 0;
  double spread = 0.0;   ///< sample std of the last N values
  double limit = 0.0;
};

/// Thermal training has settled when the sample std of the last last_n values is ≤ limit.
/// Fewer than max(last_n, 2) values: settled = false.
TrainingSettled training_settled(const std::vector<double>& values, int last_n, double limit);

}  // namespace ats::fit
