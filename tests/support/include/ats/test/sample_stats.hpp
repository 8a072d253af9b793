// sample_stats.hpp — the tests' own sample statistics, written out here rather than taken
// from fit/ (the code under test), so a test's expected figure does not share its bugs.
#pragma once

#include <cmath>
#include <vector>

namespace ats::test {

/// Sample standard deviation (n − 1 in the denominator) of `values`; needs 2 or more.
inline double sample_std(const std::vector<double>& values) {
  double mean = 0.0;
  for (const double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double sum_sq = 0.0;
  for (const double v : values) sum_sq += (v - mean) * (v - mean);
  return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

}  // namespace ats::test
